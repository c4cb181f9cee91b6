// `shadecheck export povray` and `shadecheck reference povray`, run as a
// user runs them: files written, one-line errors, no partial outputs.
#include <cstdio>
#include <fstream>
#include <sstream>

#include "tests/reference/povray_support.h"
#include "tests/support/command.h"

namespace fs = std::filesystem;
using namespace shadecheck;

namespace {

using Result = shadecheck::test::CommandResult;
using shadecheck::test::slurp;

fs::path scratch() {
    static const fs::path dir = shadecheck::test::scratch_dir("povray-cli");
    return dir;
}

Result run(const std::string& args) {
    return shadecheck::test::run_program(SHADECHECK_BINARY, args, scratch());
}

std::string scene_file(const std::string& name) {
    return std::string(SHADECHECK_SCENES) + "/" + name + ".json";
}

}  // namespace

TEST_CASE("cli: export povray writes NAME.pov, NAME.ini and NAME.fidelity.json") {
    const fs::path dir = scratch() / "export";
    const Result r =
        run("export povray '" + scene_file("phong-m3") + "' -o '" + dir.string() + "'");
    INFO(r.err);
    CHECK(r.exit_code == 0);
    CHECK_THAT(r.out, Catch::Contains("POV-Ray fidelity exact"));
    for (const char* f : {"phong-m3.pov", "phong-m3.ini", "phong-m3.fidelity.json"})
        CHECK(fs::exists(dir / f));
}

TEST_CASE("cli: export povray lists what is not exact") {
    const Result r = run("export povray '" + scene_file("teapot-gouraud") + "' -o '" +
                         (scratch() / "g").string() + "'");
    CHECK(r.exit_code == 0);
    CHECK_THAT(r.out, Catch::Contains("unsupported shading.gouraud"));
}

TEST_CASE("cli: reference povray writes a linear float EXR and its fidelity table") {
    test::require_povray();
    const fs::path out = scratch() / "ref" / "lambert.exr";
    fs::create_directories(out.parent_path());
    const Result r = run("reference povray '" + scene_file("lambert-sphere") + "' -o '" +
                         out.string() + "' --threads 2 --timeout 60");
    INFO(r.err);
    CHECK(r.exit_code == 0);
    CHECK_THAT(r.out, Catch::Contains("POV-Ray 3.7"));
    REQUIRE(fs::exists(out));
    CHECK(fs::exists(scratch() / "ref" / "lambert.fidelity.json"));
    const reference::LinearImage img = reference::read_linear_rgb(out);
    CHECK(img.width == 256);
    CHECK(img.max_value() > 0.5);
    for (const auto& f : fs::directory_iterator(out.parent_path()))
        CHECK(f.path().filename().string().find(".tmp") == std::string::npos);
}

TEST_CASE("cli: reference povray without POV-Ray fails in one line and writes nothing") {
    const fs::path out = scratch() / "missing" / "x.exr";
    fs::create_directories(out.parent_path());
    const Result r = run("reference povray '" + scene_file("lambert-sphere") + "' -o '" +
                         out.string() + "' --povray /nonexistent/povray");
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, Catch::StartsWith("shadecheck: error: "));
    CHECK_THAT(r.err, Catch::Contains("apt-get install povray"));
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(fs::is_empty(out.parent_path()));
}

TEST_CASE("cli: export and reference povray have help") {
    for (const char* args : {"export povray --help", "reference povray --help"}) {
        const Result r = run(args);
        CHECK(r.exit_code == 0);
        CHECK_THAT(r.out, Catch::Contains("--output"));
    }
}
