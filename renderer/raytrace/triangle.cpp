#include "renderer/raytrace/triangle.h"

#include <cmath>
#include <limits>

namespace shadecheck::renderer::raytrace {

TriangleRay::TriangleRay(const Ray& ray) : m_origin(ray.o) {
    const Vec3 a = ray.d.cwiseAbs();
    m_kz = a.x() > a.y() ? (a.x() > a.z() ? 0 : 2) : (a.y() > a.z() ? 1 : 2);
    const int kx = (m_kz + 1) % 3, ky = (kx + 1) % 3;
    const Vec3 d(ray.d[kx], ray.d[ky], ray.d[m_kz]);
    m_sx = -d.x() / d.z();
    m_sy = -d.y() / d.z();
    m_sz = 1.0 / d.z();
}

namespace {

/// TriangleRay::intersect with the permutation fixed at compile time
/// (kz the dominant axis), so the permuted coordinates stay in registers.
template <int kz>
std::optional<TriangleHit> intersect_permuted(const Vec3& o, double sx, double sy, double sz,
                                              const Vec3& p0, const Vec3& p1, const Vec3& p2,
                                              double t_min, double t_max) {
    constexpr int kx = (kz + 1) % 3, ky = (kx + 1) % 3;
    // Vertices relative to the origin, permuted so that the ray runs along +z,
    // then sheared so that it is the z axis itself.
    Vec3 q[3];
    const Vec3* p[3] = {&p0, &p1, &p2};
    for (int k = 0; k < 3; ++k) {
        const Vec3 r = *p[k] - o;
        q[k] = {r[kx] + sx * r[kz], r[ky] + sy * r[kz], r[kz]};
    }
    // Edge functions: e_k is twice the signed area opposite vertex k as seen
    // along the ray. A shared edge gives exactly negated values in its two
    // triangles, so the sign test below leaves no crack.
    const double e0 = q[1].x() * q[2].y() - q[1].y() * q[2].x();
    const double e1 = q[2].x() * q[0].y() - q[2].y() * q[0].x();
    const double e2 = q[0].x() * q[1].y() - q[0].y() * q[1].x();
    if ((e0 < 0 || e1 < 0 || e2 < 0) && (e0 > 0 || e1 > 0 || e2 > 0)) return std::nullopt;
    const double det = e0 + e1 + e2;
    if (det == 0 || !std::isfinite(det)) return std::nullopt;
    // A ray in (or within rounding of) the triangle's plane: the edge signs are
    // rounding noise, and so would be the hit. With Q_k = |q_k.x| + |q_k.y|
    // and M_k = Q_k + 3|q_k.z| ≥ |v_k − o|₁ (as |sx|, |sy| ≤ 1), q_k is
    // accurate to ~3ε·M_k and det to ~6ε·Σ(M_i·Q_j + Q_i·M_j); a det within a
    // few times that bound is no evidence of a hit.
    double Q[3], M[3];
    for (int k = 0; k < 3; ++k) {
        Q[k] = std::abs(q[k].x()) + std::abs(q[k].y());
        M[k] = Q[k] + 3 * std::abs(q[k].z());
    }
    const double noise = 32 * std::numeric_limits<double>::epsilon() *
                         (M[0] * (Q[1] + Q[2]) + M[1] * (Q[2] + Q[0]) + M[2] * (Q[0] + Q[1]));
    if (std::abs(det) <= noise) return std::nullopt;
    // t = Σ b_k z_k with b_k = e_k / det: a convex combination of the
    // vertices' depths along the ray, so the hit stays on the triangle.
    const double t_scaled = (e0 * q[0].z() + e1 * q[1].z() + e2 * q[2].z()) * sz;
    const double inv_det = 1.0 / det;
    const double t = t_scaled * inv_det;
    if (!(t > t_min && t < t_max)) return std::nullopt;
    return TriangleHit{t, e1 * inv_det, e2 * inv_det};
}

}  // namespace

std::optional<TriangleHit> TriangleRay::intersect(const Vec3& p0, const Vec3& p1, const Vec3& p2,
                                                  double t_min, double t_max) const {
    switch (m_kz) {
        case 0:
            return intersect_permuted<0>(m_origin, m_sx, m_sy, m_sz, p0, p1, p2, t_min, t_max);
        case 1:
            return intersect_permuted<1>(m_origin, m_sx, m_sy, m_sz, p0, p1, p2, t_min, t_max);
        default:
            return intersect_permuted<2>(m_origin, m_sx, m_sy, m_sz, p0, p1, p2, t_min, t_max);
    }
}

std::optional<TriangleHit> intersect_triangle_watertight(const Ray& ray, const Vec3& p0,
                                                         const Vec3& p1, const Vec3& p2,
                                                         double t_min, double t_max) {
    return TriangleRay(ray).intersect(p0, p1, p2, t_min, t_max);
}

}  // namespace shadecheck::renderer::raytrace
