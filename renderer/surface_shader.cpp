#include "renderer/surface_shader.h"

#include <algorithm>
#include <atomic>

#include "renderer/illumination.h"
#include "renderer/parallel.h"

namespace shadecheck::renderer {

namespace {

/// Faces or vertices per chunk when precomputing terms (each an evaluation of
/// the equation per light).
constexpr std::uint32_t kTermGrain = 512;

Vec3 centroid(const scene::TriangleMesh& mesh, std::uint32_t tri) {
    const auto& t = mesh.triangles[tri];
    return (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) / 3.0;
}

}  // namespace

void evaluate_terms(const World& world, const scene::Material& material, const Vec3& P,
                    const Vec3& N, Color* out) {
    const scene::Scene& s = world.scene();
    out[0] = ambient_term(s.ambient, material);
    const bool lit = usable(N);
    const SurfacePoint sp{P, lit ? unit_or_zero(N) : N, world.camera().to_viewer(P)};
    for (std::size_t l = 0; l < s.lights.size(); ++l)
        out[1 + l] = lit ? direct_term(s.lights[l], material, sp) : Color::Zero();
}

Color evaluate_at(const World& world, const scene::Material& material, const Vec3& P,
                  const Vec3& N) {
    const Vec3 V = world.camera().to_viewer(P);
    // A zero or non-finite normal cannot be lit; only the ambient term remains.
    if (!usable(N)) return ambient_term(world.scene().ambient, material);
    return shade(world.scene(), material, {P, unit_or_zero(N), V});
}

double seen_side(const World& world, const scene::TriangleMesh& mesh, std::uint32_t tri) {
    // (eye − P)·Ng has one sign over the whole plane of the triangle.
    const Vec3 P = centroid(mesh, tri);
    return seen_side(face_normal(mesh, tri), world.camera().to_viewer(P));
}

namespace {

/// P, V and the seen side of triangle `t` at weights (b1, b2): one function
/// (not inlined, so compiled once) for the shader and for the pass that
/// marks which side's terms it will read.
struct TrianglePoint {
    Vec3 P, V, Ng_front;
    double side;
};
[[gnu::noinline]] TrianglePoint triangle_point(const World& world, const MeshInstance& inst,
                                               std::uint32_t t, double b1, double b2) {
    const scene::TriangleMesh& mesh = inst.mesh;
    const auto& tri = mesh.triangles[t];
    const Vec3 P =
        interpolate(mesh.positions[tri[0]], mesh.positions[tri[1]], mesh.positions[tri[2]], b1, b2);
    const Vec3 V = world.camera().to_viewer(P);
    const Vec3& Ng_front = inst.face_normals[t];
    return {P, V, Ng_front, seen_side(Ng_front, V)};
}

}  // namespace

SurfaceShader::SurfaceShader(const World& world, const ShadowOracle* shadows,
                             std::span<const SurfaceHit> visible)
    : m_world(world), m_shadows(shadows), m_stride(1 + world.scene().lights.size()) {
    const auto& meshes = world.meshes();
    // Which triangles of flat and Gouraud meshes are seen, and from which side.
    std::vector<std::vector<std::uint8_t>> needed(meshes.size());
    bool any = false;
    for (std::size_t k = 0; k < meshes.size(); ++k)
        if (!visible.empty() && (meshes[k].shading == scene::Shading::flat ||
                                 meshes[k].shading == scene::Shading::gouraud)) {
            needed[k].assign(meshes[k].mesh.triangle_count(), 0);
            any = true;
        }
    if (any) {
        // Rows of pixels in parallel; a flag is only ever set, so relaxed
        // atomic ORs suffice.
        const std::size_t n = visible.size(), chunk = 4096;
        parallel_chunks(
            std::size_t(0), (n + chunk - 1) / chunk, std::size_t(1), [&](std::size_t c) {
                for (std::size_t p = c * chunk; p < std::min(n, (c + 1) * chunk); ++p) {
                    const SurfaceHit& hit = visible[p];
                    if (hit.primitive >= world.triangle_count()) continue;
                    const PrimitiveRef ref = world.resolve(hit.primitive);
                    auto& flags = needed[std::size_t(ref.mesh - meshes.data())];
                    if (flags.empty()) continue;
                    // Flat terms are one per face whatever the side.
                    const std::uint8_t bit =
                        ref.mesh->shading == scene::Shading::flat ||
                                triangle_point(world, *ref.mesh, ref.triangle, hit.b1, hit.b2)
                                        .side > 0
                            ? kFront
                            : kBack;
                    std::atomic_ref<std::uint8_t> flag(flags[ref.triangle]);
                    if (!(flag.load(std::memory_order_relaxed) & bit))
                        flag.fetch_or(bit, std::memory_order_relaxed);
                }
            });
    }
    m_terms.reserve(meshes.size());
    for (std::size_t k = 0; k < meshes.size(); ++k) {
        m_terms.push_back(precompute(meshes[k], needed[k]));
        const MeshInstance& m = meshes[k];
        if (m.shading == scene::Shading::phong && m.mesh.material_ids.empty())
            m_batch.push_back({m.first_primitive,
                               m.first_primitive + std::uint32_t(m.mesh.triangle_count()), int(k)});
    }
}

SurfaceShader::MeshTerms SurfaceShader::precompute(const MeshInstance& inst,
                                                   const std::vector<std::uint8_t>& needed) const {
    const scene::TriangleMesh& mesh = inst.mesh;
    const auto n_tri = std::uint32_t(mesh.triangle_count());
    const std::size_t S = m_stride;
    const bool all = needed.empty();
    const auto sides = [&](std::uint32_t t) -> std::uint8_t {
        return all ? kFront | kBack : needed[t];
    };
    MeshTerms out;
    if (inst.shading == scene::Shading::flat) {
        out.front.resize(S * n_tri);
        parallel_chunks(std::uint32_t(0), n_tri, kTermGrain, [&](std::uint32_t t) {
            if (!sides(t)) return;
            evaluate_terms(m_world, m_world.material(inst, t), centroid(mesh, t),
                           seen_side(m_world, mesh, t) * inst.face_normals[t], &out.front[S * t]);
        });
    } else if (inst.shading == scene::Shading::gouraud) {
        out.per_corner = !mesh.has_vertex_normals() || !mesh.material_ids.empty();
        const std::size_t n = out.per_corner ? 3 * std::size_t(n_tri) : mesh.positions.size();
        out.front.resize(S * n);
        out.back.resize(S * n);
        if (out.per_corner) {
            parallel_chunks(std::uint32_t(0), n_tri, kTermGrain, [&](std::uint32_t t) {
                const std::uint8_t side = sides(t);
                if (!side) return;
                const auto& tri = mesh.triangles[t];
                const scene::Material& material = m_world.material(inst, t);
                for (std::size_t c = 0; c < 3; ++c) {
                    const Vec3 N =
                        mesh.has_vertex_normals() ? mesh.normals[tri[c]] : inst.face_normals[t];
                    const std::size_t k = S * (3 * std::size_t(t) + c);
                    if (side & kFront)
                        evaluate_terms(m_world, material, mesh.positions[tri[c]], N, &out.front[k]);
                    if (side & kBack)
                        evaluate_terms(m_world, material, mesh.positions[tri[c]], -N, &out.back[k]);
                }
            });
        } else {
            // A vertex needs the sides of the seen triangles that use it.
            std::vector<std::uint8_t> vertex_sides(n, all ? kFront | kBack : 0);
            if (!all)
                for (std::uint32_t t = 0; t < n_tri; ++t)
                    for (auto v : mesh.triangles[t]) vertex_sides[v] |= needed[t];
            const scene::Material& material = m_world.material_of_object(inst.object);
            parallel_chunks(std::size_t(0), n, std::size_t(kTermGrain), [&](std::size_t v) {
                if (vertex_sides[v] & kFront)
                    evaluate_terms(m_world, material, mesh.positions[v], mesh.normals[v],
                                   &out.front[S * v]);
                if (vertex_sides[v] & kBack)
                    evaluate_terms(m_world, material, mesh.positions[v], -mesh.normals[v],
                                   &out.back[S * v]);
            });
        }
    }
    return out;
}

template <class Direct>
Color SurfaceShader::add_lights(const Color& I, const Vec3& P, const Vec3& Ng,
                                std::uint32_t primitive, const Direct& direct) const {
    return sum_lights(I, m_world.scene().lights.size(), direct,
                      [&](std::size_t l) { return visibility(l, P, Ng, primitive); });
}

Color SurfaceShader::finish(const Color& I, double depth) const {
    const auto& cue = m_world.scene().depth_cue;
    return cue ? apply_depth_cue(*cue, I, depth) : I;
}

PixelSample SurfaceShader::shade(const SurfaceHit& hit, int i, int j) const {
    if (hit.primitive == kNoPrimitive) return {m_world.scene().background, 0, Vec3::Zero(), 0};
    const PrimitiveRef ref = m_world.resolve(hit.primitive);
    if (ref.sphere) return shade_sphere(*ref.sphere, m_world.camera().ray(i + 0.5, j + 0.5), hit.t);
    const auto k = std::size_t(ref.mesh - m_world.meshes().data());
    return shade_triangle(*ref.mesh, m_terms[k], ref.triangle, hit.b1, hit.b2);
}

PixelSample SurfaceShader::shade_triangle(const MeshInstance& inst, const MeshTerms& terms,
                                          std::uint32_t t, double b1, double b2) const {
    const scene::TriangleMesh& mesh = inst.mesh;
    const auto& tri = mesh.triangles[t];
    // (b1, b2) weigh the vertex colours; (p1, p2), perspective-correct, place
    // P. They differ only for screen-space Gouraud, where visibility handed
    // over the screen-space weights (World::screen_weights).
    double p1 = b1, p2 = b2;
    if (m_world.gouraud_interpolation() == GouraudInterpolation::screen &&
        m_world.screen_weights(inst, t))
        m_world.perspective_from_screen(inst, t, b1, b2, p1, p2);
    const TrianglePoint tp = triangle_point(m_world, inst, t, p1, p2);
    const Vec3 &P = tp.P, &V = tp.V;
    const double side = tp.side;
    const Vec3 Ng = side * tp.Ng_front;
    const Vec3 N = inst.shading != scene::Shading::flat && mesh.has_vertex_normals()
                       ? mesh_shading_normal(interpolate(mesh.normals[tri[0]], mesh.normals[tri[1]],
                                                         mesh.normals[tri[2]], p1, p2),
                                             side, Ng)
                       : Ng;
    const std::uint32_t prim = inst.first_primitive + t;
    const scene::Material& material = m_world.material(inst, t);
    const std::size_t S = m_stride;
    Color I;
    if (inst.shading == scene::Shading::flat) {
        const Color* f = &terms.front[S * t];
        I = add_lights(f[0], P, Ng, prim, [&](std::size_t l) { return f[1 + l]; });
    } else if (inst.shading == scene::Shading::gouraud) {
        const auto& c = side > 0 ? terms.front : terms.back;
        const auto at = [&](std::size_t k) {
            return &c[S * (terms.per_corner ? 3 * std::size_t(t) + k : std::size_t(tri[k]))];
        };
        const Color *c0 = at(0), *c1 = at(1), *c2 = at(2);
        const double b0 = 1.0 - b1 - b2;
        const auto lerp = [&](std::size_t k) -> Color {
            return b0 * c0[k] + b1 * c1[k] + b2 * c2[k];
        };
        I = add_lights(lerp(0), P, Ng, prim, [&](std::size_t l) { return lerp(1 + l); });
    } else {
        const SurfacePoint sp{P, N, V};
        const auto& lights = m_world.scene().lights;
        const bool lit = usable(N);
        I = add_lights(ambient_term(m_world.scene().ambient, material), P, Ng, prim,
                       [&](std::size_t l) -> Color {
                           return lit ? direct_term(lights[l], material, sp) : Color::Zero();
                       });
    }
    const double depth = m_world.camera().view_depth(P);
    return {finish(I, depth), depth, N, std::uint32_t(inst.object + 1)};
}

PixelSample SurfaceShader::shade_sphere(const SphereInstance& sphere, const Ray& primary,
                                        double t) const {
    const Vec3 P = primary.o + t * primary.d;
    const Vec3 V = m_world.camera().to_viewer(P);
    const Vec3 N = facing_viewer(sphere.geometry.normal_at(P), V);
    const scene::Material& material = m_world.material_of_object(sphere.object);
    const SurfacePoint sp{P, N, V};
    const auto& lights = m_world.scene().lights;
    const Color I =
        add_lights(ambient_term(m_world.scene().ambient, material), P, N, sphere.primitive,
                   [&](std::size_t l) { return direct_term(lights[l], material, sp); });
    const double depth = m_world.camera().view_depth(P);
    return {finish(I, depth), depth, N, std::uint32_t(sphere.object + 1)};
}

}  // namespace shadecheck::renderer
