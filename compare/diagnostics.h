#pragma once
/// Global differences reported as findings rather than folded into the error:
/// a gain between the images (light units, exposure) and a translation
/// (camera or pixel-centre conventions).
#include <cstdint>
#include <vector>

#include "compare/channel_grid.h"
#include "compare/image.h"

namespace shadecheck::compare {

/// Least-squares gain g minimising Σ(b − g·a)² over the masked finite values
/// of every compared channel: g = Σab / Σa². rmse_after is the RMSE of
/// b − g·a; compare it with the plain RMSE to see whether a gain explains B.
struct Gain {
    bool valid = false;  ///< false when Σa² = 0 (A is black in the mask)
    double gain = 1.0;
    double rmse_after = 0.0;
};
Gain least_squares_gain(const Image& a, const Image& b, const std::vector<std::uint8_t>& mask);

/// Translation of B relative to A by phase correlation: B(x, y) ≈ A(x − dx, y − dy),
/// so dx > 0 means B's content lies to the right of A's, dy > 0 below (row 0 is
/// the top). The integer part is the peak of the phase correlation of a centred
/// crop of at most 512x512 pixels (sizes with factors 2, 3, 5 only), mean
/// removed, Hann-windowed; the sub-pixel part is one symmetric Lucas–Kanade
/// least-squares step on the crop after undoing the integer shift, with a
/// gain and an offset as extra unknowns (exact for integer shifts; for a
/// sinusoid of ω rad/px it returns 2·tan(ωδ/2)/sin ω).
struct Shift {
    bool valid = false;  ///< false for images smaller than 8x8 or without contrast
    double dx = 0.0, dy = 0.0;
    double peak = 0.0;  ///< height of the correlation peak in [0,1]; < 0.1 is unreliable
    int crop_width = 0, crop_height = 0;
};
Shift phase_correlation_shift(const ChannelGrid& a, const ChannelGrid& b);

}  // namespace shadecheck::compare
