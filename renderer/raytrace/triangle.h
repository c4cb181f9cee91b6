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
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <cmath>
#include <limits>
#include <optional>

#include "renderer/camera.h"
#include "renderer/geometry.h"

namespace shadecheck::renderer::raytrace {

/// A world-space ray prepared once for many triangle tests: its direction's
/// dominant axis becomes z and a shear maps the ray onto the z axis.
class TriangleRay {
  public:
    explicit TriangleRay(const Ray& ray);  // inline, below

    /// The hit with t in (t_min, t_max), t in units of |ray.d|; empty on a
    /// miss, for a zero-area triangle or for non-finite input. The test forms
    /// cubic products of coordinates relative to the origin, so it holds for
    /// |v − o| up to about 1e100.
    std::optional<TriangleHit> intersect(const Vec3& p0, const Vec3& p1, const Vec3& p2,
                                         double t_min, double t_max) const;

    /// The dominant axis of the direction (0, 1, 2): intersect_axis<kz()>
    /// is intersect without the dispatch on it, for callers that test many
    /// triangles against one ray.
    int kz() const { return m_kz; }
    template <int kz>
    std::optional<TriangleHit> intersect_axis(const Vec3& p0, const Vec3& p1, const Vec3& p2,
                                              double t_min, double t_max) const;

    /// The first of intersect_axis<kz>'s tests (the signs of the edge
    /// functions) for two triangles at once, `a` and `b` each pointing to
    /// three vertices: bit 0 set when triangle a passes it, bit 1 when b
    /// does. The same operations in the same order, so the same values: a
    /// triangle whose bit is clear is one intersect rejects.
    template <int kz>
    unsigned edge_test_pair(const Vec3* a, const Vec3* b) const;

  private:
    Vec3 m_origin;
    int m_kz;                 ///< the dominant axis of d (x, y follow it cyclically)
    double m_sx, m_sy, m_sz;  ///< shear: x += sx·z, y += sy·z, z *= sz
};

/// One-off form of TriangleRay(ray).intersect(p0, p1, p2, t_min, t_max).
std::optional<TriangleHit> intersect_triangle_watertight(const Ray& ray, const Vec3& p0,
                                                         const Vec3& p1, const Vec3& p2,
                                                         double t_min, double t_max);

namespace detail {

/// TriangleRay::intersect with the permutation fixed at compile time
/// (kz the dominant axis), so the permuted coordinates stay in registers.
template <int kz>
inline std::optional<TriangleHit> intersect_permuted(const Vec3& o, double sx, double sy, double sz,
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
    // t = Σ b_k z_k with b_k = e_k / det: a convex combination of the
    // vertices' depths along the ray, so the hit stays on the triangle.
    const double t_scaled = (e0 * q[0].z() + e1 * q[1].z() + e2 * q[2].z()) * sz;
    const double inv_det = 1.0 / det;
    const double t = t_scaled * inv_det;
    if (!(t > t_min && t < t_max)) return std::nullopt;
    // (Tested after t, which rejects more often; the order changes no result.)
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
    return TriangleHit{t, e1 * inv_det, e2 * inv_det};
}

}  // namespace detail

inline TriangleRay::TriangleRay(const Ray& ray) : m_origin(ray.o) {
    const double ax = std::abs(ray.d.x()), ay = std::abs(ray.d.y()), az = std::abs(ray.d.z());
    m_kz = ax > ay ? (ax > az ? 0 : 2) : (ay > az ? 1 : 2);
    const int kx = (m_kz + 1) % 3, ky = (kx + 1) % 3;
    const double dx = ray.d[kx], dy = ray.d[ky], dz = ray.d[m_kz];
    m_sx = -dx / dz;
    m_sy = -dy / dz;
    m_sz = 1.0 / dz;
}

template <int kz>
inline unsigned TriangleRay::edge_test_pair(const Vec3* a, const Vec3* b) const {
    constexpr int kx = (kz + 1) % 3, ky = (kx + 1) % 3;
#if defined(__SSE2__)
    const __m128d ox = _mm_set1_pd(m_origin[kx]), oy = _mm_set1_pd(m_origin[ky]),
                  oz = _mm_set1_pd(m_origin[kz]);
    const __m128d sx = _mm_set1_pd(m_sx), sy = _mm_set1_pd(m_sy);
    __m128d qx[3], qy[3];
    for (int k = 0; k < 3; ++k) {
        const __m128d rx = _mm_sub_pd(_mm_set_pd(b[k][kx], a[k][kx]), ox);
        const __m128d ry = _mm_sub_pd(_mm_set_pd(b[k][ky], a[k][ky]), oy);
        const __m128d rz = _mm_sub_pd(_mm_set_pd(b[k][kz], a[k][kz]), oz);
        qx[k] = _mm_add_pd(rx, _mm_mul_pd(sx, rz));
        qy[k] = _mm_add_pd(ry, _mm_mul_pd(sy, rz));
    }
    const __m128d e0 = _mm_sub_pd(_mm_mul_pd(qx[1], qy[2]), _mm_mul_pd(qy[1], qx[2]));
    const __m128d e1 = _mm_sub_pd(_mm_mul_pd(qx[2], qy[0]), _mm_mul_pd(qy[2], qx[0]));
    const __m128d e2 = _mm_sub_pd(_mm_mul_pd(qx[0], qy[1]), _mm_mul_pd(qy[0], qx[1]));
    const __m128d zero = _mm_setzero_pd();
    const __m128d neg = _mm_or_pd(_mm_or_pd(_mm_cmplt_pd(e0, zero), _mm_cmplt_pd(e1, zero)),
                                  _mm_cmplt_pd(e2, zero));
    const __m128d pos = _mm_or_pd(_mm_or_pd(_mm_cmpgt_pd(e0, zero), _mm_cmpgt_pd(e1, zero)),
                                  _mm_cmpgt_pd(e2, zero));
    return ~unsigned(_mm_movemask_pd(_mm_and_pd(neg, pos))) & 3u;
#else
    unsigned pass = 0;
    const Vec3* tri[2] = {a, b};
    for (int t = 0; t < 2; ++t) {
        double qx[3], qy[3];
        for (int k = 0; k < 3; ++k) {
            const Vec3 r = tri[t][k] - m_origin;
            qx[k] = r[kx] + m_sx * r[kz];
            qy[k] = r[ky] + m_sy * r[kz];
        }
        const double e0 = qx[1] * qy[2] - qy[1] * qx[2];
        const double e1 = qx[2] * qy[0] - qy[2] * qx[0];
        const double e2 = qx[0] * qy[1] - qy[0] * qx[1];
        if (!((e0 < 0 || e1 < 0 || e2 < 0) && (e0 > 0 || e1 > 0 || e2 > 0))) pass |= 1u << t;
    }
    return pass;
#endif
}

template <int kz>
inline std::optional<TriangleHit> TriangleRay::intersect_axis(const Vec3& p0, const Vec3& p1,
                                                              const Vec3& p2, double t_min,
                                                              double t_max) const {
    return detail::intersect_permuted<kz>(m_origin, m_sx, m_sy, m_sz, p0, p1, p2, t_min, t_max);
}

inline std::optional<TriangleHit> TriangleRay::intersect(const Vec3& p0, const Vec3& p1,
                                                         const Vec3& p2, double t_min,
                                                         double t_max) const {
    switch (m_kz) {
        case 0:
            return intersect_axis<0>(p0, p1, p2, t_min, t_max);
        case 1:
            return intersect_axis<1>(p0, p1, p2, t_min, t_max);
        default:
            return intersect_axis<2>(p0, p1, p2, t_min, t_max);
    }
}

}  // namespace shadecheck::renderer::raytrace
