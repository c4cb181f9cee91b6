#pragma once
/// FLIP (Andersson, Nilsson, Akenine-Möller, Oskarsson, Åström, Fairchild,
/// "FLIP: A Difference Evaluator for Alternating Images", HPG 2020),
/// implemented from the paper. LDR-FLIP: inputs are linear display-light RGB
/// in [0,1] (an sRGB PNG decoded, or an HDR image after the fixed tone map of
/// colour.h). The per-pixel error lies in [0,1].
#include <array>
#include <functional>

#include "compare/channel_grid.h"

namespace shadecheck::compare {

/// The constants of the paper (and of NVlabs' reference code, v1.x).
struct FlipConstants {
    static constexpr double default_ppd = 67.02;  ///< 0.7 m from a 0.7 m wide 3840-px screen
    // Contrast sensitivity as sums of Gaussians a·sqrt(π/b)·exp(-π²x²/b), x in degrees,
    // for the opponent channels Y (achromatic), Cx (red-green), Cz (blue-yellow).
    static constexpr double a1[3] = {1.0, 1.0, 34.1};
    static constexpr double b1[3] = {0.0047, 0.0053, 0.04};
    static constexpr double a2[3] = {0.0, 0.0, 13.5};
    static constexpr double b2[3] = {1e-5, 1e-5, 0.025};
    static constexpr double qc = 0.7;    ///< colour-difference exponent
    static constexpr double pc = 0.4;    ///< fraction of cmax below which errors are compressed
    static constexpr double pt = 0.95;   ///< the remapped value at pc·cmax
    static constexpr double gw = 0.082;  ///< feature width in degrees; σ = ½·gw·ppd pixels
    static constexpr double qf = 0.5;    ///< feature-difference exponent
};

using RgbPlanes = std::array<ChannelGrid, 3>;

/// The FLIP error map of `test` against `reference` at `ppd` pixels per degree.
ChannelGrid flip_map(const RgbPlanes& reference, const RgbPlanes& test,
                     double ppd = FlipConstants::default_ppd);

/// Rows [y0 − halo, y1 + halo) of a width x height image as linear display
/// RGB, rows outside the image repeating the edge row (rows_with_halo).
using RgbRows = std::function<RgbPlanes(int y0, int y1, int halo)>;

/// The same map with the images supplied strip by strip, so that a caller
/// deriving display RGB from another image never holds it whole. Each is
/// called once per strip (strips may run in parallel); the strips' rows
/// [y0, y1) cover [0, height), each row once.
ChannelGrid flip_map(const RgbRows& reference, const RgbRows& test, int width, int height,
                     double ppd = FlipConstants::default_ppd);

/// The largest colour difference (after ^qc): green vs blue, Hunt-adjusted HyAB.
double flip_cmax();

}  // namespace shadecheck::compare
