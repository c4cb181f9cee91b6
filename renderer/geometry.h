#pragma once
/// Ray–primitive intersection shared by every method.
#include <optional>

#include "renderer/camera.h"

namespace shadecheck::renderer {

/// Barycentric ray–triangle intersection (Möller–Trumbore). Returns t and the
/// weights (b1, b2) of vertices 1 and 2 for t in (t_min, t_max); no culling.
struct TriangleHit {
    double t, b1, b2;
};
std::optional<TriangleHit> intersect_triangle(const Ray& ray, const Vec3& p0, const Vec3& p1,
                                              const Vec3& p2, double t_min, double t_max);

/// A sphere in object space seen through world_from_object (an ellipsoid when
/// the transform scales unevenly).
struct SphereGeometry {
    Affine world_from_object;
    Affine object_from_world;
    Eigen::Matrix3d normal_from_object;  ///< inverse transpose of the linear part
    Vec3 center;                         ///< object space
    double radius;                       ///< object space
    bool untransformed;                  ///< object space is world space (the identity)

    SphereGeometry(const Affine& world_from_object, const Vec3& center, double radius);
    /// Nearest t in (t_min, t_max) along a world-space ray.
    std::optional<double> intersect(const Ray& ray, double t_min, double t_max) const;
    /// Unit outward normal at a world-space point on the surface.
    Vec3 normal_at(const Vec3& P) const;
    /// World-space axis-aligned bounds.
    Eigen::AlignedBox3d bounds() const;
};

}  // namespace shadecheck::renderer
