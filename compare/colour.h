#pragma once
/// Colour conventions of the comparison: linear Rec.709/sRGB primaries, D65
/// white, relative luminance Y = 0.2126 R + 0.7152 G + 0.0722 B.
#include <array>
#include <cstdint>
#include <string>

namespace shadecheck::compare {

/// IEC 61966-2-1 sRGB: encoded [0,1] -> linear, and back (input clamped to [0,1]).
float srgb_to_linear(float v);
float linear_to_srgb(float v);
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
float aces_curve(float exposed);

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
