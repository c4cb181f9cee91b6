// `reference povray --exposure bound` (reference::exposure_from_bound): the
// closed form's bound of a scene's pixel values (exporters/povray/bounds.h)
// is at or above every built-in scene's image, so POV-Ray's 16-bit render
// can take its exposure from it instead of from a probe render: one process
// instead of two, with the image within the stated precision of the probed
// one.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <span>

#include "exporters/povray/bounds.h"
#include "scene/loader.h"
#include "tests/reference/povray_support.h"
#include "tests/support/scenes.h"

namespace fs = std::filesystem;
using namespace shadecheck;

namespace {

std::vector<fs::path> builtin_scenes() {
    return shadecheck::test::scene_files_in(SHADECHECK_SCENES);
}

float max_value(std::span<const float> rgb) {
    float m = 0;
    for (float v : rgb) m = std::max(m, v);
    return m;
}

}  // namespace

TEST_CASE("povray exposure bound: at or above every built-in scene's image, finite on all") {
    int scenes = 0;
    double loosest = 1;
    std::string loosest_name;
    for (const fs::path& file : builtin_scenes()) {
        scene::Scene s = scene::load_scene(file);
        test::shrink(s, 48);
        const auto bound = exporters::povray::radiance_bound(s);
        INFO(file.filename().string());
        REQUIRE(bound);
        // The image of both methods, with the scene's own shadows and none
        // (shadows only remove light): every value at or below the bound.
        for (scene::Method method : test::kBuiltinMethods)
            for (const auto shadows :
                 {std::optional<scene::ShadowMode>{}, std::optional{scene::ShadowMode::none}}) {
                const float m = max_value(test::render_native(s, shadows, method).rgb);
                // The image is float: its value may round up by half an ulp.
                CHECK(double(m) <= *bound * (1 + std::ldexp(1.0, -24)));
                if (m > 0 && *bound / m > loosest) loosest = *bound / m, loosest_name = s.name;
            }
        ++scenes;
    }
    CHECK(scenes >= 28);
    // How loose it is, printed: a looser bound costs precision (k/131070).
    std::cout << fmt::format(
        "exposure bound: {} scenes, loosest {:.3g}x the image's maximum ({})\n", scenes, loosest,
        loosest_name);
}

TEST_CASE("povray exposure bound: none for an inverse-square light inside an object's bounds") {
    scene::Scene s =
        scene::load_scene(fs::path(SHADECHECK_SCENES) / "attenuation-inverse-square.json");
    REQUIRE(exporters::povray::radiance_bound(s));
    s.lights.at(0).position = Vec3::Zero();  // inside the sphere's bounds
    CHECK_FALSE(exporters::povray::radiance_bound(s));
    CHECK_FALSE(reference::exposure_from_bound(s));
}

TEST_CASE(
    "povray exposure bound: one process, the image within the stated precision of the probed one") {
    test::require_povray();
    for (const char* name : {"phong-m11", "attenuation-inverse-square", "depth-cue", "classroom",
                             "shadow-overlapping-lights"}) {
        INFO(name);
        scene::Scene s =
            scene::load_scene(fs::path(SHADECHECK_SCENES) / (std::string(name) + ".json"));
        test::shrink(s, 48);
        const auto e = exporters::povray::export_scene(s);
        const reference::PovrayResult probed = reference::render_povray(e, test::test_options());
        reference::PovrayOptions o = test::test_options();
        o.exposure = reference::exposure_from_bound(s);
        REQUIRE(o.exposure);
        const reference::PovrayResult bounded = reference::render_povray(e, o);
        CHECK(bounded.runs.size() == e.passes.size());  // no probe runs, no re-render
        CHECK(probed.runs.size() == 2 * e.passes.size());
        REQUIRE(bounded.image.rgb.size() == probed.image.rgb.size());
        double worst = 0;
        for (std::size_t k = 0; k < probed.image.rgb.size(); ++k)
            worst = std::max(worst, std::abs(double(bounded.image.rgb[k]) - probed.image.rgb[k]));
        CHECK(worst <= bounded.precision_bound + probed.precision_bound);
        CHECK(bounded.precision_bound >= probed.precision_bound);  // the bound is ≥ the maximum
    }
}
