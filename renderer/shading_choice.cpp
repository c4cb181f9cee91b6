#include "renderer/shading_choice.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>

#include "renderer/surface_shader.h"

namespace shadecheck::renderer {

namespace {

bool normals_are_face_normals(const scene::TriangleMesh& mesh) {
    if (!mesh.has_vertex_normals()) return true;
    for (std::uint32_t t = 0; t < mesh.triangle_count(); ++t) {
        const Vec3 n = face_normal(mesh, t);
        for (auto v : mesh.triangles[t])
            if (std::abs(std::abs(mesh.normals[v].dot(n)) - 1.0) > 1e-12) return false;
    }
    return true;
}

bool lights_and_viewer_at_infinity(const World& world) {
    if (!world.camera().orthographic()) return false;
    return std::all_of(
        world.scene().lights.begin(), world.scene().lights.end(),
        [](const scene::Light& l) { return l.type == scene::LightType::directional; });
}

struct WorstError {
    double error = 0;  ///< relative to max(1, peak)
    std::uint32_t tri = 0;
};

Vec3 vertex_normal(const scene::TriangleMesh& mesh, std::uint32_t t, int c) {
    return mesh.has_vertex_normals() ? mesh.normals[mesh.triangles[t][std::size_t(c)]]
                                     : face_normal(mesh, t);
}

/// Gouraud's error against per-pixel Phong on one triangle, at a 5×5 grid.
double gouraud_error(const World& world, const MeshInstance& inst, std::uint32_t t) {
    const scene::TriangleMesh& mesh = inst.mesh;
    const scene::Material& material = world.material(inst, t);
    const auto& tri = mesh.triangles[t];
    const double side = seen_side(world, mesh, t);
    Color corner[3];
    for (int c = 0; c < 3; ++c)
        corner[c] = evaluate_at(world, material, mesh.positions[tri[std::size_t(c)]],
                                side * vertex_normal(mesh, t, c));
    constexpr int n = 4;
    double worst = 0, peak = 1;
    for (int i = 0; i <= n; ++i) {
        for (int j = 0; i + j <= n; ++j) {
            const double b1 = double(i) / n, b2 = double(j) / n, b0 = 1 - b1 - b2;
            const Vec3 P = b0 * mesh.positions[tri[0]] + b1 * mesh.positions[tri[1]] +
                           b2 * mesh.positions[tri[2]];
            const Vec3 N = b0 * vertex_normal(mesh, t, 0) + b1 * vertex_normal(mesh, t, 1) +
                           b2 * vertex_normal(mesh, t, 2);
            const Color phong = evaluate_at(world, material, P, side * N);
            const Color gouraud = b0 * corner[0] + b1 * corner[1] + b2 * corner[2];
            worst = std::max(worst, (phong - gouraud).abs().maxCoeff());
            peak = std::max(peak, phong.maxCoeff());
        }
    }
    return worst / peak;
}

}  // namespace

AutoShading choose_shading(const World& world, const MeshInstance& inst) {
    const scene::TriangleMesh& mesh = inst.mesh;
    if (normals_are_face_normals(mesh) && lights_and_viewer_at_infinity(world))
        return {scene::Shading::flat,
                "flat is exact: faceted mesh, orthographic viewer and directional lights"};
    const auto n_tri = std::uint32_t(mesh.triangle_count());
    const WorstError worst = tbb::parallel_reduce(
        tbb::blocked_range<std::uint32_t>(0, n_tri, 256), WorstError{},
        [&](const tbb::blocked_range<std::uint32_t>& r, WorstError w) {
            for (std::uint32_t t = r.begin(); t != r.end(); ++t) {
                const double e = gouraud_error(world, inst, t);
                if (e > w.error) w = {e, t};
            }
            return w;
        },
        [](const WorstError& a, const WorstError& b) {
            return b.error > a.error || (b.error == a.error && b.tri < a.tri) ? b : a;
        });
    if (worst.error <= kAutoGouraudTolerance)
        return {scene::Shading::gouraud,
                fmt::format("gouraud is within {:g} of per-pixel Phong on every triangle "
                            "(worst {:.2g})",
                            kAutoGouraudTolerance, worst.error)};
    return {scene::Shading::phong,
            fmt::format("phong: gouraud would be off by {:.3g} (relative) at triangle {}, "
                        "over the {:g} tolerance",
                        worst.error, worst.tri, kAutoGouraudTolerance)};
}

}  // namespace shadecheck::renderer
