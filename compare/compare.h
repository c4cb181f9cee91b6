#pragma once
/// The comparison of image B against reference A: per-mask metrics, global
/// diagnostics reported as findings, error maps, and the gates' verdict.
#include <optional>
#include <string>
#include <vector>

#include "compare/channel_grid.h"
#include "compare/diagnostics.h"
#include "compare/flip.h"
#include "compare/gates.h"
#include "compare/image.h"
#include "compare/masks.h"
#include "compare/metrics.h"
#include "util/error.h"

namespace shadecheck::compare {

struct CompareOptions {
    double relative_floor = 0.01;
    double psnr_peak = 1.0;
    double ppd = FlipConstants::default_ppd;
    double flip_exposure = 0.0;  ///< EV of the fixed tone map for HDR inputs (colour.h)
    /// HDR-FLIP for HDR inputs: the per-pixel max of LDR-FLIP over NVIDIA's
    /// automatic exposure range (hdr_flip_range) instead of one fixed
    /// exposure. SSIM and the shift keep the fixed exposure.
    bool hdr_flip = false;
    bool ssim = true, flip = true, shift = true;
    /// Thresholds whose percentage of pixels over is reported in every mask,
    /// besides each gate's own thresholds.
    std::vector<double> ladder = {1e-5, 1e-4, 1e-3, 1e-2, 1e-1};
    /// Pixels within this Chebyshev distance of a silhouette pixel leave
    /// "all", "interior" and "background" (needs object ids).
    int ignore_edges = 0;
    std::optional<std::vector<std::uint8_t>> user_mask;  ///< restricts every mask
    std::optional<std::vector<float>> object_id;         ///< overrides the inputs' AOVs
    std::string object_id_source;                        ///< where object_id came from
};

/// Metrics of one mask. ssim/flip are means of their maps over the mask.
struct MaskResult {
    std::string name, description;
    PixelMetrics metrics;
    std::optional<double> ssim;
    std::optional<double> flip_mean, flip_max, flip_p95;
    /// NVIDIA's FLIP tool's weighted median and quartiles: each pixel weighs
    /// its own FLIP value (to 1e-4; docs/compare.md).
    std::optional<double> flip_weighted_median, flip_weighted_q1, flip_weighted_q3;
};

/// NVIDIA's HDR-FLIP exposures (FLIP.h computeExposures): from the reference's
/// luminance Y = 0.2126 R + 0.7152 G + 0.0722 B, start = log2(x85 / max Y),
/// stop = log2(x85 / median Y), where the tone map takes x85 to 0.85; count =
/// max(2, ceil(stop − start)), evenly spaced. When the median is 0 (NVIDIA's
/// tool then has an infinite stop), the median of the nonzero luminances is
/// used, and `note` says so.
struct HdrFlipRange {
    double start = 0, stop = 0;
    int count = 0;
    std::string note;
};
/// Throws Error{input} when A has no positive luminance at all.
HdrFlipRange hdr_flip_range(const Image& reference);

struct CompareResult {
    ImageInfo a, b;
    int width = 0, height = 0;
    std::vector<std::string> channels;
    CompareOptions options;
    std::string flip_input;                ///< how the display images for FLIP and SSIM were made
    std::optional<HdrFlipRange> hdr_flip;  ///< the exposures of HDR-FLIP, when it was used
    std::string mask_source;        ///< where the object ids came from, or why there are none
    std::vector<MaskResult> masks;  ///< "all" first
    Gain gain;
    Shift shift;
    std::vector<std::string> findings;  ///< gain, shift, NaN/Inf: facts about B vs A
    std::vector<std::string> warnings;  ///< about the inputs (transfer, tags, blank images)
    GateSet gates;                      ///< the gates evaluated
    Evaluation evaluation;
    double seconds = 0.0;
    // Maps, width x height. abs: max over channels of |b − a| (NaN where a value is not finite);
    // signed: b − a of that channel; flip: the FLIP map (empty if not computed).
    ChannelGrid abs_error, signed_error, flip;
    std::vector<std::uint8_t> region;  ///< the "all" mask
    std::vector<Mask> mask_images;     ///< every mask, as used
};

const MaskResult* find_mask(const CompareResult& result, const std::string& name);

/// Compares B against A. Throws Error{mismatch} unless the inputs have the
/// same size and channels, or a mask has another size.
CompareResult compare_images(const Image& a, const Image& b, const CompareOptions& options = {},
                             const GateSet& gates = {});

/// `shadecheck compare`'s own exit code for an error, like idiff's: 3 when the
/// images cannot be compared (ErrorKind::mismatch), 4 for every other failure
/// to read or write.
inline int exit_code_for(const Error& e) {
    return e.kind() == ErrorKind::mismatch ? 3 : 4;
}

}  // namespace shadecheck::compare
