#pragma once
// Test support for shadow oracles: a brute-force reference (one shadow ray
// against every primitive, no acceleration structure), the scene camera's
// visible points, and a tally of an oracle's answers against the reference.
// Fine for test scenes of a few hundred triangles.
#include <algorithm>
#include <limits>
#include <vector>

#include "moller_trumbore.h"
#include "renderer/illumination.h"
#include "renderer/raster/rasterizer.h"
#include "renderer/shadows.h"
#include "renderer/surface_shader.h"

namespace shadecheck::test {

/// Unit direction from P towards light l.
inline Vec3 to_light(const scene::Light& light, const Vec3& P) {
    if (light.type == scene::LightType::directional) return -light.direction.normalized();
    return (light.position - P).normalized();
}

/// S ∈ {0, 1} by one shadow ray tested against every primitive of the world:
/// the origin moves 1e-9·max(1, |P|∞) along ±Ng towards the light and the
/// primitive P lies on is skipped.
class ReferenceShadows {
  public:
    explicit ReferenceShadows(const renderer::World& world) : m_world(world) {}
    double visibility(std::size_t l, const Vec3& P, const Vec3& Ng, std::uint32_t skip) const {
        const scene::Light& light = m_world.scene().lights[l];
        const Vec3 L = to_light(light, P);
        const double eps = 1e-9 * std::max(1.0, P.cwiseAbs().maxCoeff());
        const Vec3 o = P + (Ng.dot(L) >= 0 ? eps : -eps) * Ng;
        const double t_max = light.type == scene::LightType::directional
                                 ? std::numeric_limits<double>::infinity()
                                 : (light.position - o).norm();
        const renderer::Ray ray{o, L};
        for (const auto& m : m_world.meshes())
            for (std::uint32_t t = 0; t < m.mesh.triangle_count(); ++t) {
                if (m.first_primitive + t == skip) continue;
                const auto& tri = m.mesh.triangles[t];
                if (test::intersect_triangle(ray, m.mesh.positions[tri[0]],
                                             m.mesh.positions[tri[1]], m.mesh.positions[tri[2]], 0,
                                             t_max))
                    return 0;
            }
        for (const auto& s : m_world.spheres())
            if (s.primitive != skip && s.geometry.intersect(ray, 0, t_max)) return 0;
        return 1;
    }

  private:
    const renderer::World& m_world;
};

/// A visible surface point of the scene camera: one per covered pixel.
struct Receiver {
    Vec3 P, Ng;  ///< Ng: unit geometric normal on the seen side
    std::uint32_t primitive;
    int i, j;
};

inline std::vector<Receiver> receivers(const renderer::World& world) {
    const renderer::raster::VisibilityBuffer vb = renderer::raster::rasterize(world);
    const renderer::CameraModel& cam = world.camera();
    std::vector<Receiver> out;
    for (int j = 0; j < vb.height; ++j)
        for (int i = 0; i < vb.width; ++i) {
            const renderer::SurfaceHit& h = vb.hits[std::size_t(j * vb.width + i)];
            if (h.primitive == renderer::kNoPrimitive) continue;
            const renderer::PrimitiveRef ref = world.resolve(h.primitive);
            Vec3 P, Ng;
            if (ref.sphere) {
                const renderer::Ray ray = cam.ray(i + 0.5, j + 0.5);
                P = ray.o + h.t * ray.d;
                Ng = renderer::facing_viewer(ref.sphere->geometry.normal_at(P), -ray.d);
            } else {
                const auto& m = ref.mesh->mesh;
                const auto& tri = m.triangles[ref.triangle];
                P = (1 - h.b1 - h.b2) * m.positions[tri[0]] + h.b1 * m.positions[tri[1]] +
                    h.b2 * m.positions[tri[2]];
                Ng = renderer::face_normal(m, ref.triangle);
                if (Ng.dot(cam.to_viewer(P)) < 0) Ng = -Ng;
            }
            out.push_back({P, Ng, h.primitive, i, j});
        }
    return out;
}

/// Receiver pixels of one light (those whose direct term the shader would
/// ask about: Ng·L > 0), split by the reference into truly lit and truly
/// shadowed, and how an oracle answered them.
struct Tally {
    int lit = 0, shadowed = 0;
    int acne = 0;        ///< truly lit, oracle says shadowed (S < ½)
    int leaks = 0;       ///< truly shadowed, oracle says lit (S ≥ ½)
    int fractional = 0;  ///< 0 < S < 1
    int invalid = 0;     ///< NaN or outside [0, 1]
    double agreement() const { return 1.0 - double(acne + leaks) / std::max(1, lit + shadowed); }
    double acne_fraction() const { return double(acne) / std::max(1, lit); }
    double leak_fraction() const { return double(leaks) / std::max(1, shadowed); }
};

template <class Keep>
inline Tally tally(const renderer::World& world, const renderer::ShadowOracle& maps, std::size_t l,
                   const std::vector<Receiver>& points, const Keep& keep) {
    const ReferenceShadows ref(world);
    const scene::Light& light = world.scene().lights[l];
    Tally t;
    for (const Receiver& r : points) {
        if (r.Ng.dot(to_light(light, r.P)) <= 0 || !keep(r)) continue;
        const double truth = ref.visibility(l, r.P, r.Ng, r.primitive);
        const double S = maps.visibility(l, r.P, r.Ng, r.primitive);
        if (!(S >= 0 && S <= 1)) ++t.invalid;
        if (S > 0 && S < 1) ++t.fractional;
        if (truth > 0)
            ++t.lit, t.acne += S < 0.5;
        else
            ++t.shadowed, t.leaks += S >= 0.5;
    }
    return t;
}

inline Tally tally(const renderer::World& world, const renderer::ShadowOracle& maps, std::size_t l,
                   const std::vector<Receiver>& points) {
    return tally(world, maps, l, points, [](const Receiver&) { return true; });
}

}  // namespace shadecheck::test
