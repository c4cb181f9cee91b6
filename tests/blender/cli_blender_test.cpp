// `shadecheck export blender` and `shadecheck reference blender` as a user runs them.
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/blender/blender_support.h"

using namespace shadecheck;
namespace fs = std::filesystem;

namespace {

int run(const std::string& args) {
    const std::string cmd = std::string(SHADECHECK_BINARY) + " " + args;
    return std::system(cmd.c_str());
}

std::string read(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

struct TempDir {
    fs::path path;
    TempDir() {
        path = fs::temp_directory_path() / ("sc-cli-blender-" + std::to_string(getpid()));
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir() { fs::remove_all(path); }
};

}  // namespace

TEST_CASE("cli: export blender writes the data, the fixed driver and the fidelity table") {
    const TempDir dir;
    const std::string scene = std::string(SHADECHECK_SCENES) + "/phong-m11.json";
    REQUIRE(run("export blender " + scene + " -o " + (dir.path / "x").string() + " -q") == 0);
    const fs::path data = dir.path / "x" / "phong-m11.json";
    CHECK(nlohmann::json::parse(read(data)).at("format") == "shadecheck-blender/1");
    CHECK(read(dir.path / "x" / "driver.py") == exporters::blender::driver_source());
    const auto table = exporters::fidelity_from_json(
        read(dir.path / "x" / "phong-m11.fidelity.json"), "phong-m11.fidelity.json");
    CHECK(table.renderer == "blender");
}

TEST_CASE(
    "cli: reference blender renders an EXR with its fidelity table and saves a .blend "
    "and export blender --blend saves one too") {
    test::require_blender();
    const TempDir dir;
    const std::string scene = std::string(SHADECHECK_SCENES) + "/shadow-sphere-on-plane.json";
    const fs::path exr = dir.path / "ref.exr", blend = dir.path / "ref.blend";
    REQUIRE(run("reference blender " + scene + " -o " + exr.string() + " --blend " +
                blend.string() + " --threads 2 -q") == 0);
    const reference::LinearImage img = reference::read_linear_rgb(exr);
    const scene::Scene s = scene::load_scene(scene);
    CHECK(img.width == s.image.width);
    CHECK(img.height == s.image.height);
    CHECK(img.max_value() > 0.05f);
    const auto table =
        exporters::fidelity_from_json(read(dir.path / "ref.fidelity.json"), "ref.fidelity.json");
    CHECK(table.renderer == "blender");
    REQUIRE(fs::exists(blend));
    // A .blend: "BLENDER" uncompressed, or the zstd frame magic when compressed.
    const std::string head = read(blend).substr(0, 7);
    CHECK((head == "BLENDER" || head.substr(0, 4) == "\x28\xb5\x2f\xfd"));

    REQUIRE(run("export blender " + scene + " -o " + (dir.path / "e").string() + " --blend -q") ==
            0);
    CHECK(fs::file_size(dir.path / "e" / "shadow-sphere-on-plane.blend") > 1000);
}
