// The gate map: error over each pixel's own gate, fixed scale, outlined excess.
#include "validate/gate_map.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "compare/colour.h"

namespace shadecheck::validate {

namespace {

/// The floor of the relative error's denominator, as in evaluate_plan (gate_plan.cpp).
constexpr double kRelativeFloor = 0.01;

/// |B−A| over its gate for one channel; see gate_ratio.
double channel_ratio(double va, double vb, const GateRegion& g) {
    const double d = std::abs(vb - va);
    if (!std::isfinite(d)) return std::numeric_limits<double>::infinity();
    const double rel = d / std::max(std::abs(va), kRelativeFloor);
    const double by_abs = g.abs > 0 ? d / g.abs : std::numeric_limits<double>::infinity();
    const double by_rel = g.rel > 0 ? rel / g.rel : std::numeric_limits<double>::infinity();
    // Both tests must be exceeded: the nearer one to passing decides.
    const double r = std::min(by_abs, by_rel);
    // Both thresholds 0: any difference is over.
    return std::isinf(r) ? (d > 0 ? r : 0.0) : r;
}

constexpr compare::Rgb8 kOutline = {0, 200, 255};

}  // namespace

std::vector<float> gate_ratio(const GatePlan& plan, const compare::Image& a,
                              const compare::Image& b, const std::vector<std::uint8_t>* only) {
    const std::size_t nc = a.channels.size(), n = a.pixel_count();
    std::vector<float> out(n, -1.0f);
    for (std::size_t p = 0; p < n; ++p) {
        if (only && !(*only)[p]) continue;
        const GateRegion& g = plan.regions[plan.region_of[p]];
        double worst = 0;
        for (std::size_t c = 0; c < nc; ++c)
            worst = std::max(worst, channel_ratio(a.pixels[p * nc + c], b.pixels[p * nc + c], g));
        // Kept above 1 when it is, whatever the rounding to float.
        out[p] = worst > 1.0 ? std::max(float(worst), std::nextafter(1.0f, 2.0f)) : float(worst);
    }
    return out;
}

int gate_map_zoom(int width) {
    return std::clamp(256 / std::max(1, width), 1, 8);
}

compare::Rgb8Image gate_map_image(const std::vector<float>& ratio, int width, int height) {
    const int k = gate_map_zoom(width);
    compare::Rgb8Image img{width * k, height * k,
                           std::vector<std::uint8_t>(std::size_t(width * k) * (height * k) * 3)};
    auto over = [&](int x, int y) {
        if (x < 0 || y < 0 || x >= width || y >= height) return false;
        return ratio[std::size_t(y) * std::size_t(width) + std::size_t(x)] > 1.0f;
    };
    // The outline is one output pixel wide when k < 4, else two.
    const int line = k >= 4 ? 2 : 1;
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const float v = ratio[std::size_t(y) * std::size_t(width) + std::size_t(x)];
            const compare::Rgb8 fill =
                v < 0 ? compare::Rgb8{128, 128, 128} : compare::magma(std::min(v, 1.0f));
            const bool out = over(x, y);
            for (int dy = 0; dy < k; ++dy)
                for (int dx = 0; dx < k; ++dx) {
                    // With k = 1 the whole pixel is the outline: over-gate pixels are cyan.
                    const bool edge = out && (k == 1 || (dx < line && !over(x - 1, y)) ||
                                              (dx >= k - line && !over(x + 1, y)) ||
                                              (dy < line && !over(x, y - 1)) ||
                                              (dy >= k - line && !over(x, y + 1)));
                    const compare::Rgb8& c = edge ? kOutline : fill;
                    img.set(x * k + dx, y * k + dy, c[0], c[1], c[2]);
                }
        }
    return img;
}

}  // namespace shadecheck::validate
