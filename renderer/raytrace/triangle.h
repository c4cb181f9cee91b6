#pragma once
/// Watertight ray–triangle intersection (Woop, Benthin and Wald 2013, as in
/// pbrt-v4), the ray tracer's triangle test. It has TriangleHit's
/// output convention (t, and the weights b1, b2 of vertices 1 and 2; no
/// culling) and two properties Möller–Trumbore lacks in floating point:
/// a ray through an edge shared by two triangles (with identical vertex
/// coordinates) hits at least one of them, and a reported hit lies within
/// rounding of the triangle even for rays in or near its plane, so it never
/// falls outside the triangle's bounding box (which the BVH relies on): a ray
/// so close to the triangle's plane that the sum of the edge functions is
/// within a few times its rounding error is a miss (rays within an angle of
/// about 1e-13·distance/size of the plane).
#include <optional>

#include "renderer/camera.h"
#include "renderer/geometry.h"

namespace shadecheck::renderer::raytrace {

/// A world-space ray prepared once for many triangle tests: its direction's
/// dominant axis becomes z and a shear maps the ray onto the z axis.
class TriangleRay {
  public:
    explicit TriangleRay(const Ray& ray);

    /// The hit with t in (t_min, t_max), t in units of |ray.d|; empty on a
    /// miss, for a zero-area triangle or for non-finite input. The test forms
    /// cubic products of coordinates relative to the origin, so it holds for
    /// |v − o| up to about 1e100.
    std::optional<TriangleHit> intersect(const Vec3& p0, const Vec3& p1, const Vec3& p2,
                                         double t_min, double t_max) const;

  private:
    Vec3 m_origin;
    int m_kz;                 ///< the dominant axis of d (x, y follow it cyclically)
    double m_sx, m_sy, m_sz;  ///< shear: x += sx·z, y += sy·z, z *= sz
};

/// One-off form of TriangleRay(ray).intersect(p0, p1, p2, t_min, t_max).
std::optional<TriangleHit> intersect_triangle_watertight(const Ray& ray, const Vec3& p0,
                                                         const Vec3& p1, const Vec3& p2,
                                                         double t_min, double t_max);

}  // namespace shadecheck::renderer::raytrace
