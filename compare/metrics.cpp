#include "compare/metrics.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <cmath>
#include <stdexcept>

namespace shadecheck::compare {

namespace {

struct Position {
    double error = -1.0;
    std::size_t pixel = 0;
    int channel = 0;
    float a = 0, b = 0;
    void offer(double e, std::size_t p, int c, float va, float vb) {
        if (e > error) *this = {e, p, c, va, vb};
    }
    void merge(const Position& o) {
        // Ties go to the first pixel in row-major order, whatever the split.
        if (o.error > error || (!(o.error < error) && o.pixel < pixel)) *this = o;
    }
};

struct Acc {
    std::size_t mask_pixels = 0, pixels = 0, nonfinite_a = 0, nonfinite_b = 0, nan_a = 0, nan_b = 0;
    double sum_abs = 0, sum_signed = 0, sum_sq = 0, sum_rel = 0;
    Position max_abs, max_rel;
    std::vector<std::size_t> over;

    void merge(const Acc& o) {
        mask_pixels += o.mask_pixels;
        pixels += o.pixels;
        nonfinite_a += o.nonfinite_a;
        nonfinite_b += o.nonfinite_b;
        nan_a += o.nan_a;
        nan_b += o.nan_b;
        sum_abs += o.sum_abs;
        sum_signed += o.sum_signed;
        sum_sq += o.sum_sq;
        sum_rel += o.sum_rel;
        max_abs.merge(o.max_abs);
        max_rel.merge(o.max_rel);
        for (std::size_t i = 0; i < over.size(); ++i) over[i] += o.over[i];
    }
};

/// Counts a pixel whose values are not all finite; returns true if it was.
bool count_nonfinite(Acc& acc, const float* pa, const float* pb, int nc) {
    bool bad_a = false, bad_b = false, nan_a = false, nan_b = false;
    for (int c = 0; c < nc; ++c) {
        bad_a |= !std::isfinite(pa[c]);
        bad_b |= !std::isfinite(pb[c]);
        nan_a |= std::isnan(pa[c]);
        nan_b |= std::isnan(pb[c]);
    }
    acc.nonfinite_a += bad_a;
    acc.nonfinite_b += bad_b;
    acc.nan_a += nan_a;
    acc.nan_b += nan_b;
    return bad_a || bad_b;
}

void accumulate_pixel(Acc& acc, const float* pa, const float* pb, int nc, std::size_t p,
                      const MetricOptions& o) {
    ++acc.pixels;
    std::uint64_t hit = 0;  // one bit per request (at most 64, checked by the caller)
    for (int c = 0; c < nc; ++c) {
        const double d = double(pb[c]) - double(pa[c]), e = std::abs(d);
        const double r = e / std::max(std::abs(double(pa[c])), o.relative_floor);
        acc.sum_abs += e;
        acc.sum_signed += d;
        acc.sum_sq += d * d;
        acc.sum_rel += r;
        acc.max_abs.offer(e, p, c, pa[c], pb[c]);
        acc.max_rel.offer(r, p, c, pa[c], pb[c]);
        for (std::size_t i = 0; i < o.over.size(); ++i)
            if (e > o.over[i].threshold && (o.over[i].relative <= 0.0 || r > o.over[i].relative))
                hit |= std::uint64_t(1) << i;
    }
    for (std::size_t i = 0; i < o.over.size(); ++i) acc.over[i] += (hit >> i) & 1u;
}

WorstValue worst(const Position& pos, const Image& a) {
    if (pos.error < 0.0) return {};
    return {pos.error, int(pos.pixel % std::size_t(a.width)), int(pos.pixel / std::size_t(a.width)),
            a.channels[std::size_t(pos.channel)], pos.a, pos.b};
}

}  // namespace

PixelMetrics pixel_metrics(const Image& a, const Image& b, const std::vector<std::uint8_t>& mask,
                           const MetricOptions& o) {
    return pixel_metrics(a, b, std::vector<const std::vector<std::uint8_t>*>{&mask}, {o}).front();
}

std::vector<PixelMetrics> pixel_metrics(const Image& a, const Image& b,
                                        const std::vector<const std::vector<std::uint8_t>*>& masks,
                                        const std::vector<MetricOptions>& options) {
    const int nc = a.channel_count();
    const std::size_t nm = masks.size();
    if (options.size() != nm) throw std::invalid_argument("pixel_metrics: one MetricOptions per mask");
    std::vector<Acc> zero(nm);
    for (std::size_t m = 0; m < nm; ++m) {
        if (options[m].over.size() > 64) throw std::invalid_argument("pixel_metrics: more than 64 thresholds");
        zero[m].over.assign(options[m].over.size(), 0);
    }
    const std::vector<Acc> accs = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, a.pixel_count(), 4096), zero,
        [&](const tbb::blocked_range<std::size_t>& r, std::vector<Acc> part) {
            for (std::size_t p = r.begin(); p < r.end(); ++p) {
                const float* pa = &a.pixels[p * std::size_t(nc)];
                const float* pb = &b.pixels[p * std::size_t(nc)];
                for (std::size_t m = 0; m < nm; ++m) {
                    if (!(*masks[m])[p]) continue;
                    ++part[m].mask_pixels;
                    if (!count_nonfinite(part[m], pa, pb, nc)) accumulate_pixel(part[m], pa, pb, nc, p, options[m]);
                }
            }
            return part;
        },
        [](std::vector<Acc> x, const std::vector<Acc>& y) {
            for (std::size_t m = 0; m < x.size(); ++m) x[m].merge(y[m]);
            return x;
        });
    std::vector<PixelMetrics> out;
    for (std::size_t k = 0; k < nm; ++k) {
        const Acc& acc = accs[k];
        const MetricOptions& o = options[k];
        PixelMetrics m;
        m.mask_pixels = acc.mask_pixels;
        m.pixels = acc.pixels;
        m.nonfinite_a = acc.nonfinite_a;
        m.nonfinite_b = acc.nonfinite_b;
        m.nan_a = acc.nan_a;
        m.nan_b = acc.nan_b;
        const double values = double(acc.pixels) * nc;
        if (acc.pixels > 0) {
            m.mean_abs = acc.sum_abs / values;
            m.mean_signed = acc.sum_signed / values;
            m.rmse = std::sqrt(acc.sum_sq / values);
            m.mean_rel = acc.sum_rel / values;
        }
        m.psnr = m.rmse > 0.0 ? 20.0 * std::log10(o.psnr_peak / m.rmse)
                              : std::numeric_limits<double>::infinity();
        m.max_abs = worst(acc.max_abs, a);
        m.max_rel = worst(acc.max_rel, a);
        for (std::size_t i = 0; i < o.over.size(); ++i)
            m.over.push_back({o.over[i].threshold, o.over[i].relative, acc.over[i],
                              acc.pixels ? 100.0 * double(acc.over[i]) / double(acc.pixels) : 0.0});
        out.push_back(std::move(m));
    }
    return out;
}

}  // namespace shadecheck::compare
