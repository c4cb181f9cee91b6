#pragma once
/// Attenuation through POV-Ray's light fade (docs/povray.md, the mapping's fade row):
///
///   colour · 2 / (1 + (d/D)^p)      (fade_distance D, fade_power p)
///
/// With p the power of the one distance term of 1/(c1 + c_p·d^p), D =
/// (c1/c_p)^(1/p) and the colour scaled by 1/(2·c1) this is exactly
/// 1/(c1 + c_p·d^p). Inverse square is c1 → 0 (a tiny c1); two distance terms
/// (c2 and c3 both non-zero) are fitted; the min(·, 1) clamp has no
/// counterpart and matters only where c1 + c2·d + c3·d² < 1.
#include <optional>

#include "exporters/fidelity.h"
#include "exporters/povray/bounds.h"
#include "scene/scene.h"

namespace shadecheck::exporters::povray {

/// What to write on one light: its colour is Ip·colour_scale; fade only when
/// `power` is set.
struct LightFade {
    double colour_scale = 1;
    std::optional<double> power;     ///< fade_power p
    std::optional<double> distance;  ///< fade_distance D
    /// POV-Ray's factor at distance d (colour_scale included).
    double at(double d) const;
};

struct FadeMapping {
    LightFade fade;
    FidelityEntry entry;
};

/// The relative size of the tiny c1 that stands in for c1 = 0: the relative
/// error c1/(c_p·d^p) stays below this for d ≥ the nearest geometry.
inline constexpr double kTinyC1 = 1e-10;

/// POV-Ray ignores fade_distance at or below this (point.cpp: Attenuate_Light).
inline constexpr double kMinFadeDistance = 1e-10;

/// Maps one point light's attenuation. `reach` bounds the distances from the
/// light to any surface; `subject` names the light ("lights[0]").
FadeMapping map_attenuation(const scene::Attenuation& a, const DistanceRange& reach,
                            const std::string& subject);

/// The unit vector from P towards `light` and the native f_att it arrives
/// with at P (1 for a directional light): what the derived bounds evaluate,
/// from the native equation's own light_vector and attenuation_factor
/// (renderer/illumination.h).
struct LightAt {
    Vec3 L;
    double f_att = 1;
};
LightAt native_light_at(const scene::Light& light, const Vec3& P);

/// The largest f_att a point at distance ≥ reach.min can receive (∞ when
/// unbounded).
double max_attenuation(const scene::Attenuation& a, const DistanceRange& reach);

}  // namespace shadecheck::exporters::povray
