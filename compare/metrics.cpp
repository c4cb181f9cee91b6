#include "compare/metrics.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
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

/// The distinct over-requests of every mask, so that each pixel is tested
/// against each threshold once, whichever masks it belongs to.
struct Requests {
    std::vector<OverRequest> distinct;
    std::vector<std::vector<std::size_t>> of_mask;  ///< index into `distinct` per mask request
};

Requests distinct_requests(const std::vector<MetricOptions>& options) {
    Requests out;
    for (const MetricOptions& o : options) {
        out.of_mask.emplace_back();
        for (const OverRequest& q : o.over) {
            std::size_t i = 0;
            while (i < out.distinct.size() && !(out.distinct[i].threshold == q.threshold &&
                                                out.distinct[i].relative == q.relative))
                ++i;
            if (i == out.distinct.size()) out.distinct.push_back(q);
            out.of_mask.back().push_back(i);
        }
    }
    return out;
}

constexpr std::size_t kBlock = 4096;  // pixels whose differences are held at once

enum Flag : std::uint8_t { nonfinite_a = 1, nonfinite_b = 2, nan_a = 4, nan_b = 8 };

/// The differences of a block of pixels, computed once for every mask that
/// shares a relative floor: per value d, e and r; per pixel its NaN/Inf flags
/// and, per distinct request, whether a value exceeds it.
struct BlockDifferences {
    std::vector<double> d, e, r;
    std::vector<std::uint8_t> flags, hit;

    void compute(const Image& a, const Image& b, std::size_t p0, std::size_t p1, double floor,
                 const std::vector<OverRequest>& requests) {
        const std::size_t nc = a.channels.size(), nv = (p1 - p0) * nc, nq = requests.size();
        const float* va = &a.pixels[p0 * nc];
        const float* vb = &b.pixels[p0 * nc];
        d.resize(nv), e.resize(nv), r.resize(nv);
        for (std::size_t v = 0; v < nv; ++v) {  // NaN/Inf values give NaN/Inf here, never used
            d[v] = double(vb[v]) - double(va[v]), e[v] = std::abs(d[v]);
            r[v] = e[v] / std::max(std::abs(double(va[v])), floor);
        }
        flags.assign(p1 - p0, 0);
        hit.assign((p1 - p0) * nq, 0);
        for (std::size_t i = 0; i < p1 - p0; ++i)
            for (std::size_t c = 0; c < nc; ++c) {
                const std::size_t v = i * nc + c;
                flags[i] |= (std::isfinite(va[v]) ? 0 : nonfinite_a) |
                            (std::isfinite(vb[v]) ? 0 : nonfinite_b) |
                            (std::isnan(va[v]) ? nan_a : 0) | (std::isnan(vb[v]) ? nan_b : 0);
                for (std::size_t q = 0; q < nq; ++q)
                    hit[i * nq + q] |= e[v] > requests[q].threshold &&
                                       (requests[q].relative <= 0.0 || r[v] > requests[q].relative);
            }
    }
};

/// Adds one block to one mask's accumulator, value by value in pixel and
/// channel order: the same sums, in the same order, as a pass per mask.
void accumulate(Acc& acc, const BlockDifferences& px, const Image& a, const Image& b,
                std::size_t p0, std::size_t p1, const std::vector<std::uint8_t>& mask,
                const std::vector<std::size_t>& requests, std::size_t nq) {
    const std::size_t nc = a.channels.size();
    for (std::size_t p = p0; p < p1; ++p) {
        if (!mask[p]) continue;
        const std::size_t i = p - p0;
        const std::uint8_t f = px.flags[i];
        ++acc.mask_pixels;
        acc.nonfinite_a += (f & nonfinite_a) != 0, acc.nonfinite_b += (f & nonfinite_b) != 0;
        acc.nan_a += (f & nan_a) != 0, acc.nan_b += (f & nan_b) != 0;
        if (f & (nonfinite_a | nonfinite_b)) continue;
        ++acc.pixels;
        for (std::size_t c = 0; c < nc; ++c) {
            const std::size_t v = i * nc + c;
            acc.sum_abs += px.e[v];
            acc.sum_signed += px.d[v];
            acc.sum_sq += px.d[v] * px.d[v];
            acc.sum_rel += px.r[v];
            acc.max_abs.offer(px.e[v], p, int(c), a.pixels[p * nc + c], b.pixels[p * nc + c]);
            acc.max_rel.offer(px.r[v], p, int(c), a.pixels[p * nc + c], b.pixels[p * nc + c]);
        }
        for (std::size_t k = 0; k < requests.size(); ++k)
            acc.over[k] += px.hit[i * nq + requests[k]];
    }
}

WorstValue worst(const Position& pos, const Image& a) {
    if (pos.error < 0.0) return {};
    return {pos.error,
            int(pos.pixel % std::size_t(a.width)),
            int(pos.pixel / std::size_t(a.width)),
            a.channels[std::size_t(pos.channel)],
            pos.a,
            pos.b};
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
    if (options.size() != nm)
        throw std::invalid_argument("pixel_metrics: one MetricOptions per mask");
    std::vector<Acc> zero(nm);
    for (std::size_t m = 0; m < nm; ++m) zero[m].over.assign(options[m].over.size(), 0);
    // Masks sharing a relative floor share each block's differences (compare_images
    // gives every mask the same floor); a mask with another floor gets its own.
    std::vector<std::size_t> group(nm);  // index of the first mask with the same floor
    for (std::size_t m = 0; m < nm; ++m) {
        group[m] = m;
        for (std::size_t k = 0; k < m && group[m] == m; ++k)
            if (options[k].relative_floor == options[m].relative_floor) group[m] = k;
    }
    const Requests requests = distinct_requests(options);
    const std::size_t nq = requests.distinct.size();
    const std::vector<Acc> accs = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, a.pixel_count(), kBlock), zero,
        [&](const tbb::blocked_range<std::size_t>& r, std::vector<Acc> part) {
            // TBB's ranges can be far larger than the grain: blocks of at most
            // kBlock pixels keep the differences in cache.
            BlockDifferences px;
            for (std::size_t p0 = r.begin(); p0 < r.end(); p0 += kBlock) {
                const std::size_t p1 = std::min(r.end(), p0 + kBlock);
                for (std::size_t g = 0; g < nm; ++g) {
                    if (group[g] != g) continue;
                    px.compute(a, b, p0, p1, options[g].relative_floor, requests.distinct);
                    for (std::size_t m = g; m < nm; ++m)
                        if (group[m] == g)
                            accumulate(part[m], px, a, b, p0, p1, *masks[m], requests.of_mask[m],
                                       nq);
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
