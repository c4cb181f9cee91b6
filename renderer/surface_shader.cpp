#include "renderer/surface_shader.h"

#include <tbb/parallel_for.h>

#include "renderer/illumination.h"

namespace shadecheck::renderer {

namespace {

Vec3 interpolate(const Vec3& a, const Vec3& b, const Vec3& c, double b1, double b2) {
    return (1.0 - b1 - b2) * a + b1 * b + b2 * c;
}

Vec3 centroid(const scene::TriangleMesh& mesh, std::uint32_t tri) {
    const auto& t = mesh.triangles[tri];
    return (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) / 3.0;
}

}  // namespace

Vec3 face_normal(const scene::TriangleMesh& mesh, std::uint32_t tri) {
    const auto& t = mesh.triangles[tri];
    const Vec3 n = (mesh.positions[t[1]] - mesh.positions[t[0]])
                       .cross(mesh.positions[t[2]] - mesh.positions[t[0]]);
    const double len = n.norm();
    return len > 0 && std::isfinite(len) ? Vec3(n / len) : Vec3::Zero();
}

Color evaluate_at(const World& world, const scene::Material& material, const Vec3& P,
                  const Vec3& N) {
    const Vec3 V = world.camera().to_viewer(P);
    const double len = N.norm();
    // A zero or non-finite normal cannot be lit; only the ambient term remains.
    if (!(len > 0) || !std::isfinite(len)) return ambient_term(world.scene().ambient, material);
    return shade(world.scene(), material, {P, N / len, V});
}

double seen_side(const World& world, const scene::TriangleMesh& mesh, std::uint32_t tri) {
    // (eye − P)·Ng has one sign over the whole plane of the triangle.
    const Vec3 P = centroid(mesh, tri);
    return face_normal(mesh, tri).dot(world.camera().to_viewer(P)) < 0 ? -1.0 : 1.0;
}

SurfaceShader::SurfaceShader(const World& world) : m_world(world), m_colours(world.meshes().size()) {
    for (std::size_t k = 0; k < world.meshes().size(); ++k) {
        const MeshInstance& inst = world.meshes()[k];
        const scene::TriangleMesh& mesh = inst.mesh;
        MeshColours& out = m_colours[k];
        const auto n_tri = std::uint32_t(mesh.triangle_count());
        if (inst.shading == scene::Shading::flat) {
            out.face.resize(n_tri);
            tbb::parallel_for(std::uint32_t(0), n_tri, [&](std::uint32_t t) {
                out.face[t] = evaluate_at(world, world.material(inst, t), centroid(mesh, t),
                                          seen_side(world, mesh, t) * face_normal(mesh, t));
            });
            m_evaluations += n_tri;
        } else if (inst.shading == scene::Shading::gouraud) {
            out.per_corner = !mesh.has_vertex_normals() || !mesh.material_ids.empty();
            if (out.per_corner) {
                out.vertex.resize(3 * std::size_t(n_tri));
                out.vertex_back.resize(out.vertex.size());
                tbb::parallel_for(std::uint32_t(0), n_tri, [&](std::uint32_t t) {
                    const auto& tri = mesh.triangles[t];
                    const scene::Material& material = world.material(inst, t);
                    for (std::size_t c = 0; c < 3; ++c) {
                        const Vec3 N = mesh.has_vertex_normals() ? mesh.normals[tri[c]]
                                                                 : face_normal(mesh, t);
                        const Vec3& P = mesh.positions[tri[c]];
                        out.vertex[3 * t + c] = evaluate_at(world, material, P, N);
                        out.vertex_back[3 * t + c] = evaluate_at(world, material, P, -N);
                    }
                });
                m_evaluations += 6 * std::size_t(n_tri);
            } else {
                const std::size_t n_v = mesh.positions.size();
                out.vertex.resize(n_v);
                out.vertex_back.resize(n_v);
                const scene::Material& material = world.material_of_object(inst.object);
                tbb::parallel_for(std::size_t(0), n_v, [&](std::size_t v) {
                    out.vertex[v] = evaluate_at(world, material, mesh.positions[v], mesh.normals[v]);
                    out.vertex_back[v] = evaluate_at(world, material, mesh.positions[v], -mesh.normals[v]);
                });
                m_evaluations += 2 * n_v;
            }
        }
    }
}

Color SurfaceShader::finish(const Color& I, double depth) const {
    const auto& cue = m_world.scene().depth_cue;
    return cue ? apply_depth_cue(*cue, I, depth) : I;
}

PixelSample SurfaceShader::shade(const SurfaceHit& hit, const Ray& primary) const {
    if (hit.primitive == kNoPrimitive) return {m_world.scene().background, 0, Vec3::Zero(), 0};
    const PrimitiveRef ref = m_world.resolve(hit.primitive);
    if (ref.sphere) return shade_sphere(*ref.sphere, primary, hit.t);
    const auto k = std::size_t(ref.mesh - m_world.meshes().data());
    return shade_triangle(*ref.mesh, m_colours[k], ref.triangle, hit.b1, hit.b2);
}

PixelSample SurfaceShader::shade_triangle(const MeshInstance& inst, const MeshColours& colours,
                                          std::uint32_t t, double b1, double b2) const {
    const scene::TriangleMesh& mesh = inst.mesh;
    const auto& tri = mesh.triangles[t];
    const Vec3 P = interpolate(mesh.positions[tri[0]], mesh.positions[tri[1]],
                               mesh.positions[tri[2]], b1, b2);
    const Vec3 V = m_world.camera().to_viewer(P);
    const Vec3 Ng = face_normal(mesh, t);
    const double side = Ng.dot(V) < 0 ? -1.0 : 1.0;
    Vec3 N = Ng;
    if (inst.shading != scene::Shading::flat && mesh.has_vertex_normals()) {
        const Vec3 n = interpolate(mesh.normals[tri[0]], mesh.normals[tri[1]],
                                   mesh.normals[tri[2]], b1, b2);
        if (n.norm() > 0 && std::isfinite(n.norm())) N = n.normalized();
    }
    N *= side;
    Color I;
    switch (inst.shading) {
        case scene::Shading::flat: I = colours.face[t]; break;
        case scene::Shading::gouraud: {
            const auto& c = side > 0 ? colours.vertex : colours.vertex_back;
            const auto idx = [&](std::size_t k) {
                return colours.per_corner ? 3 * std::size_t(t) + k : std::size_t(tri[k]);
            };
            I = (1.0 - b1 - b2) * c[idx(0)] + b1 * c[idx(1)] + b2 * c[idx(2)];
            break;
        }
        default:
            I = N.isZero() ? ambient_term(m_world.scene().ambient, m_world.material(inst, t))
                           : renderer::shade(m_world.scene(), m_world.material(inst, t), {P, N, V});
    }
    const double depth = m_world.camera().view_depth(P);
    return {finish(I, depth), depth, N, std::uint32_t(inst.object + 1)};
}

PixelSample SurfaceShader::shade_sphere(const SphereInstance& sphere, const Ray& primary,
                                        double t) const {
    const Vec3 P = primary.o + t * primary.d;
    const Vec3 V = m_world.camera().to_viewer(P);
    const Vec3 N = facing_viewer(sphere.geometry.normal_at(P), V);
    const Color I = renderer::shade(m_world.scene(), m_world.material_of_object(sphere.object), {P, N, V});
    const double depth = m_world.camera().view_depth(P);
    return {finish(I, depth), depth, N, std::uint32_t(sphere.object + 1)};
}

}  // namespace shadecheck::renderer
