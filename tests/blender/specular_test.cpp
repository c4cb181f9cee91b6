// The specular mapping's measured error for m in {1, 3, 11, 50}, Phong and
// Blinn, held to the numbers the fidelity table states (exporters/blender/
// specular.h): they may not grow. One Blender process for all eight scenes.
#include <fmt/format.h>

#include "exporters/blender/specular.h"
#include "tests/blender/blender_support.h"

using namespace shadecheck;

namespace {

constexpr double kFloor = 1e-2;  ///< as stated in specular.h

scene::Scene specular_scene(double m, const char* highlight) {
    return test::make_scene(fmt::format(R"({{"format": "shadecheck-scene/1",
      "name": "spec-{}-{}", "image": {{"width": 64, "height": 48}},
      "camera": {{"type": "perspective", "position": [0, 2.5, 2.5], "look_at": [0, 0, 0],
                 "up": [0, 1, 0], "fov_y_deg": 50}},
      "lights": [{{"type": "point", "position": [0.4, 1.5, -0.3], "intensity": [2, 2, 2],
                   "attenuation": {{"model": "inverse_square"}}}},
                 {{"type": "directional", "direction": [0.3, -1, 0.6],
                   "intensity": [0.6, 0.6, 0.6]}}],
      "materials": {{"shiny": {{"ka": 0, "kd": 0.3, "ks": 0.6, "m": {},
                               "diffuse_color": [1, 0.6, 0.3], "specular_color": [1, 1, 1],
                               "highlight": "{}"}}}},
      "objects": [{{"shape": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "size": 6,
                   "material": "shiny"}}]}})",
                                        highlight, m, m, highlight));
}

}  // namespace

TEST_CASE(
    "blender specular: the measured error for m in {1, 3, 11, 50}, Phong and Blinn, does "
    "not grow past the fidelity table's numbers") {
    std::vector<scene::Scene> scenes;
    for (const auto& row : exporters::blender::kSpecularResidual)
        for (const char* h : {"phong", "blinn"}) scenes.push_back(specular_scene(row.m, h));
    const auto results = test::render_blender_all(scenes);
    REQUIRE(results.size() == scenes.size());
    std::size_t k = 0;
    for (const auto& row : exporters::blender::kSpecularResidual)
        for (const bool blinn : {false, true}) {
            const scene::Scene& s = scenes[k];
            const renderer::Render native =
                test::render_native(s, std::nullopt, scene::Method::raytrace);
            const std::vector<bool> interior = test::interior_mask(native);
            const test::Relative r =
                test::relative_error(native, results[k].image, interior, kFloor);
            const double stated = blinn ? row.blinn : row.phong;
            std::cout << fmt::format(
                "blender specular: {} m={:<3} measured {:.2e} (table {:.2e}) max native {:.3g}\n",
                blinn ? "blinn" : "phong", row.m, r.max_relative, stated,
                *std::max_element(native.rgb.begin(), native.rgb.end()));
            INFO(s.name << ": worst (" << r.worst_i << ", " << r.worst_j << ") native "
                        << r.native_at_worst << " blender " << r.blender_at_worst);
            CHECK(r.max_relative <= stated);
            // The table row states the same bound.
            const exporters::FidelityEntry* row_entry = nullptr;
            for (const auto& e : results[k].fidelity.entries)
                if (e.feature == (blinn ? "specular.blinn" : "specular.phong")) row_entry = &e;
            REQUIRE(row_entry);
            REQUIRE(row_entry->bound);
            CHECK(row_entry->bound->value >= stated);
            CHECK(row_entry->why.find(fmt::format("m={}: ", row.m)) != std::string::npos);
            ++k;
        }
}
