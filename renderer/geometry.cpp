#include "renderer/geometry.h"

#include <cmath>

#include "renderer/illumination.h"

namespace shadecheck::renderer {

Vec3 face_normal(const scene::TriangleMesh& mesh, std::uint32_t tri) {
    const auto& t = mesh.triangles[tri];
    const Vec3 n = (mesh.positions[t[1]] - mesh.positions[t[0]])
                       .cross(mesh.positions[t[2]] - mesh.positions[t[0]]);
    return unit_or_zero(n);
}

SphereGeometry::SphereGeometry(const Affine& world_from_object_, const Vec3& center_,
                               double radius_)
    : world_from_object(world_from_object_),
      object_from_world(world_from_object_.inverse()),
      normal_from_object(world_from_object_.linear().inverse().transpose()),
      center(center_),
      radius(radius_),
      untransformed(world_from_object_.matrix().isIdentity(0.0)) {}

std::optional<double> SphereGeometry::intersect(const Ray& ray, double t_min, double t_max) const {
    // Solve |o' + t·d' − c|² = r² in object space; t stays the world-space parameter.
    // (The identity's product is exact for finite input: skip it.)
    const Vec3 o = untransformed ? Vec3(ray.o - center) : Vec3(object_from_world * ray.o - center);
    const Vec3 d = untransformed ? ray.d : Vec3(object_from_world.linear() * ray.d);
    const double a = d.squaredNorm();
    const double half_b = o.dot(d);
    const double c = o.squaredNorm() - radius * radius;
    const double disc = half_b * half_b - a * c;
    if (disc < 0 || a == 0) return std::nullopt;
    // Numerically stable roots (no cancellation between −b and √disc).
    const double sq = std::sqrt(disc);
    const double q = half_b > 0 ? -(half_b + sq) : -(half_b - sq);
    double t0 = q / a, t1 = q != 0 ? c / q : t0;
    if (t0 > t1) std::swap(t0, t1);
    if (t0 > t_min && t0 < t_max) return t0;
    if (t1 > t_min && t1 < t_max) return t1;
    return std::nullopt;
}

Vec3 SphereGeometry::normal_at(const Vec3& P) const {
    const Vec3 n_object = object_from_world * P - center;
    return (normal_from_object * n_object).normalized();
}

Eigen::AlignedBox3d SphereGeometry::bounds() const {
    const Vec3 c = world_from_object * center;
    const Eigen::Matrix3d M = world_from_object.linear() * radius;
    const Vec3 extent = M.rowwise().norm();
    return {c - extent, c + extent};
}

}  // namespace shadecheck::renderer
