#pragma once
/// SSIM (Wang, Bovik, Sheikh, Simoncelli, "Image quality assessment: from
/// error visibility to structural similarity", IEEE TIP 2004): an 11x11
/// Gaussian window with σ = 1.5 (normalised to sum 1), K1 = 0.01, K2 = 0.03,
/// C1 = (K1·L)², C2 = (K2·L)². The map is evaluated at every pixel, the
/// window clamped to the edge (Wang's code keeps only windows inside the image).
#include "compare/channel_grid.h"

namespace shadecheck::compare {

struct SsimConstants {
    static constexpr int window_radius = 5;  ///< 11x11
    static constexpr double sigma = 1.5;
    static constexpr double k1 = 0.01, k2 = 0.03;
};

/// Per-pixel SSIM of two planes whose values lie in [0, dynamic_range].
/// Identical planes give 1 everywhere.
ChannelGrid ssim_map(const ChannelGrid& a, const ChannelGrid& b, double dynamic_range = 1.0);

}  // namespace shadecheck::compare
