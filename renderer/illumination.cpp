#include "renderer/illumination.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace shadecheck::renderer {

using scene::AttenuationModel;
using scene::Light;
using scene::LightType;

LightVector light_vector(const Light& light, const Vec3& P) {
    if (light.type == LightType::directional)
        return {-light.direction, std::numeric_limits<double>::infinity()};
    const Vec3 to_light = light.position - P;
    const double d = to_light.norm();
    return {d > 0 ? Vec3(to_light / d) : Vec3::UnitY(), d};
}

double attenuation_factor(const Light& light, double d) {
    if (light.type == LightType::directional) return 1.0;
    const scene::Attenuation& a = light.attenuation;
    switch (a.model) {
        case AttenuationModel::none: return 1.0;
        case AttenuationModel::inverse_square: return 1.0 / (d * d);
        case AttenuationModel::quadratic:
            return std::min(1.0 / (a.c1 + a.c2 * d + a.c3 * d * d), 1.0);
    }
    return 1.0;
}

double specular_factor(scene::Highlight highlight, double m, const Vec3& N, const Vec3& L,
                       const Vec3& V) {
    const double n_dot_l = N.dot(L);
    if (n_dot_l <= 0) return 0.0;
    double c;
    if (highlight == scene::Highlight::phong) {
        const Vec3 R = 2.0 * n_dot_l * N - L;
        c = R.dot(V);
    } else {
        const Vec3 h = L + V;
        const double len = h.norm();
        c = len > 0 ? N.dot(h) / len : 0.0;
    }
    return c > 0 ? std::pow(c, m) : 0.0;
}

Color ambient_term(const Color& Ia, const scene::Material& material) {
    return Ia * material.ka * material.Od;
}

Color direct_term(const Light& light, const scene::Material& material, const SurfacePoint& sp) {
    const LightVector lv = light_vector(light, sp.P);
    const double n_dot_l = sp.N.dot(lv.L);
    if (n_dot_l <= 0) return Color::Zero();
    // ks = 0: the highlight adds exactly 0 (spec is finite), so pow is skipped.
    const double spec =
        material.ks != 0 ? specular_factor(material.highlight, material.m, sp.N, lv.L, sp.V) : 0.0;
    const Color brdf = material.kd * material.Od * n_dot_l + material.ks * material.Os * spec;
    return attenuation_factor(light, lv.d) * light.intensity * brdf;
}

Color shade(const scene::Scene& scene, const scene::Material& material, const SurfacePoint& sp,
            std::span<const double> shadow) {
    Color I = ambient_term(scene.ambient, material);
    for (std::size_t l = 0; l < scene.lights.size(); ++l) {
        const double S = shadow.empty() ? 1.0 : shadow[l];
        if (S > 0) I += S * direct_term(scene.lights[l], material, sp);
    }
    return I;
}

double depth_cue_factor(const scene::DepthCue& cue, double z) {
    if (z <= cue.near) return cue.s_near;
    if (z >= cue.far) return cue.s_far;
    const double t = (z - cue.near) / (cue.far - cue.near);
    return cue.s_near + t * (cue.s_far - cue.s_near);
}

Color apply_depth_cue(const scene::DepthCue& cue, const Color& I, double z) {
    const double s = depth_cue_factor(cue, z);
    return s * I + (1.0 - s) * cue.color;
}

}  // namespace shadecheck::renderer
