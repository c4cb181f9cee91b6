// A scene whose name, material keys, MTL material names and OBJ group and
// object names hold quotes, newlines, #declare, #fopen, #include and '}'
// exports to valid SDL that renders the same image as the same scene with
// plain names, and writes no file.
#include <filesystem>

#include "tests/reference/povray_support.h"

using namespace shadecheck;
namespace fs = std::filesystem;

TEST_CASE("povray: hostile strings render the same image as clean ones") {
    fs::remove("/tmp/shadecheck-pwned");
    const scene::Scene hostile = test::load_data_scene("povray/hostile.json");
    const scene::Scene clean = test::load_data_scene("povray/clean.json");
    REQUIRE(hostile.materials.size() == clean.materials.size());
    const reference::PovrayResult h = test::render_pov(hostile);
    const reference::PovrayResult c = test::render_pov(clean);
    REQUIRE(h.image.rgb.size() == c.image.rgb.size());
    double worst = 0;
    for (std::size_t k = 0; k < h.image.rgb.size(); ++k)
        worst = std::max(worst, double(std::abs(h.image.rgb[k] - c.image.rgb[k])));
    CHECK(worst == 0);
    CHECK(c.image.max_value() > 0.1);  // something was rendered
    CHECK_FALSE(fs::exists("/tmp/shadecheck-pwned"));
    // And it agrees with the native renderer like any exact scene.
    const renderer::Render native = test::render_native(hostile);
    const std::vector<bool> shadowed = test::shadow_mask(hostile);
    const test::Agreement a = test::agreement(
        native, h.image, test::interior_mask(native, &shadowed), 2e-5 + h.precision_bound);
    INFO("interior max |error| " << a.max_interior);
    CHECK(a.interior_over == 0);
}
