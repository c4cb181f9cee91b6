// GL against the native renderer on the built-in scenes GL can draw (their
// Blinn twins: GL has no R·V), every fidelity row held to its bound on the
// interior pixels of its subject, and the planted bug: a Gouraud that
// lights each vertex with a neighbouring vertex's normal fails against GL.
#include <fmt/format.h>

#include <array>
#include <filesystem>
#include <iostream>

#include "renderer/surface_shader.h"
#include "renderer/world.h"
#include "tests/gl/gl_support.h"
#include "validate/closed_form_shading.h"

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

/// What explains the interior pixels where GL and native Gouraud differ by more
/// than the float residual: GL's coverage gave the pixel centre to the
/// neighbouring triangle across an edge it lies within `reach` pixels of
/// (llvmpipe snaps vertices to 1/256 pixel for coverage, so an edge moves by
/// at most √2/512), and GL's colour there is that triangle's Gouraud plane
/// extended to the centre (colours are interpolated from the unsnapped
/// vertices): where two triangles' colour gradients differ (Gouraud's kink
/// along an edge), the plane of one extended past the edge differs from the
/// other's by the jump times the distance.
/// The worst single-precision residual of GL's Gouraud against native on an
/// interior pixel that GL draws with the same triangle, relative: measured
/// 3.3e-5 (teapot), with room.
constexpr double kFloatWorst = 5e-5;

struct Explained {
    std::size_t over = 0;        ///< interior pixels over kFloatResidual
    std::size_t reassigned = 0;  ///< of those, matched by a neighbour's extended plane
    double farthest = 0;         ///< the largest distance outside that neighbour, pixels
    double rest_worst = 0;       ///< the worst relative error of the other pixels
};

Explained explain_over_residual(const scene::Scene& s, const renderer::Render& native,
                                const reference::LinearImage& gl, std::size_t limit) {
    const renderer::World world(s, s.render.shading);
    const renderer::CameraModel& cam = world.camera();
    const std::vector<bool> mask = object_mask(native, -1);
    const double reach = std::sqrt(2.0) / 512;
    Explained out;
    for (int j = 0; j < native.height; ++j)
        for (int i = 0; i < native.width; ++i) {
            const std::size_t p = std::size_t(j) * std::size_t(native.width) + std::size_t(i);
            const auto rel = [&](const Color& c) {
                double worst = 0;
                for (int k = 0; k < 3; ++k)
                    worst =
                        std::max(worst, std::abs(double(gl.rgb[3 * p + std::size_t(k)]) - c[k]) /
                                            std::max(std::abs(c[k]), 0.01));
                return worst;
            };
            if (!mask[p] || out.over >= limit) continue;
            const double own = rel(renderer::pixel(native, i, j));
            if (own <= exporters::gl::kFloatResidual) continue;
            ++out.over;
            bool found = false;
            double distance_found = 0;
            for (const renderer::MeshInstance& inst : world.meshes()) {
                const scene::TriangleMesh& mesh = inst.mesh;
                for (std::uint32_t t = 0; t < mesh.triangle_count() && !found; ++t) {
                    const auto& tri = mesh.triangles[t];
                    const validate::ScreenWeights w = validate::screen_weights(
                        cam,
                        {mesh.positions[tri[0]], mesh.positions[tri[1]], mesh.positions[tri[2]]},
                        i + 0.5, j + 0.5);
                    if (w.den == 0) continue;
                    // A neighbour only: outside the triangle, within the snap.
                    const double outside = w.outside();
                    if (outside == 0 || outside > reach) continue;
                    const std::array<double, 3> lp = w.perspective();
                    double sum = 0;
                    for (std::size_t v = 0; v < 3; ++v) sum += w.screen[v] / w.z[v];
                    if (std::abs(1 / sum - native.depth[p]) > 1e-3 * native.depth[p]) continue;
                    const double side = renderer::seen_side(world, mesh, t);
                    Color col = Color::Zero();
                    for (int v = 0; v < 3; ++v)
                        col += lp[std::size_t(v)] *
                               renderer::evaluate_at(world, world.material(inst, t),
                                                     mesh.positions[tri[v]],
                                                     side * mesh.normals[tri[v]]);
                    if (rel(col) <= exporters::gl::kFloatResidual)
                        found = true, distance_found = outside;
                }
            }
            out.reassigned += found;
            if (found)
                out.farthest = std::max(out.farthest, distance_found);
            else
                out.rest_worst = std::max(out.rest_worst, own);
        }
    return out;
}

TEST_CASE(
    "gl builtin: every Gouraud pixel over the float residual is GL giving a centre within its "
    "vertex snap of an edge to the neighbouring triangle") {
    for (const char* name : {"teapot-gouraud", "tessellated-sphere-gouraud"}) {
        const scene::Scene s = builtin(name);
        const auto gl = render_gl(s);
        const renderer::Render native = render_native(s, std::nullopt, scene::Method::raytrace);
        const Explained e = explain_over_residual(s, native, gl.image, 100000);
        std::cout << fmt::format(
            "gl residual: {}: {} interior pixel(s) over {:g} relative: {} given by GL to the "
            "neighbouring triangle (its plane extended {:.2g} px at most matches GL within "
            "{:g}), the other {} at most {:.3g} relative (single precision)\n",
            name, e.over, exporters::gl::kFloatResidual, e.reassigned, e.farthest,
            exporters::gl::kFloatResidual, e.over - e.reassigned, e.rest_worst);
        // Single precision alone stays within kFloatWorst; every pixel beyond
        // it is a centre within GL's vertex snap of an edge, given to the
        // neighbour.
        CHECK(e.rest_worst <= kFloatWorst);
        CHECK(e.farthest <= std::sqrt(2.0) / 512);
        // The explanation can fail: a Gouraud lit with a neighbour's normal is
        // over the residual on most pixels, and is explained by neither.
        const scene::Scene planted = neighbour_normals(s);
        const renderer::Render bad = render_native(planted, std::nullopt, scene::Method::raytrace);
        const Explained b = explain_over_residual(planted, bad, gl.image, 300);
        CHECK(b.over == 300);
        CHECK(b.rest_worst > 100 * kFloatWorst);
    }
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
