// Analytic spheres are tessellated for Blender as finely as the screen-space
// bound needs; the agreement is held to the shading bound derived from it
// and stated in the fidelity table. One Blender process.
#include <fmt/format.h>

#include "exporters/blender/sphere_tessellation.h"
#include "tests/blender/blender_support.h"

using namespace shadecheck;

namespace {

scene::Scene sphere_scene(const std::string& name, const std::string& material,
                          const std::string& lights) {
    return test::make_scene(fmt::format(R"({{"format": "shadecheck-scene/1", "name": "{}",
      "image": {{"width": 96, "height": 72}},
      "camera": {{"type": "perspective", "position": [0, 0.5, 5], "look_at": [0, 0, 0],
                 "up": [0, 1, 0], "fov_y_deg": 35}},
      "ambient": [0.1, 0.1, 0.1], "lights": [{}],
      "materials": {{"m": {}}},
      "objects": [{{"shape": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"}}]}})",
                                        name, lights, material));
}

}  // namespace

TEST_CASE(
    "blender spheres: interior pixels within the bound derived from the tessellation's "
    "screen-space error, and the bound within 3x of the worst of them") {
    const std::vector<scene::Scene> scenes = {
        sphere_scene("lambert-sphere", R"({"ka": 0.5, "kd": 0.8, "ks": 0, "m": 1,
                        "diffuse_color": [0.9, 0.5, 0.2]})",
                     R"({"type": "point", "position": [3, 3, 4], "intensity": [30, 30, 30],
                        "attenuation": {"model": "inverse_square"}})"),
        sphere_scene("phong-sphere", R"({"ka": 0.3, "kd": 0.5, "ks": 0.4, "m": 11})",
                     R"({"type": "directional", "direction": [-1, -1, -1.5],
                         "intensity": [1, 1, 1]})"),
    };
    const auto results = test::render_blender_all(scenes);
    for (std::size_t k = 0; k < scenes.size(); ++k) {
        const scene::Scene& s = scenes[k];
        const renderer::Render native =
            test::render_native(s, std::nullopt, scene::Method::raytrace);
        // Interior as validate has it: the 3x3 neighbourhood on the sphere.
        std::vector<bool> mask = test::interior_mask(native);
        for (std::size_t p = 0; p < mask.size(); ++p) mask[p] = mask[p] && native.object_id[p] == 1;
        const test::Agreement a = test::agreement(native, results[k].image, mask, 0);
        const exporters::FidelityEntry* row = nullptr;
        for (const auto& e : results[k].fidelity.entries)
            if (e.feature == "shape.sphere") row = &e;
        REQUIRE(row);
        REQUIRE(row->bound);
        std::cout << fmt::format(
            "blender spheres: {:<15} measured max |diff| {:.3e}, derived "
            "bound {:.3e} ({} px); {}\n",
            s.name, a.max_interior, row->bound->value, a.interior, row->why);
        INFO(s.name << ": worst (" << a.worst_i << ", " << a.worst_j << ") native "
                    << a.native_at_worst << " blender " << a.pov_at_worst);
        CHECK(a.interior > 500);
        CHECK(a.max_interior <= row->bound->value);
        CHECK(row->bound->value <= 3 * a.max_interior);
        CHECK(row->status == exporters::Fidelity::approximate);
    }
}
