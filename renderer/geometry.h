#pragma once
/// Geometry shared by every method: triangle normals, ray–sphere
/// intersection.
#include <cstdint>
#include <optional>

#include "renderer/camera.h"

namespace shadecheck::renderer {

/// A ray's hit on a triangle: t and the weights (b1, b2) of vertices 1 and 2.
struct TriangleHit {
    double t, b1, b2;
};

/// The value at weights (b1, b2) of vertices 1 and 2 (b0 = 1 − b1 − b2) of
/// a, b, c given at a triangle's vertices: b0·a + b1·b + b2·c.
inline Vec3 interpolate(const Vec3& a, const Vec3& b, const Vec3& c, double b1, double b2) {
    return (1.0 - b1 - b2) * a + b1 * b + b2 * c;
}

/// The geometric (face) normal of a triangle, unit, counter-clockwise
/// vertices seen from the side it points to; zero for a degenerate one.
Vec3 face_normal(const scene::TriangleMesh& mesh, std::uint32_t tri);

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
