// Smooth (Phong) meshes with vertex normals: Blender's fidelity row is
// approximate, with a bound derived from the 16-bit custom normals where
// ensure_valid_reflection cannot act (the tessellated sphere) and the bound
// measured on the teapot where it can (exporters/blender/fidelity_rows.cpp
// says why). This pins both on the built-in smooth meshes, so a change that
// makes the residual grow past the stated bound fails. One Blender process.
#include <fmt/format.h>

#include "exporters/blender/fidelity_rows.h"
#include "tests/blender/blender_support.h"

using namespace shadecheck;

TEST_CASE(
    "blender smooth meshes: interior pixels of the built-in Phong meshes within the stated "
    "bound, derived where normals cannot be bent and measured where they can") {
    std::vector<scene::Scene> scenes;
    for (const char* name : {"tessellated-sphere-phong", "teapot-phong"})
        scenes.push_back(scene::load_scene(std::string(SHADECHECK_SCENES) + "/" + name + ".json"));
    const auto results = test::render_blender_all(scenes);
    for (std::size_t k = 0; k < scenes.size(); ++k) {
        const scene::Scene& s = scenes[k];
        const renderer::Render native =
            test::render_native(s, std::nullopt, scene::Method::raytrace);
        const std::vector<bool> shadowed = test::shadow_mask(s, scene::Method::raytrace);
        std::vector<bool> mask = test::interior_mask(native, &shadowed);
        for (std::size_t p = 0; p < mask.size(); ++p) mask[p] = mask[p] && native.object_id[p] != 0;
        const test::Agreement a = test::agreement(native, results[k].image, mask, 1e-4);
        const exporters::FidelityEntry* row = nullptr;
        for (const auto& e : results[k].fidelity.entries)
            if (e.feature == "shading.phong") row = &e;
        REQUIRE(row);
        REQUIRE(row->bound);
        std::cout << fmt::format(
            "blender smooth meshes: {:<26} max |diff| {:.3e} at ({}, {}), {} of {} interior "
            "pixels beyond 1e-4; stated bound {:.1e}\n",
            s.name, a.max_interior, a.worst_i, a.worst_j, a.interior_over, a.interior,
            row->bound->value);
        CHECK(row->status == exporters::Fidelity::approximate);
        if (s.name == "teapot-phong") {
            CHECK(row->bound->value == exporters::blender::kSmoothMeshBound);
            CHECK(a.max_interior >= exporters::blender::kSmoothMeshBound / 3);
            // The measurement the row states is the one made here.
            CHECK(a.max_interior == Approx(exporters::blender::kSmoothMeshMeasured).epsilon(0.2));
        } else {
            CHECK(row->why.find("ensure_valid_reflection can act only within") !=
                  std::string::npos);
            CHECK(row->bound->value < 1e-3);
        }
        CHECK(a.interior > 1000);
        CHECK(a.max_interior <= row->bound->value);
        // The bulk agrees far more closely than the bound: the bound is set by a few pixels.
        CHECK(double(a.interior_over) <= 0.02 * double(a.interior));
    }
}
