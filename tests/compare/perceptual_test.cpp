// SSIM and FLIP: known cases, and SSIM against a direct evaluation of
// Wang et al.'s formula.
#include <catch2/catch.hpp>
#include <cmath>

#include "compare/colour.h"
#include "compare/flip.h"
#include "compare/ssim.h"
#include "compare_test_images.h"

using namespace compare_test;
using Catch::Detail::Approx;

namespace {

cmp::ChannelGrid plane_of(const cmp::Image& img, int c) {
    cmp::ChannelGrid p(img.width, img.height);
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) p(x, y) = img.at(x, y, c);
    return p;
}

cmp::RgbPlanes rgb_of(const cmp::Image& img) {
    return {plane_of(img, 0), plane_of(img, 1), plane_of(img, 2)};
}

/// SSIM at (x, y) straight from the paper: an explicit 11x11 Gaussian window,
/// edge pixels repeated, in double precision.
double ssim_direct(const cmp::ChannelGrid& a, const cmp::ChannelGrid& b, int x, int y) {
    double wsum = 0, ma = 0, mb = 0, aa = 0, bb = 0, ab = 0;
    for (int j = -5; j <= 5; ++j)
        for (int i = -5; i <= 5; ++i) {
            const double w = std::exp(-(i * i + j * j) / (2.0 * 1.5 * 1.5));
            const int xx = std::clamp(x + i, 0, a.width - 1),
                      yy = std::clamp(y + j, 0, a.height - 1);
            const double va = a(xx, yy), vb = b(xx, yy);
            wsum += w, ma += w * va, mb += w * vb, aa += w * va * va, bb += w * vb * vb,
                ab += w * va * vb;
        }
    ma /= wsum, mb /= wsum, aa /= wsum, bb /= wsum, ab /= wsum;
    const double c1 = 0.01 * 0.01, c2 = 0.03 * 0.03;
    return ((2 * ma * mb + c1) * (2 * (ab - ma * mb) + c2)) /
           ((ma * ma + mb * mb + c1) * (aa - ma * ma + bb - mb * mb + c2));
}

}  // namespace

TEST_CASE("ssim: identical images give 1 at every pixel") {
    const cmp::ChannelGrid a = plane_of(noise(23, 19, 3), 0);
    const cmp::ChannelGrid s = cmp::ssim_map(a, a);
    for (float v : s.v) REQUIRE(v == Approx(1.0).margin(1e-6));
}

TEST_CASE("ssim: the map equals a direct evaluation of Wang et al. (2004) with L = 1") {
    const unsigned seed = 11;
    INFO("seed " << seed);
    const cmp::ChannelGrid a = plane_of(noise(24, 20, seed), 1),
                           b = plane_of(noise(24, 20, seed + 1, 0.2f, 0.8f), 1);
    const cmp::ChannelGrid s = cmp::ssim_map(a, b);
    for (auto [x, y] : {std::pair{0, 0}, {5, 7}, {12, 10}, {23, 19}, {1, 18}}) {
        INFO("pixel " << x << "," << y);
        CHECK(s(x, y) == Approx(ssim_direct(a, b, x, y)).margin(2e-5));
    }
}

TEST_CASE("ssim: more noise gives lower SSIM") {
    const cmp::Image a = textured(48, 48);
    cmp::Image small = a, large = a;
    const cmp::Image n = noise(48, 48, 5, -1.0f, 1.0f);
    for (std::size_t i = 0; i < a.pixels.size(); ++i) {
        small.pixels[i] += 0.01f * n.pixels[i];
        large.pixels[i] += 0.1f * n.pixels[i];
    }
    auto mean = [](const cmp::ChannelGrid& p) {
        double s = 0;
        for (float v : p.v) s += v;
        return s / double(p.v.size());
    };
    const double s_small = mean(cmp::ssim_map(plane_of(a, 0), plane_of(small, 0)));
    const double s_large = mean(cmp::ssim_map(plane_of(a, 0), plane_of(large, 0)));
    CHECK(s_small < 1.0);
    CHECK(s_large < s_small);
}

TEST_CASE("flip: identical images give 0 everywhere") {
    const cmp::Image a = textured(40, 30);
    const cmp::ChannelGrid f = cmp::flip_map(rgb_of(a), rgb_of(a));
    for (float v : f.v) REQUIRE(v == 0.0f);
}

TEST_CASE("flip: cmax is the Hunt-adjusted HyAB distance of green and blue, to the power 0.7") {
    // Green Lab (87.73, -86.18, 83.18), blue (32.30, 79.19, -107.86); Hunt scales a, b by L/100.
    const double ga = -86.18 * 0.8773, gb = 83.18 * 0.8773, ba = 79.19 * 0.3230,
                 bb = -107.86 * 0.3230;
    const double hyab = (87.73 - 32.30) + std::hypot(ga - ba, gb - bb);
    CHECK(cmp::flip_cmax() == Approx(std::pow(hyab, 0.7)).epsilon(2e-3));
}

TEST_CASE("flip: black against white is in the top 5% of the scale (colour term only)") {
    // HyAB = 100, 100^0.7 = 25.1 > pc·cmax: mapped into (pt, 1].
    const cmp::ChannelGrid f =
        cmp::flip_map(rgb_of(constant(32, 32, 0.0f)), rgb_of(constant(32, 32, 1.0f)));
    const double cmax = cmp::flip_cmax(), e = std::pow(100.0, 0.7);
    const double expected = 0.95 + (e - 0.4 * cmax) / (cmax - 0.4 * cmax) * 0.05;
    for (float v : f.v) REQUIRE(v == Approx(expected).epsilon(1e-4));
}

TEST_CASE("flip: errors stay in [0,1] and grow with the difference") {
    const cmp::Image a = textured(64, 64);
    cmp::Image small = a, large = a;
    for (auto& v : small.pixels) v = std::min(1.0f, v + 0.02f);
    for (auto& v : large.pixels) v = std::min(1.0f, v + 0.2f);
    auto mean = [&](const cmp::Image& b) {
        const cmp::ChannelGrid f = cmp::flip_map(rgb_of(a), rgb_of(b));
        double s = 0;
        for (float v : f.v) {
            REQUIRE(v >= 0.0f);
            REQUIRE(v <= 1.0f);
            s += v;
        }
        return s / double(f.v.size());
    };
    const double m_small = mean(small), m_large = mean(large);
    CHECK(m_small > 0.0);
    CHECK(m_large > m_small);
    const cmp::Image n = noise(64, 64, 9);
    mean(n);
}

TEST_CASE("tone map: the fixed HDR exposure maps 0 to 0, is monotonic, and never exceeds 1") {
    CHECK(cmp::tone_map_aces(0.0f, 0.0f) == 0.0f);
    float last = 0.0f;
    for (float x : {0.01f, 0.1f, 0.18f, 0.5f, 1.0f, 4.0f, 100.0f}) {
        const float y = cmp::tone_map_aces(x, 0.0f);
        CHECK(y > last);
        CHECK(y <= 1.0f);
        last = y;
    }
    CHECK(cmp::tone_map_aces(0.5f, 1.0f) == Approx(cmp::tone_map_aces(1.0f, 0.0f)));
}

TEST_CASE("colour: sRGB decode and encode are inverse, with the IEC 61966-2-1 knee") {
    for (float v : {0.0f, 0.02f, 0.04045f, 0.2f, 0.5f, 1.0f})
        CHECK(cmp::linear_to_srgb(cmp::srgb_to_linear(v)) == Approx(v).margin(1e-6));
    CHECK(cmp::srgb_to_linear(0.5f) == Approx(0.2140411).epsilon(1e-5));
}
