#include "compare/compare.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <tuple>

#include "compare/colour.h"
#include "compare/ssim.h"
#include "compare/vector_clones.h"
#include "util/error.h"

namespace shadecheck::compare {

const MaskResult* find_mask(const CompareResult& result, const std::string& name) {
    for (const auto& m : result.masks)
        if (m.name == name) return &m;
    return nullptr;
}

namespace {

void require_size(std::size_t n, const CompareResult& r, const char* what) {
    if (n != std::size_t(r.width) * std::size_t(r.height))
        throw Error(ErrorKind::mismatch,
                    fmt::format("{} has {} pixels, the images {}x{} = {}", what, n, r.width,
                                r.height, std::size_t(r.width) * std::size_t(r.height)));
}

/// "all", then interior/silhouette/background (and lit/shadowed) when object ids exist.
std::vector<Mask> build_masks(const Image& a, const Image& b, const CompareOptions& o,
                              CompareResult& r) {
    const std::size_t n = a.pixel_count();
    if (o.user_mask) require_size(o.user_mask->size(), r, "--mask");
    const std::vector<float>* ids = nullptr;
    const std::vector<float>* shadow = a.shadow ? &*a.shadow : b.shadow ? &*b.shadow : nullptr;
    if (o.object_id)
        ids = &*o.object_id, r.mask_source = o.object_id_source;
    else if (a.object_id)
        ids = &*a.object_id, r.mask_source = "objectId channel of A";
    else if (b.object_id)
        ids = &*b.object_id, r.mask_source = "objectId channel of B";
    else
        r.mask_source = "no object ids (no objectId channel in A or B, no --object-id)";
    // Masks are moved, never copied: each copy of a 2048² mask is 4 MB of fresh pages.
    std::vector<Mask> masks;
    masks.push_back({"all", o.user_mask ? "pixels in --mask" : "every pixel",
                     o.user_mask ? *o.user_mask : std::vector<std::uint8_t>(n, 1)});
    if (!ids) {
        if (o.ignore_edges > 0)
            throw Error(ErrorKind::io, "--ignore-edges needs object ids: " + r.mask_source);
        return masks;
    }
    require_size(ids->size(), r, "the object-id image");
    std::vector<Mask> regions = masks_from_object_id(*ids, a.width, a.height);
    if (shadow) {
        std::vector<Mask> s = masks_from_shadow(*shadow, regions[0]);
        regions.insert(regions.end(), std::make_move_iterator(s.begin()),
                       std::make_move_iterator(s.end()));
    }
    const auto near = o.ignore_edges > 0 ? dilate(regions[1].in, a.width, a.height, o.ignore_edges)
                                         : std::vector<std::uint8_t>{};
    for (auto& m : regions) {
        if (o.user_mask) m.in = intersect(m.in, *o.user_mask);
        if (o.ignore_edges > 0 && m.name != "silhouette") m.in = subtract(m.in, near);
    }
    if (o.ignore_edges > 0) {
        masks[0].in = subtract(masks[0].in, near);
        masks[0].description +=
            fmt::format(", less pixels within {} px of a silhouette", o.ignore_edges);
    }
    masks.insert(masks.end(), std::make_move_iterator(regions.begin()),
                 std::make_move_iterator(regions.end()));
    return masks;
}

/// Linear values to display light in place: LDR clamped to [0,1], HDR through
/// the fixed tone map (colour.h); NaN and Inf become 0.
SHADECHECK_VECTOR_CLONES void to_display(float* v, int n, bool ldr, float scale) {
    for (int i = 0; i < n; ++i) {
        const float x = std::isfinite(v[i]) ? v[i] : 0.0f;
        v[i] = ldr ? std::clamp(x, 0.0f, 1.0f) : aces_curve(x * scale);
    }
}

/// sRGB-encoded luminance of display light.
SHADECHECK_VECTOR_CLONES void luma_row(const float* r, const float* g, const float* b, int n,
                                       float* out) {
    for (int i = 0; i < n; ++i) out[i] = linear_to_srgb(luminance(r[i], g[i], b[i]));
}

/// How an input becomes linear display light in [0,1] for FLIP and SSIM: LDR
/// files as decoded, HDR through the fixed tone map (colour.h).
struct DisplayTransform {
    const Image& img;
    bool ldr;
    float scale;  ///< 2^ev
    int ch[3];    ///< the R, G, B channels (a grey image repeats its first)

    DisplayTransform(const Image& image, bool ldr_input, float ev)
        : img(image), ldr(ldr_input), scale(std::exp2(ev)) {
        auto index = [&](const char* name) {
            auto it = std::find(img.channels.begin(), img.channels.end(), name);
            return it == img.channels.end() ? -1 : int(it - img.channels.begin());
        };
        const int grey = index("Y") >= 0 ? index("Y") : 0;
        ch[0] = index("R"), ch[1] = index("G"), ch[2] = index("B");
        for (int& c : ch)
            if (c < 0) c = grey;
    }
    /// Rows [y0 − halo, y1 + halo), edge rows repeated: FLIP's strips, made
    /// on demand so that no whole display image is ever held. With `luma`,
    /// also writes the sRGB-encoded luminance of rows [y0, y1) into it (the
    /// plane SSIM and the shift estimate use), so that each display value is
    /// computed once.
    RgbPlanes rows(int y0, int y1, int halo, ChannelGrid* luma = nullptr) const {
        const int w = img.width, h = y1 - y0 + 2 * halo;
        const std::size_t nc = img.channels.size();
        RgbPlanes out{ChannelGrid(w, h), ChannelGrid(w, h), ChannelGrid(w, h)};
        for (int y = 0; y < h; ++y) {
            const std::size_t src =
                std::size_t(std::clamp(y0 - halo + y, 0, img.height - 1)) * std::size_t(w);
            const std::size_t dst = std::size_t(y) * std::size_t(w);
            for (int k = 0; k < 3; ++k) {
                float* row = &out[std::size_t(k)].v[dst];
                for (int x = 0; x < w; ++x)
                    row[x] = img.pixels[(src + std::size_t(x)) * nc + std::size_t(ch[k])];
                to_display(row, w, ldr, scale);
            }
            if (luma && y >= halo && y < h - halo)
                luma_row(&out[0].v[dst], &out[1].v[dst], &out[2].v[dst], w,
                         &luma->v[std::size_t(y0 + y - halo) * std::size_t(w)]);
        }
        return out;
    }
};

void error_maps(const Image& a, const Image& b, CompareResult& r) {
    r.abs_error = ChannelGrid(a.width, a.height);
    r.signed_error = ChannelGrid(a.width, a.height);
    const std::size_t nc = a.channels.size();
    tbb::parallel_for(std::size_t(0), a.pixel_count(), [&](std::size_t p) {
        float worst = 0.0f, sign = 0.0f;
        for (std::size_t c = 0; c < nc; ++c) {
            const float d = b.pixels[p * nc + c] - a.pixels[p * nc + c];
            if (!std::isfinite(d)) {
                worst = sign = std::numeric_limits<float>::quiet_NaN();
                break;
            }
            if (std::abs(d) > worst) worst = std::abs(d), sign = d;
        }
        r.abs_error.v[p] = worst;
        r.signed_error.v[p] = sign;
    });
}

/// Mean, max and (with a histogram) 95th percentile of a map over one mask.
struct MapStats {
    double sum = 0, top = -std::numeric_limits<double>::infinity();
    std::size_t n = 0;
    std::vector<std::size_t> histogram;
    std::vector<double> bin_sum;  ///< the sum of the values in each bin (weighted percentiles)
};

/// The stats of a map over every mask in one parallel pass; with `p95`, the
/// 95th percentile from a 10000-bin histogram of [0,1] (maps in [0,1] only:
/// resolution 1e-4).
constexpr int kBins = 10000;
std::vector<MapStats> map_stats(const ChannelGrid& map, const std::vector<Mask>& masks, bool p95) {
    std::vector<MapStats> zero(masks.size());
    for (auto& z : zero)
        z.histogram.assign(p95 ? kBins + 1 : 0, 0), z.bin_sum.assign(p95 ? kBins + 1 : 0, 0.0);
    tbb::enumerable_thread_specific<std::vector<MapStats>> parts(zero);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, map.v.size(), std::size_t(1) << 16),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          std::vector<MapStats>& part = parts.local();
                          for (std::size_t m = 0; m < masks.size(); ++m) {
                              MapStats& s = part[m];
                              const std::vector<std::uint8_t>& in = masks[m].in;
                              for (std::size_t i = r.begin(); i < r.end(); ++i) {
                                  const float v = map.v[i];
                                  if (!in[i] || !std::isfinite(v)) continue;
                                  s.sum += v, s.top = std::max(s.top, double(v)), ++s.n;
                                  if (p95) {
                                      const auto bin =
                                          std::size_t(std::clamp(v, 0.0f, 1.0f) * kBins);
                                      ++s.histogram[bin], s.bin_sum[bin] += v;
                                  }
                              }
                          }
                      });
    std::vector<MapStats> out = zero;
    for (const auto& part : parts)
        for (std::size_t m = 0; m < masks.size(); ++m) {
            out[m].sum += part[m].sum, out[m].top = std::max(out[m].top, part[m].top),
                                       out[m].n += part[m].n;
            for (std::size_t b = 0; b < out[m].histogram.size(); ++b)
                out[m].histogram[b] += part[m].histogram[b],
                    out[m].bin_sum[b] += part[m].bin_sum[b];
        }
    return out;
}

void set_stats(const MapStats& s, std::optional<double>& mean, std::optional<double>* max = nullptr,
               std::optional<double>* p95 = nullptr) {
    if (s.n == 0) return;
    mean = s.sum / double(s.n);
    if (max) *max = s.top;
    if (p95) {
        std::size_t seen = 0, bin = 0;
        while (bin < s.histogram.size() && double(seen + s.histogram[bin]) < 0.95 * double(s.n))
            seen += s.histogram[bin++];
        *p95 = std::min(s.top, (double(bin) + 1.0) / kBins);
    }
}

/// NVIDIA's weighted percentile (FLIP tool, pooling.h getPercentile(p, true)):
/// the values in ascending order, each weighing its own value; the first value
/// at which the running sum exceeds p·Σ. Found to the bin (1e-4) and capped at
/// the largest value; 0 when every value is 0.
double weighted_percentile(const MapStats& s, double p) {
    double total = 0;
    for (const double b : s.bin_sum) total += b;
    if (total <= 0) return 0;
    double seen = 0;
    std::size_t bin = 0;
    while (bin + 1 < s.bin_sum.size() && seen + s.bin_sum[bin] <= p * total)
        seen += s.bin_sum[bin++];
    return std::min(s.top, (double(bin) + 1.0) / kBins);
}

void set_weighted(const MapStats& s, MaskResult& m) {
    if (s.n == 0 || s.bin_sum.empty()) return;
    m.flip_weighted_q1 = weighted_percentile(s, 0.25);
    m.flip_weighted_median = weighted_percentile(s, 0.5);
    m.flip_weighted_q3 = weighted_percentile(s, 0.75);
}

std::string direction(double d, const char* positive, const char* negative) {
    return fmt::format("{:.2f} px {}", std::abs(d), d >= 0 ? positive : negative);
}

/// Whether every value is equal, as std::minmax_element finds it (its max not
/// above its min), and the value (its min). Without NaN that is "every value
/// == the first", checked in parallel; with NaN, minmax_element's own
/// order-dependent answer.
bool is_uniform(const std::vector<float>& v, float& value) {
    if (v.empty()) return false;
    struct Scan {
        bool nan = false, equal = true;
    };
    const float first = v.front();
    const Scan scan = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, v.size(), std::size_t(1) << 16), Scan{},
        [&](const tbb::blocked_range<std::size_t>& r, Scan s) {
            for (std::size_t i = r.begin(); i < r.end(); ++i) {
                s.nan |= std::isnan(v[i]);
                s.equal &= v[i] == first;
            }
            return s;
        },
        [](Scan x, const Scan& y) {
            return Scan{x.nan || y.nan, x.equal && y.equal};
        });
    if (scan.nan) {
        const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
        value = *lo;
        return !(*hi > *lo);
    }
    value = first;
    return scan.equal;
}

void add_findings(const Image& a, const Image& b, CompareResult& r) {
    const MaskResult& all = r.masks.front();
    const double rmse = all.metrics.rmse;
    if (r.gain.valid && std::abs(r.gain.gain - 1.0) > 1e-3 && r.gain.rmse_after < 0.5 * rmse)
        r.findings.push_back(fmt::format(
            "B is {:.4g}x A (least-squares gain; RMSE {:.3g} before, {:.3g} after removing it)",
            r.gain.gain, rmse, r.gain.rmse_after));
    const Shift& s = r.shift;
    if (s.valid && s.peak >= 0.1 && std::hypot(s.dx, s.dy) >= 0.1) {
        std::vector<std::string> parts;
        if (std::abs(s.dx) >= 0.05) parts.push_back(direction(s.dx, "right", "left"));
        if (std::abs(s.dy) >= 0.05) parts.push_back(direction(s.dy, "down", "up"));
        r.findings.push_back(fmt::format("B is {} of A (phase correlation, peak {:.2f})",
                                         fmt::join(parts, " and "), s.peak));
    }
    for (const auto& [img, m, n] : {std::tuple{"A", all.metrics.nonfinite_a, all.metrics.nan_a},
                                    std::tuple{"B", all.metrics.nonfinite_b, all.metrics.nan_b}})
        if (m)
            r.findings.push_back(
                fmt::format("{} has {} pixels with NaN or Inf ({} with NaN); "
                            "they are excluded from the metrics",
                            img, m, n));
    if (a.info.transfer != b.info.transfer)
        r.warnings.push_back(fmt::format(
            "transfer functions differ: A ({}) is {}, B ({}) is {}; both were decoded to linear "
            "light, check that neither was rendered with a display transform baked in",
            a.info.path, a.info.transfer, b.info.path, b.info.transfer));
    for (const auto* img : {&a, &b}) {
        float value = 0.0f;
        if (is_uniform(img->pixels, value))
            r.warnings.push_back(fmt::format("{} is uniform (every value {:g}): an empty render?",
                                             img == &a ? "A" : "B", value));
    }
}

}  // namespace

HdrFlipRange hdr_flip_range(const Image& reference) {
    // The exposed value the tone map takes to t = 0.85: the larger root of
    // (a − t·d)x² + (b − t·e)x − t·f = 0 for the curve (ax² + bx)/(dx² + ex + f)
    // with 0.6 folded in (NVIDIA's ToneMappingCoefficients for ACES).
    const double t = 0.85, a = 0.36 * 2.51 - t * 0.36 * 2.43, b = 0.6 * 0.03 - t * 0.6 * 0.59,
                 c = -t * 0.14;
    const double x85 = (-b + std::sqrt(b * b - 4 * a * c)) / (2 * a);
    const DisplayTransform channels(reference, true, 0.0f);
    std::vector<float> y(reference.pixel_count());
    const std::size_t nc = reference.channels.size();
    for (std::size_t p = 0; p < y.size(); ++p) {
        const float* v = &reference.pixels[p * nc];
        const float lum = luminance(v[channels.ch[0]], v[channels.ch[1]], v[channels.ch[2]]);
        y[p] = std::isfinite(lum) ? lum : 0.0f;
    }
    const float top = y.empty() ? 0.0f : *std::max_element(y.begin(), y.end());
    if (!(top > 0))
        throw Error(ErrorKind::input,
                    fmt::format("{}: HDR-FLIP needs a reference with some positive luminance; "
                                "its maximum is {:g}",
                                reference.info.path.empty() ? "A" : reference.info.path, top));
    HdrFlipRange range;
    std::nth_element(y.begin(), y.begin() + std::ptrdiff_t(y.size() / 2), y.end());
    float median = y[y.size() / 2];
    if (!(median > 0)) {
        std::vector<float> positive;
        for (const float v : y)
            if (v > 0) positive.push_back(v);
        std::nth_element(positive.begin(), positive.begin() + std::ptrdiff_t(positive.size() / 2),
                         positive.end());
        median = positive[positive.size() / 2];
        range.note = fmt::format(
            "the median luminance is 0, so the median of the {} nonzero pixels, {:g}, is used",
            positive.size(), median);
    }
    range.start = std::log2(x85 / double(top));
    range.stop = std::log2(x85 / double(median));
    range.count = int(std::max(2.0, std::ceil(range.stop - range.start)));
    return range;
}

namespace {

/// HDR-FLIP's map: the per-pixel max of LDR-FLIP at each exposure of `range`.
ChannelGrid hdr_flip_map(const Image& a, const Image& b, const HdrFlipRange& range, double ppd) {
    ChannelGrid out;
    for (int i = 0; i < range.count; ++i) {
        const double ev = range.start + i * (range.stop - range.start) / (range.count - 1);
        const DisplayTransform da(a, false, float(ev)), db(b, false, float(ev));
        ChannelGrid f = flip_map([&](int y0, int y1, int halo) { return da.rows(y0, y1, halo); },
                                 [&](int y0, int y1, int halo) { return db.rows(y0, y1, halo); },
                                 a.width, a.height, ppd);
        if (i == 0) {
            out = std::move(f);
            continue;
        }
        for (std::size_t p = 0; p < out.v.size(); ++p) out.v[p] = std::max(out.v[p], f.v[p]);
    }
    return out;
}

}  // namespace

CompareResult compare_images(const Image& a, const Image& b, const CompareOptions& o,
                             const GateSet& gates) {
    const auto start = std::chrono::steady_clock::now();
    require_comparable(a, b);
    CompareResult r;
    r.a = a.info, r.b = b.info, r.width = a.width, r.height = a.height, r.channels = a.channels;
    r.options = o;
    r.warnings = a.warnings;
    r.warnings.insert(r.warnings.end(), b.warnings.begin(), b.warnings.end());
    r.mask_images = build_masks(a, b, o, r);
    r.region = r.mask_images.front().in;

    const bool ldr = a.info.display_referred && b.info.display_referred;
    r.flip_input = ldr ? "LDR: both inputs display-encoded; their decoded values, clamped to [0,1]"
                       : fmt::format(
                             "HDR: linear values x 2^{:g} (EV {:g}), ACES filmic (Narkowicz "
                             "fit, FLIP's 0.6 pre-exposure), clamped to [0,1]",
                             o.flip_exposure, o.flip_exposure);
    const DisplayTransform da(a, ldr, float(o.flip_exposure)), db(b, ldr, float(o.flip_exposure));
    // The display luminance of A and B: written by the strips FLIP asks for
    // (each row once), or by strips of its own when FLIP is off.
    ChannelGrid la(a.width, a.height), lb(a.width, a.height);
    const bool hdr = o.flip && o.hdr_flip && !ldr;
    if (hdr) {
        r.hdr_flip = hdr_flip_range(a);
        r.flip_input = fmt::format(
            "HDR-FLIP: the per-pixel max of LDR-FLIP at {} exposures from EV {:.4g} to {:.4g} "
            "(NVIDIA's range from A's max and median luminance{}), each through ACES filmic "
            "(Narkowicz fit, FLIP's 0.6 pre-exposure), clamped to [0,1]; SSIM at EV {:g}",
            r.hdr_flip->count, r.hdr_flip->start, r.hdr_flip->stop,
            r.hdr_flip->note.empty() ? "" : "; " + r.hdr_flip->note, o.flip_exposure);
        r.flip = hdr_flip_map(a, b, *r.hdr_flip, o.ppd);
    }
    if (hdr || !o.flip)
        for_each_strip(a.height, 128, [&](int y0, int y1) {
            da.rows(y0, y1, 0, &la);
            db.rows(y0, y1, 0, &lb);
        });
    else
        r.flip = flip_map([&](int y0, int y1, int halo) { return da.rows(y0, y1, halo, &la); },
                          [&](int y0, int y1, int halo) { return db.rows(y0, y1, halo, &lb); },
                          a.width, a.height, o.ppd);
    ChannelGrid ssim;
    if (o.ssim) ssim = ssim_map(la, lb, 1.0);
    if (o.shift) r.shift = phase_correlation_shift(la, lb);
    error_maps(a, b, r);
    r.gain = least_squares_gain(a, b, r.region);

    std::vector<const std::vector<std::uint8_t>*> in;
    std::vector<MetricOptions> metric_options;
    for (const Mask& mask : r.mask_images) {
        const Gate& gate =
            gates.masks.count(mask.name) ? gates.masks.at(mask.name) : gates.masks.at("all");
        MetricOptions mo{o.relative_floor, o.psnr_peak, over_requests(gate)};
        for (double t : o.ladder) mo.over.push_back({t, 0.0});
        in.push_back(&mask.in);
        metric_options.push_back(std::move(mo));
    }
    std::vector<PixelMetrics> metrics = pixel_metrics(a, b, in, metric_options);
    const std::vector<MapStats> ssim_stats =
        o.ssim ? map_stats(ssim, r.mask_images, false) : std::vector<MapStats>{};
    const std::vector<MapStats> flip_stats =
        o.flip ? map_stats(r.flip, r.mask_images, true) : std::vector<MapStats>{};
    for (std::size_t i = 0; i < r.mask_images.size(); ++i) {
        const Mask& mask = r.mask_images[i];
        MaskResult m{mask.name, mask.description, std::move(metrics[i]), {}, {}, {}, {}, {}, {},
                     {}};
        if (o.ssim) set_stats(ssim_stats[i], m.ssim);
        if (o.flip) set_stats(flip_stats[i], m.flip_mean, &m.flip_max, &m.flip_p95);
        if (o.flip) set_weighted(flip_stats[i], m);
        r.masks.push_back(std::move(m));
    }
    add_findings(a, b, r);
    r.gates = gates;
    r.evaluation = evaluate(r, gates);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return r;
}

}  // namespace shadecheck::compare
