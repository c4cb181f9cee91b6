#include "renderer/raytrace/triangle.h"

#include <cmath>
#include <limits>

namespace shadecheck::renderer::raytrace {

std::optional<TriangleHit> intersect_triangle_watertight(const Ray& ray, const Vec3& p0,
                                                         const Vec3& p1, const Vec3& p2,
                                                         double t_min, double t_max) {
    return TriangleRay(ray).intersect(p0, p1, p2, t_min, t_max);
}

}  // namespace shadecheck::renderer::raytrace
