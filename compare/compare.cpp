#include "compare/compare.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <tuple>

#include "compare/colour.h"
#include "compare/error.h"
#include "compare/ssim.h"

namespace shadecheck::compare {

const MaskResult* find_mask(const CompareResult& result, const std::string& name) {
    for (const auto& m : result.masks)
        if (m.name == name) return &m;
    return nullptr;
}

namespace {

void require_size(std::size_t n, const CompareResult& r, const char* what) {
    if (n != std::size_t(r.width) * std::size_t(r.height))
        throw Error(ErrorKind::mismatch, fmt::format("{} has {} pixels, the images {}x{} = {}",
                                                     what, n, r.width, r.height,
                                                     std::size_t(r.width) * std::size_t(r.height)));
}

/// "all", then interior/silhouette/background (and lit/shadowed) when object ids exist.
std::vector<Mask> build_masks(const Image& a, const Image& b, const CompareOptions& o, CompareResult& r) {
    const std::size_t n = a.pixel_count();
    std::vector<std::uint8_t> base(n, 1);
    if (o.user_mask) {
        require_size(o.user_mask->size(), r, "--mask");
        base = *o.user_mask;
    }
    const std::vector<float>* ids = nullptr;
    const std::vector<float>* shadow = a.shadow ? &*a.shadow : b.shadow ? &*b.shadow : nullptr;
    if (o.object_id) ids = &*o.object_id, r.mask_source = o.object_id_source;
    else if (a.object_id) ids = &*a.object_id, r.mask_source = "objectId channel of A";
    else if (b.object_id) ids = &*b.object_id, r.mask_source = "objectId channel of B";
    else r.mask_source = "no object ids (no objectId channel in A or B, no --object-id)";
    std::vector<Mask> masks{{"all", o.user_mask ? "pixels in --mask" : "every pixel", base}};
    if (!ids) {
        if (o.ignore_edges > 0)
            throw Error(ErrorKind::io, "--ignore-edges needs object ids: " + r.mask_source);
        return masks;
    }
    require_size(ids->size(), r, "the object-id image");
    std::vector<Mask> regions = masks_from_object_id(*ids, a.width, a.height);
    if (shadow) {
        std::vector<Mask> s = masks_from_shadow(*shadow, regions[0]);
        regions.insert(regions.end(), s.begin(), s.end());
    }
    const auto near = o.ignore_edges > 0 ? dilate(regions[1].in, a.width, a.height, o.ignore_edges)
                                          : std::vector<std::uint8_t>{};
    for (auto& m : regions) {
        if (o.user_mask) m.in = intersect(m.in, base);
        if (o.ignore_edges > 0 && m.name != "silhouette") m.in = subtract(m.in, near);
    }
    if (o.ignore_edges > 0) {
        masks[0].in = subtract(masks[0].in, near);
        masks[0].description += fmt::format(", less pixels within {} px of a silhouette", o.ignore_edges);
    }
    masks.insert(masks.end(), regions.begin(), regions.end());
    return masks;
}

/// Linear display light in [0,1] for FLIP/SSIM: LDR files as decoded, HDR through the tone map.
RgbPlanes display_planes(const Image& img, bool ldr, float ev) {
    auto index = [&](const char* name) {
        auto it = std::find(img.channels.begin(), img.channels.end(), name);
        return it == img.channels.end() ? -1 : int(it - img.channels.begin());
    };
    int ch[3] = {index("R"), index("G"), index("B")};
    const int grey = index("Y") >= 0 ? index("Y") : 0;
    for (int& c : ch)
        if (c < 0) c = grey;
    RgbPlanes out{Plane(img.width, img.height), Plane(img.width, img.height), Plane(img.width, img.height)};
    const std::size_t nc = img.channels.size();
    const float scale = std::exp2(ev);
    tbb::parallel_for(std::size_t(0), img.pixel_count(), [&](std::size_t p) {
        for (int k = 0; k < 3; ++k) {
            float v = img.pixels[p * nc + std::size_t(ch[k])];
            if (!std::isfinite(v)) v = 0.0f;
            out[std::size_t(k)].v[p] = ldr ? std::clamp(v, 0.0f, 1.0f) : aces_curve(v * scale);
        }
    });
    return out;
}

/// sRGB-encoded luminance of display light: the plane SSIM and the shift estimate use.
Plane display_luma(const RgbPlanes& rgb) {
    Plane y(rgb[0].width, rgb[0].height);
    tbb::parallel_for(std::size_t(0), y.v.size(), [&](std::size_t i) {
        y.v[i] = linear_to_srgb(luminance(rgb[0].v[i], rgb[1].v[i], rgb[2].v[i]));
    });
    return y;
}

void error_maps(const Image& a, const Image& b, CompareResult& r) {
    r.abs_error = Plane(a.width, a.height);
    r.signed_error = Plane(a.width, a.height);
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

/// Mean and max of a map over a mask; with `p95`, the 95th percentile from a
/// 10000-bin histogram of [0,1] (maps in [0,1] only: resolution 1e-4).
void map_stats(const Plane& map, const Mask& mask, std::optional<double>& mean,
               std::optional<double>* max = nullptr, std::optional<double>* p95 = nullptr) {
    constexpr int kBins = 10000;
    std::vector<std::size_t> histogram(p95 ? kBins + 1 : 0);
    double sum = 0, top = -std::numeric_limits<double>::infinity();
    std::size_t n = 0;
    for (std::size_t i = 0; i < map.v.size(); ++i) {
        const float v = map.v[i];
        if (!mask.in[i] || !std::isfinite(v)) continue;
        sum += v, top = std::max(top, double(v)), ++n;
        if (p95) ++histogram[std::size_t(std::clamp(v, 0.0f, 1.0f) * kBins)];
    }
    if (n == 0) return;
    mean = sum / double(n);
    if (max) *max = top;
    if (p95) {
        std::size_t seen = 0, bin = 0;
        while (bin < histogram.size() && double(seen + histogram[bin]) < 0.95 * double(n)) seen += histogram[bin++];
        *p95 = std::min(top, (double(bin) + 1.0) / kBins);
    }
}

std::string direction(double d, const char* positive, const char* negative) {
    return fmt::format("{:.2f} px {}", std::abs(d), d >= 0 ? positive : negative);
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
        if (m) r.findings.push_back(fmt::format("{} has {} pixels with NaN or Inf ({} with NaN); "
                                                "they are excluded from the metrics",
                                                img, m, n));
    if (a.info.transfer != b.info.transfer)
        r.warnings.push_back(fmt::format(
            "transfer functions differ: A ({}) is {}, B ({}) is {}; both were decoded to linear "
            "light, check that neither was rendered with a display transform baked in",
            a.info.path, a.info.transfer, b.info.path, b.info.transfer));
    for (const auto* img : {&a, &b}) {
        auto [lo, hi] = std::minmax_element(img->pixels.begin(), img->pixels.end());
        if (lo != img->pixels.end() && !(*hi > *lo))  // every value equal
            r.warnings.push_back(fmt::format("{} is uniform (every value {:g}): an empty render?",
                                             img == &a ? "A" : "B", *lo));
    }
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
                       : fmt::format("HDR: linear values x 2^{:g} (EV {:g}), ACES filmic (Narkowicz "
                                     "fit, FLIP's 0.6 pre-exposure), clamped to [0,1]",
                                     o.flip_exposure, o.flip_exposure);
    const RgbPlanes da = display_planes(a, ldr, float(o.flip_exposure));
    const RgbPlanes db = display_planes(b, ldr, float(o.flip_exposure));
    const Plane la = display_luma(da), lb = display_luma(db);
    Plane ssim;
    if (o.ssim) ssim = ssim_map(la, lb, 1.0);
    if (o.flip) r.flip = flip_map(da, db, o.ppd);
    if (o.shift) r.shift = phase_correlation_shift(la, lb);
    error_maps(a, b, r);
    r.gain = least_squares_gain(a, b, r.region);

    for (const Mask& mask : r.mask_images) {
        const Gate& gate = gates.masks.count(mask.name) ? gates.masks.at(mask.name) : gates.masks.at("all");
        MetricOptions mo{o.relative_floor, o.psnr_peak, over_requests(gate)};
        for (double t : o.ladder) mo.over.push_back({t, 0.0});
        MaskResult m{mask.name, mask.description, pixel_metrics(a, b, mask.in, mo), {}, {}, {}, {}};
        if (o.ssim) map_stats(ssim, mask, m.ssim);
        if (o.flip) map_stats(r.flip, mask, m.flip_mean, &m.flip_max, &m.flip_p95);
        r.masks.push_back(std::move(m));
    }
    add_findings(a, b, r);
    r.gates = gates;
    r.evaluation = evaluate(r, gates);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return r;
}

}  // namespace shadecheck::compare
