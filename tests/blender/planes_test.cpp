// Blender against the native renderer on planes, where Blender's geometry is
// exact: interior pixels within 1e-4 relative for every exact feature. All
// scenes render in one Blender process.
#include <fmt/format.h>

#include "tests/blender/blender_support.h"

using namespace shadecheck;

namespace {

constexpr double kRelative = 1e-4;
constexpr double kFloor = 1e-3;  ///< relative to max(|native|, this)

/// A floor plane (and optional extras) under an orthographic camera looking down.
std::string plane_scene(const std::string& name, const std::string& lights,
                        const std::string& extra_objects = "", const std::string& extra_keys = "",
                        const std::string& camera = R"("camera": {"type": "orthographic",
          "position": [0, 5, 0], "look_at": [0, 0, 0], "up": [0, 0, -1], "height": 3})") {
    return fmt::format(R"({{"format": "shadecheck-scene/1", "name": "{}",
      "image": {{"width": 64, "height": 48}}, {},
      "ambient": [0.2, 0.3, 0.4], "background": [0.05, 0.1, 0.15], "lights": [{}],
      "materials": {{"floor": {{"ka": 0.7, "kd": 0.8, "ks": 0, "m": 1,
                                "diffuse_color": [1, 0.5, 0.25]}},
                     "card": {{"ka": 0.3, "kd": 0.6, "ks": 0, "m": 1,
                                "diffuse_color": [0.2, 0.9, 0.4]}}}},
      "objects": [{{"shape": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "size": 8,
                    "material": "floor"}}{}]{}}})",
                       name, camera, lights, extra_objects, extra_keys);
}

struct Case {
    std::string what;
    scene::Scene scene;
};

std::vector<Case> cases() {
    const std::string point = R"({"type": "point", "position": [0.7, 2, 0.3],
        "intensity": [1, 0.8, 0.6], "shadows": false)";
    std::vector<Case> c;
    c.push_back({"ambient", test::make_scene(plane_scene("ambient", ""))});
    c.push_back({"lambert, point, attenuation none",
                 test::make_scene(plane_scene("att-none", point + "}"))});
    c.push_back({"attenuation inverse_square",
                 test::make_scene(plane_scene(
                     "att-inv", point + R"(, "attenuation": {"model": "inverse_square"}})"))});
    c.push_back(
        {"attenuation quadratic",
         test::make_scene(plane_scene("att-quad", point + R"(, "attenuation": {"model": "quadratic",
                        "c1": 0.5, "c2": 0.3, "c3": 0.2}})"))});
    c.push_back({"attenuation quadratic with the min(., 1) clamp near the light",
                 test::make_scene(plane_scene("att-quad-clamp",
                                              R"({"type": "point", "position": [0.2, 0.5, 0.1],
        "intensity": [0.5, 0.5, 0.5], "attenuation": {"model": "quadratic",
        "c1": 0.2, "c2": 0.4, "c3": 1.5}})"))});
    c.push_back({"directional", test::make_scene(plane_scene(
                                    "directional",
                                    R"({"type": "directional", "direction": [-0.3, -1, -0.2],
        "intensity": [0.9, 0.7, 0.5]})"))});
    c.push_back(
        {"several lights (perspective)",
         test::make_scene(plane_scene(
             "several",
             R"({"type": "point", "position": [-1, 1.5, 0.5], "intensity": [0.6, 0.2, 0.2],
                 "attenuation": {"model": "inverse_square"}},
               {"type": "point", "position": [1, 1, -0.5], "intensity": [0.2, 0.6, 0.2],
                 "attenuation": {"model": "quadratic", "c1": 1, "c2": 0.5, "c3": 0.1}},
               {"type": "directional", "direction": [0.4, -1, 0.3], "intensity": [0.1, 0.1, 0.5]})",
             "", "",
             R"("camera": {"type": "perspective", "position": [0.5, 3, 3], "look_at": [0, 0, 0],
                           "up": [0, 1, 0], "fov_y_deg": 40})"))});
    c.push_back(
        {"shadows from a card over the floor, point and directional",
         test::make_scene(plane_scene(
             "shadows",
             R"({"type": "point", "position": [0.3, 2.5, 0.2], "intensity": [2, 2, 2],
                 "attenuation": {"model": "inverse_square"}},
               {"type": "directional", "direction": [0.5, -1, 0.2], "intensity": [0.3, 0.3, 0.3]})",
             R"(, {"shape": "plane", "point": [-0.2, 0.8, 0.1], "normal": [0, 1, 0], "size": 0.8,
                   "material": "card"})"))});
    c.push_back(
        {"depth cue (compositor on the Z pass), perspective",
         test::make_scene(plane_scene(
             "depth-cue",
             R"({"type": "point", "position": [0, 2, 0], "intensity": [3, 3, 3],
                 "attenuation": {"model": "inverse_square"}})",
             "",
             R"(, "depth_cue": {"near": 3.2, "far": 4.5, "s_near": 0.9, "s_far": 0.2,
                                "color": [0.3, 0.1, 0.6]})",
             R"("camera": {"type": "perspective", "position": [0, 2.5, 3], "look_at": [0, 0, 0],
                           "up": [0, 1, 0], "fov_y_deg": 45})"))});
    c.push_back({"two-sided: a plane seen from behind its normal, Phong highlight",
                 test::make_scene(R"({"format": "shadecheck-scene/1", "name": "back",
      "image": {"width": 64, "height": 48},
      "camera": {"type": "perspective", "position": [0, 3, 1], "look_at": [0, 0, 0],
                 "up": [0, 1, 0], "fov_y_deg": 50},
      "ambient": [0.1, 0.1, 0.1],
      "lights": [{"type": "point", "position": [0.5, 2, 0.5], "intensity": [2, 2, 2],
                  "attenuation": {"model": "inverse_square"}}],
      "materials": {"m": {"ka": 0.5, "kd": 0.6, "ks": 0.4, "m": 7}},
      "objects": [{"shape": "plane", "point": [0, 0, 0], "normal": [0, -1, 0], "size": 6,
                   "material": "m"}]})")});
    return c;
}

}  // namespace

TEST_CASE(
    "blender: on planes, interior pixels within 1e-4 relative of native for ambient, "
    "Lambert, each attenuation model, point and directional lights, several lights, "
    "shadows and depth cue") {
    const std::vector<Case> all = cases();
    std::vector<scene::Scene> scenes;
    for (const Case& c : all) scenes.push_back(c.scene);
    const auto results = test::render_blender_all(scenes);
    REQUIRE(results.size() == all.size());
    for (std::size_t k = 0; k < all.size(); ++k) {
        const scene::Scene& s = all[k].scene;
        const renderer::Render native =
            test::render_native(s, std::nullopt, scene::Method::raytrace);
        const std::vector<bool> shadowed = test::shadow_mask(s, scene::Method::raytrace);
        const std::vector<bool> interior = test::interior_mask(native, &shadowed);
        const test::Relative r = test::relative_error(native, results[k].image, interior, kFloor);
        INFO(all[k].what << ": max relative " << r.max_relative << " at (" << r.worst_i << ", "
                         << r.worst_j << "): native " << r.native_at_worst << ", blender "
                         << r.blender_at_worst << " over " << r.interior << " interior pixels");
        std::cout << fmt::format("blender planes: {:<60} max relative {:.2e} ({} px)\n",
                                 all[k].what, r.max_relative, r.interior);
        CHECK(r.interior > 1000);
        CHECK(r.max_relative <= kRelative);
        CHECK(results[k].terms.size() == s.lights.size() + 1);
        CHECK(results[k].fidelity.overall() == exporters::Fidelity::exact);
    }
}
