#include "renderer/raytrace/ray_shadows.h"

#include <limits>

#include "renderer/illumination.h"

namespace shadecheck::renderer::raytrace {

namespace {

/// Half the diagonal of the world's bounds; 1 for an empty world.
double world_radius(const World& world) {
    const Eigen::AlignedBox3d& box = world.bounds();
    return box.isEmpty() ? 1.0 : std::max(0.5 * box.diagonal().norm(), 1e-300);
}

}  // namespace

RayShadows::RayShadows(const World& world, const Bvh& bvh, bool past_lights)
    : m_world(world), m_bvh(bvh), m_scene_radius(world_radius(world)), m_past_lights(past_lights) {}

double RayShadows::visibility(std::size_t light_index, const Vec3& P, const Vec3& Ng,
                              std::uint32_t primitive) const {
    const scene::Light& light = m_world.scene().lights[light_index];
    const LightVector lv = light_vector(light, P);
    const double side = Ng.dot(lv.L) >= 0 ? 1.0 : -1.0;
    const double scale = std::max(P.cwiseAbs().maxCoeff(), m_scene_radius);
    const Vec3 origin = P + side * kShadowOffset * scale * Ng;
    const std::uint32_t skip = primitive < m_world.triangle_count() ? primitive : kNoPrimitive;
    if (light.type == scene::LightType::directional)
        return m_bvh.any_hit({origin, lv.L}, 0.0, std::numeric_limits<double>::infinity(), skip)
                   ? 0.0
                   : 1.0;
    const Vec3 to_light = light.position - origin;
    const double d = to_light.norm();
    if (!(d > 0)) return 1.0;
    // Stop short of the light by the same relative offset: a light on a surface is not occluded by
    // it.
    const double t_max =
        m_past_lights ? std::numeric_limits<double>::infinity() : d - kShadowOffset * scale;
    return m_bvh.any_hit({origin, to_light / d}, 0.0, t_max, skip) ? 0.0 : 1.0;
}

}  // namespace shadecheck::renderer::raytrace
