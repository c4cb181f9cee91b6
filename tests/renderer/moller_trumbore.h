#pragma once
// Möller–Trumbore ray–triangle intersection: the tests' independent oracle
// for visibility (the renderer itself uses the watertight test of
// renderer/raytrace/triangle.h).
#include <cmath>
#include <optional>

#include "renderer/camera.h"
#include "renderer/geometry.h"

namespace shadecheck::test {

/// t and the weights (b1, b2) of vertices 1 and 2 for t in (t_min, t_max); no
/// culling; empty for a ray parallel to the plane or non-finite input.
inline std::optional<renderer::TriangleHit> intersect_triangle(const renderer::Ray& ray,
                                                               const Vec3& p0, const Vec3& p1,
                                                               const Vec3& p2, double t_min,
                                                               double t_max) {
    const Vec3 e1 = p1 - p0, e2 = p2 - p0;
    const Vec3 pvec = ray.d.cross(e2);
    const double det = e1.dot(pvec);
    if (det == 0 || !std::isfinite(det)) return std::nullopt;
    const double inv_det = 1.0 / det;
    const Vec3 tvec = ray.o - p0;
    const double b1 = tvec.dot(pvec) * inv_det;
    if (b1 < 0 || b1 > 1) return std::nullopt;
    const Vec3 qvec = tvec.cross(e1);
    const double b2 = ray.d.dot(qvec) * inv_det;
    if (b2 < 0 || b1 + b2 > 1) return std::nullopt;
    const double t = e2.dot(qvec) * inv_det;
    if (!(t > t_min && t < t_max)) return std::nullopt;
    return renderer::TriangleHit{t, b1, b2};
}

}  // namespace shadecheck::test
