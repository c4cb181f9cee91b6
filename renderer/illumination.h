#pragma once
/// The classical illumination equation, in one place (DESIGN.md):
///
///   I = Ia·ka·Od + Σ_lights S·f_att·Ip·[ kd·Od·max(N·L,0) + ks·Os·spec ]
///
/// spec = max(R·V,0)^m with R = 2N(N·L) − L (Phong) or max(N·H,0)^m with
/// H = (L+V)/|L+V| (Blinn); spec = 0 where N·L ≤ 0. Every rendering method
/// (flat, Gouraud, Phong; raster and ray tracing) calls these functions, but
/// for one mirror of them: Phong mesh pixels are shaded in batches by
/// SurfaceShader::shade_batch (shade_batch.cpp), which performs these
/// functions' operations in their order over a batch, and is held to them
/// bit for bit by tests/renderer/shade_batch_test.cpp. A change here must be
/// made there too; that test fails until it is.
#include <span>

#include "scene/scene.h"

namespace shadecheck::renderer {

/// A point being shaded. World space; N, V unit; N faces the viewer (N·V ≥ 0:
/// two-sided lighting). V points from P towards the eye.
struct SurfacePoint {
    Vec3 P;
    Vec3 N;
    Vec3 V;
};

/// The unit vector from P towards a light, and the distance to it (infinite
/// for directional lights).
struct LightVector {
    Vec3 L;
    double d;
};

LightVector light_vector(const scene::Light& light, const Vec3& P);

/// f_att: none → 1; inverse_square → 1/d²; quadratic → min(1/(c1 + c2·d + c3·d²), 1).
/// Directional lights are never attenuated (call with d = ∞ gives 1 for them).
double attenuation_factor(const scene::Light& light, double d);

/// max(R·V,0)^m (Phong) or max(N·H,0)^m (Blinn); 0 where N·L ≤ 0.
double specular_factor(scene::Highlight highlight, double m, const Vec3& N, const Vec3& L,
                       const Vec3& V);

/// Ia·ka·Od.
Color ambient_term(const Color& Ia, const scene::Material& material);

/// One light's unshadowed contribution f_att·Ip·[kd·Od·max(N·L,0) + ks·Os·spec].
Color direct_term(const scene::Light& light, const scene::Material& material,
                  const SurfacePoint& sp);

/// The whole equation. `shadow`, when not empty, holds S ∈ [0,1] per light
/// (scene order); empty means every light is visible.
Color shade(const scene::Scene& scene, const scene::Material& material, const SurfacePoint& sp,
            std::span<const double> shadow = {});

/// The depth-cue factor s at view depth z: s_near for z ≤ near, s_far for
/// z ≥ far, linear between.
double depth_cue_factor(const scene::DepthCue& cue, double z);

/// I' = s·I + (1 − s)·I_dc.
Color apply_depth_cue(const scene::DepthCue& cue, const Color& I, double z);

/// Flips N to face the viewer (N·V ≥ 0), the two-sided convention.
inline Vec3 facing_viewer(const Vec3& N, const Vec3& V) { return N.dot(V) < 0 ? Vec3(-N) : N; }

}  // namespace shadecheck::renderer
