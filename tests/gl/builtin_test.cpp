// GL against the native renderer on the built-in scenes GL can draw (their
// Blinn twins: GL has no R·V), every fidelity row held to its bound on the
// interior pixels of its subject, and the planted bug: a Gouraud that
// lights each vertex with a neighbouring vertex's normal fails against GL.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>

#include "tests/gl/gl_support.h"

namespace shadecheck::test {
namespace {

namespace fs = std::filesystem;

scene::Scene builtin(const std::string& name) {
    return blinn_twin(scene::load_scene(fs::path(SHADECHECK_SCENES) / (name + ".json")));
}

/// Interior pixels (no object, normal-break edge in the 3×3 neighbourhood)
/// of object `object` (−1: every object).
std::vector<bool> object_mask(const renderer::Render& native, int object) {
    std::vector<bool> m = interior_mask(native);
    for (std::size_t p = 0; p < m.size(); ++p)
        m[p] = m[p] && native.object_id[p] != 0 &&
               (object < 0 || native.object_id[p] == float(object + 1));
    return m;
}

/// Each row with an objects[i] subject, measured on that object's interior
/// pixels against both native methods: an exact row to its residual (relative
/// to max(|native|, 0.01)), an approximate one to its bound (absolute).
void check_rows(const std::string& name) {
    const scene::Scene s = builtin(name);
    const auto gl = render_gl(s);
    for (scene::Method method : kBuiltinMethods) {
        const renderer::Render native = render_native(s, std::nullopt, method);
        for (const auto& row : gl.fidelity.entries) {
            if (row.subject.rfind("objects[", 0) != 0) continue;
            const int object = std::stoi(row.subject.substr(8));
            const Error2 e = measure(native, gl.image, object_mask(native, object));
            const char* how = scene::to_string(method);
            std::cout << fmt::format(
                "gl bounds: {} {} {} ({}) on {} interior pixels, native {}: max relative {:.3g}, "
                "max absolute {:.3g}, {} pixel(s) over 1e-5 relative, bound {}\n",
                name, row.feature, row.subject, exporters::to_string(row.status), e.pixels, how,
                e.relative, e.absolute, e.over_residual,
                row.bound ? fmt::format("{:.3g} {}", row.bound->value,
                                        exporters::to_string(row.bound->kind))
                          : "none");
            INFO(name << " " << row.feature << " " << row.subject << " native " << how
                      << ": worst at (" << e.worst_i << ", " << e.worst_j << ") native "
                      << e.native_at_worst << " GL " << e.gl_at_worst);
            CHECK(e.pixels > 1000);
            REQUIRE(row.status != exporters::Fidelity::unsupported);
            if (row.status == exporters::Fidelity::exact) {
                CHECK(e.relative <= (row.bound ? row.bound->value : exporters::gl::kFloatResidual));
                CHECK(e.over_residual <= 0.005 * double(e.pixels));
            } else {
                CHECK(e.absolute <= row.bound->value);
            }
        }
    }
}

TEST_CASE("gl builtin: the Gouraud scenes agree with native Gouraud to the float residual") {
    check_rows("tessellated-sphere-gouraud");
    check_rows("teapot-gouraud");
}

TEST_CASE("gl builtin: the flat scenes agree with native flat within the derived bound") {
    check_rows("tessellated-sphere-flat");
    check_rows("teapot-flat");
}

TEST_CASE("gl builtin: an unlit sphere (tessellated for GL) is exact inside its silhouette") {
    check_rows("ambient-only");
}

TEST_CASE(
    "gl builtin: a floor clipped at the near plane is depth-cued exactly, before near, "
    "between and beyond far") {
    check_rows("depth-cue-outside-range");
}

TEST_CASE("gl builtin: the Phong scenes say what GL cannot draw") {
    const auto e = exporters::gl::export_scene(
        scene::load_scene(fs::path(SHADECHECK_SCENES) / "teapot-gouraud.json"));
    const auto unsupported = e.fidelity.with(exporters::Fidelity::unsupported);
    REQUIRE(unsupported.size() == 1);
    CHECK(unsupported[0]->feature == "specular.phong");
    const auto phong = exporters::gl::export_scene(builtin("phong-m11"));
    bool sphere = false;
    for (const auto* row : phong.fidelity.with(exporters::Fidelity::unsupported))
        sphere |= row->feature == "shape.sphere";
    CHECK(sphere);
}

/// A Gouraud mistake, planted as the scene it shades like (`plant`), must be
/// far outside GL's bound on both Gouraud scenes, where the correct one is in.
void check_planted(const char* mistake, scene::Scene (*plant)(scene::Scene)) {
    for (const char* name : {"tessellated-sphere-gouraud", "teapot-gouraud"}) {
        const scene::Scene s = builtin(name);
        const auto gl = render_gl(s);
        const renderer::Render good = render_native(s, std::nullopt, scene::Method::raytrace);
        const renderer::Render bad = render_native(plant(s), std::nullopt, scene::Method::raytrace);
        const std::vector<bool> mask = object_mask(good, -1);
        const Error2 ok = measure(good, gl.image, mask), wrong = measure(bad, gl.image, mask);
        std::cout << fmt::format(
            "gl planted bug: {}: correct Gouraud {:.3g}, {} {:.3g} (max relative on interior "
            "pixels; the row's bound is {:.3g})\n",
            name, ok.relative, mistake, wrong.relative, exporters::gl::kMeshResidual);
        CHECK(ok.relative <= exporters::gl::kMeshResidual);
        CHECK(wrong.relative > 100 * exporters::gl::kMeshResidual);
    }
}

TEST_CASE(
    "gl builtin: a planted Gouraud bug (each vertex lit with a neighbour's normal) fails "
    "against GL") {
    check_planted("neighbour's normal", neighbour_normals);
}

TEST_CASE("gl builtin: a planted Gouraud bug (two barycentric weights swapped) fails against GL") {
    check_planted("swapped barycentrics", swapped_barycentrics);
}

}  // namespace
}  // namespace shadecheck::test
