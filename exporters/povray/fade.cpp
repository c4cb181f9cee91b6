#include "exporters/povray/fade.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "renderer/illumination.h"

namespace shadecheck::exporters::povray {

using scene::AttenuationModel;

double LightFade::at(double d) const {
    if (!power || !distance) return colour_scale;
    return colour_scale * 2.0 / (1.0 + std::pow(d / *distance, *power));
}

LightAt native_light_at(const scene::Light& light, const Vec3& P) {
    const renderer::LightVector lv = renderer::light_vector(light, P);
    return {lv.L, renderer::attenuation_factor(light, lv.d)};
}

double max_attenuation(const scene::Attenuation& a, const DistanceRange& reach) {
    const double f = renderer::attenuation_factor(a, reach.min);
    return std::isfinite(f) ? f : std::numeric_limits<double>::infinity();
}

namespace {

constexpr double kFloatRelative = 1e-7;  ///< POV-Ray colours are single precision

/// fade_distance for c1 + c_p·d^p; for c1 = 0 the tiny stand-in, with the
/// relative error it costs at the nearest surface.
struct FadeDistance {
    double D;
    double c1;
    double relative_error;  ///< 0 when c1 > 0
};

FadeDistance fade_distance(double c1, double cp, double p, const DistanceRange& reach) {
    if (c1 > 0) return {std::pow(c1 / cp, 1.0 / p), c1, 0.0};
    // (D/d)^p = c1'/(c_p·d^p) is the relative error; keep D well above POV-Ray's cut-off.
    const double D = std::max(std::pow(kTinyC1, 1.0 / p) * reach.min, 1e3 * kMinFadeDistance);
    const double rel =
        reach.min > 0 ? std::pow(D / reach.min, p) : std::numeric_limits<double>::infinity();
    return {D, cp * std::pow(D, p), rel};
}

/// f = 1/(c1 + c_p·d^p), clamped to 1 when `clamped` (the quadratic model).
FadeMapping one_term(double c1, double cp, double p, bool clamped, const DistanceRange& reach,
                     const std::string& subject, const std::string& feature) {
    const FadeDistance fd = fade_distance(c1, cp, p, reach);
    FadeMapping m;
    m.fade = {1.0 / (2.0 * fd.c1), p, fd.D};
    m.entry = {feature, subject, Fidelity::exact,
               fmt::format("fade_power {}, fade_distance {} = (c1/c_p)^(1/p), colour x 1/(2 c1): "
                           "2/(1+(d/D)^p)/(2 c1) = 1/(c1 + c_p d^p)",
                           p, fd.D),
               std::nullopt};
    if (c1 == 0) {
        m.entry.why += fmt::format(
            "; c1 = 0 written as c1' = {:.3g}: relative error c1'/(c_p d^p) "
            "<= {:.3g} for d >= {:.6g} (nearest surface)",
            fd.c1, fd.relative_error, reach.min);
        m.entry.bound = Bound{fd.relative_error, BoundKind::relative};
        if (!(fd.relative_error <= kFloatRelative)) m.entry.status = Fidelity::approximate;
        if (!std::isfinite(fd.relative_error)) {
            m.entry.status = Fidelity::unsupported;
            m.entry.bound.reset();
            m.entry.why += " (the light lies within an object's bounds: no bound)";
        }
    }
    if (!clamped || c1 >= 1) {
        if (clamped) m.entry.why += "; the min(.,1) clamp is never active (c1 >= 1)";
        return m;
    }
    const double d_star = std::pow((1.0 - c1) / cp, 1.0 / p);
    if (reach.min >= d_star) {
        m.entry.why += fmt::format(
            "; the min(.,1) clamp is inactive: c1 + c_p d^p >= 1 for d >= "
            "{:.6g}, and every surface is at d >= {:.6g}",
            d_star, reach.min);
        return m;
    }
    // Within d* POV-Ray's unclamped fade is brighter, by up to this ratio at the nearest surface.
    const double excess = 1.0 / (c1 + cp * std::pow(reach.min, p)) - 1.0;
    m.entry.why += fmt::format(
        "; POV-Ray has no min(.,1) clamp, which is active for d < {:.6g}, "
        "and surfaces may be as close as {:.6g}: brighter there",
        d_star, reach.min);
    if (std::isfinite(excess)) {
        m.entry.status = Fidelity::approximate;
        m.entry.bound = Bound{std::max(excess, m.entry.bound ? m.entry.bound->value : 0.0),
                              BoundKind::relative};
    } else {
        m.entry.status = Fidelity::unsupported;
        m.entry.bound.reset();
    }
    return m;
}

/// The largest relative difference between the one-power model the fade is
/// meant to give, 1/(c1 + b·d^p) (fade_test pins that the written fade gives
/// it), and the native f_att, sampled at 1025 log-spaced distances over the
/// reach. Computed from the model, never read back from the written fade,
/// so that a fade written wrong cannot widen its own bound.
double sampled_relative_error(double c1, double b, double p, const scene::Attenuation& a,
                              const DistanceRange& reach) {
    if (reach.max <= 0) return 0.0;  // no geometry: nothing is lit
    const double lo = std::max(reach.min, 1e-6 * reach.max), hi = std::max(reach.max, lo);
    double worst = 0;
    const int n = 1024;
    for (int k = 0; k <= n; ++k) {
        const double d = lo * std::pow(hi / lo, double(k) / n);
        const double ref = renderer::attenuation_factor(a, d);
        worst = std::max(worst, std::abs(1.0 / (c1 + b * std::pow(d, p)) - ref) / ref);
    }
    return worst;
}

/// c2 and c3 both non-zero: one fade power p, fitted so that b·d^p equals
/// c2·d + c3·d² at the nearest and the farthest surface distance.
FadeMapping fitted(const scene::Attenuation& a, const DistanceRange& reach,
                   const std::string& subject) {
    const auto g = [&](double d) { return a.c2 * d + a.c3 * d * d; };
    const double d1 = std::max(reach.min, 1e-3 * reach.max), d2 = std::max(reach.max, d1);
    double p = 2;
    if (d1 > 0 && d2 > d1 * (1 + 1e-9))
        p = std::log(g(d2) / g(d1)) / std::log(d2 / d1);
    else if (d1 > 0)
        p = (a.c2 + 2 * a.c3 * d1) / (a.c2 + a.c3 * d1);  // the local log-log slope
    const double b = d1 > 0 ? g(d1) / std::pow(d1, p) : a.c3;
    FadeMapping m = one_term(a.c1, b, p, true, reach, subject, "attenuation.quadratic");
    // The model's error, plus the tiny c1' that stands in for c1 = 0 (zero when c1 > 0).
    const double err = sampled_relative_error(a.c1, b, p, a, reach) +
                       fade_distance(a.c1, b, p, reach).relative_error;
    m.entry.status = std::isfinite(err) ? Fidelity::approximate : Fidelity::unsupported;
    m.entry.bound =
        std::isfinite(err) ? std::optional<Bound>(Bound{err, BoundKind::relative}) : std::nullopt;
    m.entry.why = fmt::format(
        "c2 and c3 both non-zero cannot be expressed with one POV-Ray light: fitted fade_power "
        "{:.6g}, fade_distance {:.6g} so that the denominator matches c1 + c2 d + c3 d^2 at d = "
        "{:.6g} and d = {:.6g}; largest relative error over d in [{:.6g}, {:.6g}] (1025 samples, "
        "clamp included): {:.3g}",
        p, *m.fade.distance, d1, d2, reach.min, reach.max, err);
    return m;
}

}  // namespace

FadeMapping map_attenuation(const scene::Attenuation& a, const DistanceRange& reach,
                            const std::string& subject) {
    switch (a.model) {
        case AttenuationModel::none:
            return {{}, {"attenuation.none", subject, Fidelity::exact, "no fade: f_att = 1", {}}};
        case AttenuationModel::inverse_square:
            return one_term(0.0, 1.0, 2.0, false, reach, subject, "attenuation.inverse_square");
        case AttenuationModel::quadratic:
            break;
    }
    if (a.c2 == 0 && a.c3 == 0) {
        FadeMapping m;
        m.fade.colour_scale = std::min(1.0 / a.c1, 1.0);
        m.entry = {"attenuation.quadratic",
                   subject,
                   Fidelity::exact,
                   "constant: no fade, light colour x min(1/c1, 1)",
                   {}};
        return m;
    }
    if (a.c2 == 0) return one_term(a.c1, a.c3, 2.0, true, reach, subject, "attenuation.quadratic");
    if (a.c3 == 0) return one_term(a.c1, a.c2, 1.0, true, reach, subject, "attenuation.quadratic");
    return fitted(a, reach, subject);
}

}  // namespace shadecheck::exporters::povray
