// `shadecheck export blender` and `shadecheck reference blender` as a user runs them.
#include <nlohmann/json.hpp>

#include "tests/blender/blender_support.h"
#include "tests/support/command.h"

using namespace shadecheck;
namespace fs = std::filesystem;

namespace {

using test::slurp;

/// `shadecheck ARGS`, as a user runs it; its exit status (stderr shown on failure).
int run(const std::string& args, const fs::path& scratch) {
    const test::CommandResult r = test::run_program(SHADECHECK_BINARY, args, scratch);
    INFO("shadecheck " << args << "\n" << r.err);
    return r.exit_code;
}

}  // namespace

TEST_CASE("cli: export blender writes the data, the fixed driver and the fidelity table") {
    const fs::path dir = test::scratch_dir("cli-blender");
    const std::string scene = std::string(SHADECHECK_SCENES) + "/phong-m11.json";
    REQUIRE(run("export blender " + scene + " -o " + (dir / "x").string() + " -q", dir) == 0);
    const fs::path data = dir / "x" / "phong-m11.json";
    CHECK(nlohmann::json::parse(slurp(data)).at("format") == "shadecheck-blender/1");
    CHECK(slurp(dir / "x" / "driver.py") == exporters::blender::driver_source());
    const auto table = exporters::fidelity_from_json(slurp(dir / "x" / "phong-m11.fidelity.json"),
                                                     "phong-m11.fidelity.json");
    CHECK(table.renderer == "blender");
}

TEST_CASE(
    "cli: reference blender renders an EXR with its fidelity table and saves a .blend "
    "and export blender --blend saves one too") {
    test::require_blender();
    const fs::path dir = test::scratch_dir("cli-blender");
    const std::string scene = std::string(SHADECHECK_SCENES) + "/shadow-sphere-on-plane.json";
    const fs::path exr = dir / "ref.exr", blend = dir / "ref.blend";
    REQUIRE(run("reference blender " + scene + " -o " + exr.string() + " --blend " +
                    blend.string() + " --threads 2 -q",
                dir) == 0);
    const reference::LinearImage img = reference::read_linear_rgb(exr);
    const scene::Scene s = scene::load_scene(scene);
    CHECK(img.width == s.image.width);
    CHECK(img.height == s.image.height);
    CHECK(img.max_value() > 0.05f);
    const auto table =
        exporters::fidelity_from_json(slurp(dir / "ref.fidelity.json"), "ref.fidelity.json");
    CHECK(table.renderer == "blender");
    REQUIRE(fs::exists(blend));
    // A .blend: "BLENDER" uncompressed, or the zstd frame magic when compressed.
    const std::string head = slurp(blend).substr(0, 7);
    CHECK((head == "BLENDER" || head.substr(0, 4) == "\x28\xb5\x2f\xfd"));

    REQUIRE(run("export blender " + scene + " -o " + (dir / "e").string() + " --blend -q", dir) ==
            0);
    CHECK(fs::file_size(dir / "e" / "shadow-sphere-on-plane.blend") > 1000);
}
