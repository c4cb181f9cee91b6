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

std::optional<TriangleHit> intersect_triangle_watertight(const Ray& ray, const Vec3& p0,
                                                         const Vec3& p1, const Vec3& p2,
                                                         double t_min, double t_max) {
    return TriangleRay(ray).intersect(p0, p1, p2, t_min, t_max);
}

}  // namespace shadecheck::renderer::raytrace
