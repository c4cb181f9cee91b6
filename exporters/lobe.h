#pragma once
/// Angular helpers of the derived shading bounds (exporters/povray's flat
/// shading, exporters/blender's tessellated sphere): how far a cosine lobe
/// can move when its angle moves.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "scene/math.h"

namespace shadecheck::exporters {

/// max(cos θ, 0)^m on θ ∈ [0, π], decreasing.
inline double lobe(double theta, double m) {
    return std::pow(std::max(std::cos(std::clamp(theta, 0.0, std::numbers::pi)), 0.0), m);
}

/// The largest change of max(cos θ, 0)^m when θ moves by at most dtheta
/// (monotone, so the larger of the two one-sided steps).
inline double lobe_change(double theta, double dtheta, double m) {
    const double here = lobe(theta, m);
    return std::max(lobe(theta - dtheta, m) - here, here - lobe(theta + dtheta, m));
}

/// The largest change of max(cos θ, 0)^m for some θ in [lo, hi] moving by at
/// most d: at an end, or where the slope m·cos^(m−1)·sin peaks.
inline double lobe_change(double lo, double hi, double d, double m) {
    double worst = std::max(lobe_change(lo, d, m), lobe_change(hi, d, m));
    const double peak = m > 1 ? std::atan(1 / std::sqrt(m - 1)) : std::numbers::pi / 2;
    if (peak > lo && peak < hi) worst = std::max(worst, lobe_change(peak, d, m));
    return worst;
}

/// Whether N·L can change sign when its angle φ moves by at most dphi: the
/// highlight (spec = 0 where N·L ≤ 0) can then switch on or off.
inline bool near_terminator(double phi, double dphi) {
    return std::abs(phi - std::numbers::pi / 2) <= dphi;
}

/// The largest change of the highlight's lobe max(cos θ, 0)^m when θ moves by
/// at most dtheta: lobe_change, or at the terminator (it can switch off) the
/// largest value θ reaches when it moves by at most `reach`.
inline double highlight_change(bool at_terminator, double theta, double dtheta, double reach,
                               double m) {
    return at_terminator ? lobe(theta - reach, m) : lobe_change(theta, dtheta, m);
}

/// The angle between two vectors, in [0, π] (atan2: accurate near 0 and π).
inline double angle(const Vec3& a, const Vec3& b) {
    return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace shadecheck::exporters
