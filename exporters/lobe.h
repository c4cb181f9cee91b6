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

/// The angle between two vectors, in [0, π] (atan2: accurate near 0 and π).
inline double angle(const Vec3& a, const Vec3& b) {
    return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace shadecheck::exporters
