#pragma once
/// Per-value error statistics of B against A over a mask. A "value" is one
/// channel of one pixel; every statistic below is over the values of the
/// pixels in the mask whose compared channels are all finite in both images.
/// Error is signed d = b − a; absolute e = |d|; relative
/// r = |d| / max(|a|, relative_floor) (A is the reference).
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "compare/image.h"

namespace shadecheck::compare {

/// Count the pixels having a value with e > threshold and (when relative > 0)
/// also r > relative. A pixel counts once, whichever channels exceed (idiff).
struct OverRequest {
    double threshold = 0.0;
    double relative = 0.0;
};
struct OverCount {
    double threshold = 0.0, relative = 0.0;
    std::size_t pixels = 0;
    double percent = 0.0;  ///< 100 · pixels / PixelMetrics::pixels (0 for an empty mask)
};

/// A worst value: where it is and what both images hold there.
struct WorstValue {
    double error = 0.0;  ///< e for max_abs, r for max_rel
    int x = -1, y = -1;  ///< pixel; -1 when the mask is empty
    std::string channel;
    double a = 0.0, b = 0.0;
};

struct MetricOptions {
    double relative_floor = 0.01;  ///< denominator floor of the relative error
    double psnr_peak = 1.0;        ///< PSNR peak: linear 1.0 (nominal white), not data-dependent
    std::vector<OverRequest> over;
};

struct PixelMetrics {
    std::size_t mask_pixels = 0;  ///< pixels in the mask
    std::size_t pixels = 0;       ///< of those, pixels with all values finite in A and B
    std::size_t nonfinite_a = 0;  ///< mask pixels with a NaN or Inf value in A
    std::size_t nonfinite_b = 0;
    std::size_t nan_a = 0, nan_b = 0;  ///< mask pixels with a NaN (subset of nonfinite_*)
    double mean_abs = 0.0;             ///< MAE = Σe / values
    double mean_signed = 0.0;          ///< Σd / values (bias; > 0: B brighter)
    double rmse = 0.0;                 ///< sqrt(Σd² / values)
    double psnr = std::numeric_limits<double>::infinity();  ///< 20·log10(peak / rmse)
    WorstValue max_abs;
    double mean_rel = 0.0;
    WorstValue max_rel;
    std::vector<OverCount> over;  ///< one per MetricOptions::over, same order
};

PixelMetrics pixel_metrics(const Image& a, const Image& b, const std::vector<std::uint8_t>& mask,
                           const MetricOptions& options);

/// The metrics of several masks (each with its own options) in one pass over
/// the images; element i is pixel_metrics(a, b, *masks[i], options[i]).
std::vector<PixelMetrics> pixel_metrics(const Image& a, const Image& b,
                                        const std::vector<const std::vector<std::uint8_t>*>& masks,
                                        const std::vector<MetricOptions>& options);

}  // namespace shadecheck::compare
