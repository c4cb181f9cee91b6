#pragma once
/// Colour conventions of the comparison: linear Rec.709/sRGB primaries, D65
/// white, relative luminance Y = 0.2126 R + 0.7152 G + 0.0722 B.
#include <algorithm>
#include <array>
#include <cstdint>
#include <string>

#include "compare/fast_math.h"

namespace shadecheck::compare {

/// IEC 61966-2-1 sRGB: encoded [0,1] -> linear, and back (input clamped to
/// [0,1]). The encode is inline and vectorisable (the display luminance of
/// every pixel): its power is pow_fast, within 1 ulp (fast_math.h).
float srgb_to_linear(float v);
inline float linear_to_srgb(float v) {
    v = std::clamp(v, 0.0f, 1.0f);
    return v <= 0.0031308f ? 12.92f * v : 1.055f * pow_fast(v, 1.0f / 2.4f) - 0.055f;
}
/// The 8-bit sRGB code of linear `v`, lround(255·linear_to_srgb(v)), for a
/// finite v. The code is a non-decreasing step function of v, so it is the
/// number of its 255 steps at or below v: a table of those steps (each the
/// least float with that code, found by bisection on the formula) and a
/// binary search give the formula's code without a power per channel.
/// tests/compare/colour_test.cpp holds it equal to the formula for every
/// float in [0, 1] and around both ends.
std::uint8_t srgb8(float v);

/// ITU-R BT.709 OETF inverse: encoded -> linear.
float rec709_to_linear(float v);

/// Relative luminance of linear Rec.709 RGB.
inline float luminance(float r, float g, float b) {
    return 0.2126f * r + 0.7152f * g + 0.0722f * b;
}

/// The display transform of HDR (linear, float) inputs for FLIP and SSIM: one
/// fixed exposure 2^ev, then the ACES filmic curve fit of Narkowicz (2015)
/// with FLIP's 0.6 pre-exposure factor, clamped to [0,1]. Output is linear
/// display light. Fixed, not per-image: the same value always maps the same.
float tone_map_aces(float linear, float ev);
/// The same curve for a value already multiplied by 2^ev.
inline float aces_curve(float exposed) {
    // Narkowicz's fit (x(ax+b))/(x(cx+d)+e) with a=2.51, b=0.03, c=2.43,
    // d=0.59, e=0.14, applied to 0.6·x as HDR-FLIP does.
    const float x = std::max(0.0f, exposed) * 0.6f;
    const float y = (x * (2.51f * x + 0.03f)) / (x * (2.43f * x + 0.59f) + 0.14f);
    return std::clamp(y, 0.0f, 1.0f);
}

using Rgb8 = std::array<std::uint8_t, 3>;

/// Magma (matplotlib, Smith & van der Walt, CC0), piecewise linear through its
/// 17 stops at t = k/16; t clamped to [0,1].
Rgb8 magma(float t);
/// Diverging blue-white-red (ColorBrewer RdBu, 7 classes); t in [-1,1],
/// negative blue, 0 white, positive red.
Rgb8 diverging(float t);

/// Maps a decode name to a function id; see image.cpp for the accepted names.
enum class Transfer { linear, srgb, rec709, gamma };

}  // namespace shadecheck::compare
