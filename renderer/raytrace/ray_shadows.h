#pragma once
/// Hard shadows by shadow rays through the BVH: S ∈ {0, 1}. Used by the ray
/// tracer and by the rasterizer's `--shadows ray` (visibility per pixel from
/// the BVH, the hybrid a practitioner would use).
#include "renderer/raytrace/bvh.h"
#include "renderer/shadows.h"

namespace shadecheck::renderer::raytrace {

/// The shadow-ray origin is P moved along ±Ng towards the light by
/// kShadowOffset × max(|P|∞, scene radius): relative to the magnitude of the
/// coordinates, so it is robust at any scene scale (no acne on a plane at
/// 1e5), yet ~1e9 times thinner than the scene, so occluders thicker than
/// that never leak. The triangle P lies on is skipped (a plane cannot shadow
/// itself); a sphere is not (the offset alone clears it, and a camera inside
/// a sphere must still see its far wall shadowed by the near one).
inline constexpr double kShadowOffset = 1e-9;

class RayShadows : public ShadowOracle {
  public:
    /// `past_lights`: a diagnostic (RenderOptions::shadow_rays_past_lights):
    /// rays to point lights go on past the light.
    RayShadows(const World& world, const Bvh& bvh, bool past_lights = false);
    double visibility(std::size_t light, const Vec3& P, const Vec3& Ng,
                      std::uint32_t primitive) const override;

  private:
    const World& m_world;
    const Bvh& m_bvh;
    double m_scene_radius;
    bool m_past_lights;
};

}  // namespace shadecheck::renderer::raytrace
