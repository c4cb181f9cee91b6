#pragma once
/// The classical illumination equation, in one place (docs/design.md, "Conventions"):
///
///   I = Ia·ka·Od + Σ_lights S·f_att·Ip·[ kd·Od·max(N·L,0) + ks·Os·spec ]
///
/// spec = max(R·V,0)^m with R = 2N(N·L) − L (Phong) or max(N·H,0)^m with
/// H = (L+V)/|L+V| (Blinn); spec = 0 where N·L ≤ 0.
///
/// Each term is one small inline function here, and every evaluation of the
/// equation calls these functions: the one-pixel shader (flat, Gouraud,
/// Phong; raster and ray tracing), the batch shader (shade_batch.cpp, which
/// calls them per lane over a batch), the closed-form reference of the
/// benchmarks, and the exporters' derived bounds (exporters/, which link only
/// this header-only target, `shadecheck::illumination`, not the renderer).
/// A formula changed here changes all of them.
///
/// World space throughout; colours linear RGB; vectors named as in the seed.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>

#include "scene/scene.h"

namespace shadecheck::renderer {

// --- Vector steps ---------------------------------------------------------------
// Written out component by component, in Eigen's order for 3-vectors
// ((x + y) + z), and with selects instead of branches, so that the batch
// shader's loops over them vectorise; the values are Eigen's bit for bit.

/// a·b.
inline double dot(const Vec3& a, const Vec3& b) {
    return a.x() * b.x() + a.y() * b.y() + a.z() * b.z();
}

/// |v|.
inline double length(const Vec3& v) {
    return std::sqrt(dot(v, v));
}

/// v/|v|, or v itself where |v| = 0 (as Eigen's normalized()).
inline Vec3 normalized(const Vec3& v) {
    const double len = length(v);
    const bool scale = len > 0;
    return {scale ? v.x() / len : v.x(), scale ? v.y() / len : v.y(), scale ? v.z() / len : v.z()};
}

/// 0 < x < ∞ (false for NaN): std::isfinite's meaning for a length, written
/// as two comparisons so that loops over it vectorise (GCC 12 does not
/// vectorise std::isfinite).
inline bool finite_positive(double x) {
    return x > 0 && x <= std::numeric_limits<double>::max();
}

// --- Normals and the viewer ---------------------------------------------------

/// Whether a normal can be lit: positive, finite length. An unusable normal
/// leaves only the ambient term.
inline bool usable(const Vec3& n) {
    return finite_positive(length(n));
}

/// n/|n| where |n| is positive and finite, else the zero vector (one square root).
inline Vec3 unit_or_zero(const Vec3& n) {
    const double len = length(n);
    const bool unit = finite_positive(len);
    return {unit ? n.x() / len : 0.0, unit ? n.y() / len : 0.0, unit ? n.z() / len : 0.0};
}

/// +1 where the viewer sees the side a normal Ng points to (Ng·V ≥ 0), −1
/// where it sees the other side.
inline double seen_side(const Vec3& Ng, const Vec3& V) {
    return dot(Ng, V) < 0 ? -1.0 : 1.0;
}

/// Flips N to face the viewer (N·V ≥ 0), the two-sided convention.
inline Vec3 facing_viewer(const Vec3& N, const Vec3& V) {
    return dot(N, V) < 0 ? Vec3(-N) : N;
}

/// The shading normal of a mesh point (the normal choice): the unit
/// interpolated vertex normal turned to the seen side (`side`, from
/// seen_side of the face normal), or the seen side's face normal Ng where the
/// interpolated normal is zero or not finite (vertex normals that cancel).
inline Vec3 mesh_shading_normal(const Vec3& interpolated, double side, const Vec3& Ng) {
    const Vec3 n = unit_or_zero(interpolated);
    const bool use = n.x() != 0 || n.y() != 0 || n.z() != 0;
    return {use ? side * n.x() : Ng.x(), use ? side * n.y() : Ng.y(), use ? side * n.z() : Ng.z()};
}

/// V for a perspective camera: the unit vector from P towards the eye.
/// (An orthographic camera's V is −forward everywhere: CameraModel::to_viewer.)
inline Vec3 towards_eye(const Vec3& eye, const Vec3& P) {
    return normalized(eye - P);
}

// --- Lights ---------------------------------------------------------------------

/// The unit vector from P towards a light, and the distance to it (infinite
/// for directional lights).
struct LightVector {
    Vec3 L;
    double d;
};

/// A point light's L and d; at the light itself (d = 0) L is +Y, so that the
/// term stays finite in direction (f_att decides its size).
inline LightVector point_light_vector(const Vec3& position, const Vec3& P) {
    const Vec3 to_light = position - P;
    const double d = length(to_light);
    const bool any = d > 0;
    return {
        {any ? to_light.x() / d : 0.0, any ? to_light.y() / d : 1.0, any ? to_light.z() / d : 0.0},
        d};
}

/// A directional light's L (the loader stores `direction` unit) and d = ∞.
inline LightVector directional_light_vector(const Vec3& direction) {
    return {-direction, std::numeric_limits<double>::infinity()};
}

inline LightVector light_vector(const scene::Light& light, const Vec3& P) {
    return light.type == scene::LightType::directional ? directional_light_vector(light.direction)
                                                       : point_light_vector(light.position, P);
}

/// f_att of a point light at distance d: none → 1; inverse_square → 1/d²;
/// quadratic → min(1/(c1 + c2·d + c3·d²), 1).
inline double attenuation_factor(const scene::Attenuation& a, double d) {
    switch (a.model) {
        case scene::AttenuationModel::none:
            return 1.0;
        case scene::AttenuationModel::inverse_square:
            return 1.0 / (d * d);
        case scene::AttenuationModel::quadratic:
            return std::min(1.0 / (a.c1 + a.c2 * d + a.c3 * d * d), 1.0);  // the clamp
    }
    return 1.0;
}

/// f_att of any light: directional lights are never attenuated.
inline double attenuation_factor(const scene::Light& light, double d) {
    return light.type == scene::LightType::directional ? 1.0
                                                       : attenuation_factor(light.attenuation, d);
}

// --- The terms ------------------------------------------------------------------

/// Ia·ka·Od.
inline Color ambient_term(const Color& Ia, const scene::Material& material) {
    return Ia * material.ka * material.Od;
}

/// Lambert's cosine N·L (N, L unit): the diffuse term's factor, signed; a
/// light with N·L ≤ 0 is behind the surface and adds nothing.
inline double lambert_cosine(const Vec3& N, const Vec3& L) {
    return dot(N, L);
}

/// R = 2N(N·L) − L, L mirrored about N, given n_dot_l = N·L.
inline Vec3 phong_reflection(const Vec3& N, const Vec3& L, double n_dot_l) {
    const double k = 2.0 * n_dot_l;
    return {k * N.x() - L.x(), k * N.y() - L.y(), k * N.z() - L.z()};
}

/// Phong's highlight cosine R·V.
inline double phong_cosine(const Vec3& N, const Vec3& L, const Vec3& V, double n_dot_l) {
    return dot(phong_reflection(N, L, n_dot_l), V);
}

/// Blinn's highlight cosine N·H, H = (L+V)/|L+V|; 0 where L = −V.
inline double blinn_cosine(const Vec3& N, const Vec3& L, const Vec3& V) {
    const Vec3 h(L.x() + V.x(), L.y() + V.y(), L.z() + V.z());
    const double len = length(h);
    return len > 0 ? dot(N, h) / len : 0.0;
}

/// R·V (Phong) or N·H (Blinn).
inline double highlight_cosine(scene::Highlight highlight, const Vec3& N, const Vec3& L,
                               const Vec3& V, double n_dot_l) {
    return highlight == scene::Highlight::phong ? phong_cosine(N, L, V, n_dot_l)
                                                : blinn_cosine(N, L, V);
}

/// spec = max(c, 0)^m for the highlight cosine c; 0 where N·L ≤ 0.
inline double specular_power(double n_dot_l, double c, double m) {
    return n_dot_l > 0 && c > 0 ? std::pow(c, m) : 0.0;
}

/// Whether a material has a highlight at all: with ks = 0 it adds exactly 0
/// (spec is finite), so spec is not computed (spec = 0).
inline bool has_highlight(const scene::Material& material) {
    return material.ks != 0;
}

/// max(R·V,0)^m (Phong) or max(N·H,0)^m (Blinn); 0 where N·L ≤ 0.
inline double specular_factor(scene::Highlight highlight, double m, const Vec3& N, const Vec3& L,
                              const Vec3& V) {
    const double n_dot_l = lambert_cosine(N, L);
    return specular_power(n_dot_l, highlight_cosine(highlight, N, L, V, n_dot_l), m);
}

/// kd·Od·(N·L) + ks·Os·spec: the fraction of Ip·f_att that reaches the
/// viewer, Lambert's cosine included (so not a BRDF, which excludes it).
inline Color diffuse_plus_specular(const scene::Material& material, double n_dot_l, double spec) {
    return material.kd * material.Od * n_dot_l + material.ks * material.Os * spec;
}

/// One light's unshadowed term f_att·Ip·[kd·Od·(N·L) + ks·Os·spec] from its
/// parts (N·L, spec, the distance d); zero where N·L ≤ 0 (a NaN goes on).
inline Color direct_term(const scene::Light& light, const scene::Material& material, double n_dot_l,
                         double spec, double d) {
    if (n_dot_l <= 0) return Color::Zero();
    return attenuation_factor(light, d) * light.intensity *
           diffuse_plus_specular(material, n_dot_l, spec);
}

/// A point being shaded. World space; N, V unit; N faces the viewer (N·V ≥ 0:
/// two-sided lighting). V points from P towards the eye.
struct SurfacePoint {
    Vec3 P;
    Vec3 N;
    Vec3 V;
};

/// One light's unshadowed term at a surface point.
inline Color direct_term(const scene::Light& light, const scene::Material& material,
                         const SurfacePoint& sp) {
    const LightVector lv = light_vector(light, sp.P);
    const double n_dot_l = lambert_cosine(sp.N, lv.L);
    const double spec =
        has_highlight(material)
            ? specular_power(n_dot_l,
                             highlight_cosine(material.highlight, sp.N, lv.L, sp.V, n_dot_l),
                             material.m)
            : 0.0;
    return direct_term(light, material, n_dot_l, spec, lv.d);
}

// --- The light sum --------------------------------------------------------------

/// One light's step of the sum: I + S·direct. The shadow term S ∈ [0, 1] is
/// asked (`visibility()`) only where the unshadowed term is non-zero, since a
/// shadow ray or map look-up costs more than the term.
template <class Visibility>
inline Color add_light(const Color& I, const Color& direct, const Visibility& visibility) {
    if ((direct == 0).all()) return I;
    return I + visibility() * direct;
}

/// The light sum: I + Σ_l S_l·direct(l) over lights 0 … n−1 in scene order,
/// `direct(l)` light l's unshadowed term and `visibility(l)` its S.
template <class Direct, class Visibility>
inline Color sum_lights(Color I, std::size_t n, const Direct& direct,
                        const Visibility& visibility) {
    for (std::size_t l = 0; l < n; ++l) I = add_light(I, direct(l), [&] { return visibility(l); });
    return I;
}

/// The whole equation at a surface point. `shadow`, when not empty, holds
/// S ∈ [0,1] per light (scene order); empty means every light is visible.
inline Color shade(const scene::Scene& scene, const scene::Material& material,
                   const SurfacePoint& sp, std::span<const double> shadow = {}) {
    return sum_lights(
        ambient_term(scene.ambient, material), scene.lights.size(),
        [&](std::size_t l) { return direct_term(scene.lights[l], material, sp); },
        [&](std::size_t l) { return shadow.empty() ? 1.0 : shadow[l]; });
}

// --- Depth cue ------------------------------------------------------------------

/// The depth-cue factor s at view depth z: s_near for z ≤ near, s_far for
/// z ≥ far, linear between.
inline double depth_cue_factor(const scene::DepthCue& cue, double z) {
    if (z <= cue.near) return cue.s_near;
    if (z >= cue.far) return cue.s_far;
    const double t = (z - cue.near) / (cue.far - cue.near);
    return cue.s_near + t * (cue.s_far - cue.s_near);
}

/// I' = s·I + (1 − s)·I_dc.
inline Color apply_depth_cue(const scene::DepthCue& cue, const Color& I, double z) {
    const double s = depth_cue_factor(cue, z);
    return s * I + (1.0 - s) * cue.color;
}

}  // namespace shadecheck::renderer
