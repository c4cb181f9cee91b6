#include "renderer/geometry.h"

#include <cmath>

namespace shadecheck::renderer {

std::optional<TriangleHit> intersect_triangle(const Ray& ray, const Vec3& p0, const Vec3& p1,
                                              const Vec3& p2, double t_min, double t_max) {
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
    return TriangleHit{t, b1, b2};
}

SphereGeometry::SphereGeometry(const Affine& world_from_object_, const Vec3& center_,
                               double radius_)
    : world_from_object(world_from_object_), object_from_world(world_from_object_.inverse()),
      normal_from_object(world_from_object_.linear().inverse().transpose()), center(center_),
      radius(radius_), untransformed(world_from_object_.matrix().isIdentity(0.0)) {}

std::optional<double> SphereGeometry::intersect(const Ray& ray, double t_min,
                                                double t_max) const {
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
