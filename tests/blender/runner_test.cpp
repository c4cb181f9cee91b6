// Running Blender: what a missing or old Blender, a crash or a timeout
// reports (no real Blender needed: fake executables), and that a failed run
// leaves no output file behind.
#include <unistd.h>

#include <fstream>

#include "tests/blender/blender_support.h"
#include "tests/support/error_of.h"

using namespace shadecheck;
namespace fs = std::filesystem;
using test::error_of;

namespace {

/// An executable shell script in a fresh folder; removed with the folder.
struct Fake {
    fs::path dir, exe;
    explicit Fake(const std::string& script) {
        dir = fs::temp_directory_path() /
              ("sc-fake-blender-" + std::to_string(getpid()) + "-" + std::to_string(counter()++));
        fs::create_directories(dir);
        exe = dir / "blender";
        std::ofstream(exe) << "#!/bin/sh\n" << script;
        fs::permissions(exe, fs::perms::owner_all);
    }
    ~Fake() { fs::remove_all(dir); }
    static int& counter() {
        static int n = 0;
        return n;
    }
};

exporters::blender::Export tiny_export() {
    return exporters::blender::export_scene(test::make_scene(R"({"format": "shadecheck-scene/1",
      "name": "tiny", "image": {"width": 4, "height": 4}, "ambient": [1, 1, 1],
      "materials": {"m": {"ka": 1, "kd": 0, "ks": 0, "m": 1}},
      "objects": [{"shape": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "size": 1,
                   "material": "m"}]})"));
}

}  // namespace

TEST_CASE("blender runner: a missing Blender names the Debian package") {
    reference::BlenderOptions o;
    o.blender = "/nonexistent/bin/blender";
    std::string msg = error_of([&] { reference::find_blender(o); });
    CHECK_THAT(msg, Catch::Contains("apt-get install blender"));
    CHECK_THAT(msg, Catch::Contains("/nonexistent/bin/blender"));
    // Not on PATH either.
    const std::string old = std::getenv("PATH") ? std::getenv("PATH") : "";
    setenv("PATH", "/nonexistent", 1);
    msg = error_of([&] { reference::locate_blender({}); });
    setenv("PATH", old.c_str(), 1);
    CHECK_THAT(msg, Catch::Contains("apt-get install blender"));
}

TEST_CASE("blender runner: a Blender older than 3.4 is refused") {
    const Fake fake("echo 'Blender 2.93.18'\n");
    reference::BlenderOptions o;
    o.blender = fake.exe;
    const std::string msg = error_of([&] { reference::find_blender(o); });
    CHECK_THAT(msg, Catch::Contains("3.4 or later"));
    CHECK_THAT(msg, Catch::Contains("2.93.18"));
}

TEST_CASE("blender runner: a crash shows Blender's last lines and no output file is written") {
    const Fake fake(
        "echo 'Blender 3.4.1'\necho 'Traceback (most recent call last):' >&2\n"
        "echo 'RuntimeError: the driver broke here' >&2\nexit 1\n");
    reference::BlenderOptions o;
    o.blender = fake.exe;
    const std::string msg = error_of([&] { reference::render_blender(tiny_export(), o); });
    CHECK_THAT(msg, Catch::Contains("the driver broke here"));
    CHECK_THAT(msg, Catch::Contains("exit code 1"));
    CHECK_THAT(msg, Catch::Contains("'tiny'"));

    // From the command line: a failed reference writes neither the EXR nor its table.
    const fs::path out = fake.dir / "out.exr";
    const std::string cmd = std::string(SHADECHECK_BINARY) + " reference blender " +
                            SHADECHECK_SCENES + "/ambient-only.json -o " + out.string() +
                            " --blender " + fake.exe.string() + " > /dev/null 2>&1";
    CHECK(std::system(cmd.c_str()) != 0);
    CHECK_FALSE(fs::exists(out));
    CHECK_FALSE(fs::exists(fake.dir / "out.fidelity.json"));
}

TEST_CASE("blender runner: a Blender that hangs is stopped at the timeout") {
    const Fake fake("echo 'Blender 3.4.1'\necho 'rendering forever'\nsleep 60\n");
    reference::BlenderOptions o;
    o.blender = fake.exe;
    o.timeout_seconds = 1;
    const auto start = std::chrono::steady_clock::now();
    const std::string msg = error_of([&] { reference::render_blender(tiny_export(), o); });
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    CHECK_THAT(msg, Catch::Contains("timed out after 1 s"));
    CHECK_THAT(msg, Catch::Contains("rendering forever"));
    CHECK(seconds < 20);
}

TEST_CASE("blender runner: a driver that writes no images is an error, not an empty image") {
    const Fake fake("echo 'Blender 3.4.1'\nexit 0\n");
    reference::BlenderOptions o;
    o.blender = fake.exe;
    const std::string msg = error_of([&] { reference::render_blender(tiny_export(), o); });
    CHECK_THAT(msg, Catch::Contains("result.json"));
}
