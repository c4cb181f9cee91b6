// Global gain, sub-pixel shift and the uniform-image warning: recovered and reported.
#include <catch2/catch.hpp>

#include <algorithm>
#include <limits>

#include "compare/compare.h"
#include "compare_test_images.h"

using namespace compare_test;
using Catch::Detail::Approx;

namespace {

bool has_finding(const cmp::CompareResult& r, const std::string& text) {
    for (const auto& f : r.findings)
        if (f.find(text) != std::string::npos) return true;
    return false;
}

}  // namespace

TEST_CASE("gain: B = 1.5 A is recovered within 1e-6 and reported as 'B is 1.5x A'") {
    const cmp::Image a = noise(64, 64, 21, 0.05f, 0.6f);
    cmp::Image b = a;
    for (auto& v : b.pixels) v *= 1.5f;
    const cmp::CompareResult r = cmp::compare_images(a, b);
    REQUIRE(r.gain.valid);
    CHECK(std::abs(r.gain.gain - 1.5) < 1e-6);
    CHECK(r.gain.rmse_after < 1e-6);
    CHECK(has_finding(r, "B is 1.5x A"));
}

TEST_CASE("gain: no gain finding when a gain does not explain the difference") {
    const cmp::Image a = noise(32, 32, 1), b = noise(32, 32, 2);
    const cmp::CompareResult r = cmp::compare_images(a, b);
    CHECK_FALSE(has_finding(r, "x A"));
}

TEST_CASE("shift: a 1-pixel shift to the right is estimated as 1.0 +- 0.05 px") {
    const cmp::CompareResult r =
        cmp::compare_images(textured(128, 96), textured(128, 96, 1.0, 0.0));
    REQUIRE(r.shift.valid);
    CHECK(r.shift.dx == Approx(1.0).margin(0.05));
    CHECK(r.shift.dy == Approx(0.0).margin(0.05));
    CHECK(has_finding(r, "B is 1.00 px right of A"));
}

TEST_CASE("shift: a 1-pixel shift upwards is estimated as dy = -1.0 +- 0.05 px") {
    const cmp::CompareResult r =
        cmp::compare_images(textured(96, 128), textured(96, 128, 0.0, -1.0));
    CHECK(r.shift.dx == Approx(0.0).margin(0.05));
    CHECK(r.shift.dy == Approx(-1.0).margin(0.05));
    CHECK(has_finding(r, "px up"));
}

TEST_CASE("shift: a half-pixel shift of a band-limited image is estimated within 0.1 px") {
    const cmp::CompareResult r =
        cmp::compare_images(textured(128, 128), textured(128, 128, 0.5, 0.0));
    CHECK(r.shift.dx == Approx(0.5).margin(0.1));
    CHECK(r.shift.dy == Approx(0.0).margin(0.05));
}

TEST_CASE("shift: identical images show no shift and no finding") {
    const cmp::CompareResult r = cmp::compare_images(textured(64, 64), textured(64, 64));
    CHECK(r.shift.dx == Approx(0.0).margin(0.01));
    CHECK(r.shift.dy == Approx(0.0).margin(0.01));
    CHECK(r.findings.empty());
}

TEST_CASE(
    "shift and SSIM read the same display luminance with FLIP off (its strips write it "
    "otherwise)") {
    const cmp::Image a = textured(128, 96), b = textured(128, 96, 0.5, 0.25);
    cmp::CompareOptions no_flip;
    no_flip.flip = false;
    const cmp::CompareResult with = cmp::compare_images(a, b),
                             without = cmp::compare_images(a, b, no_flip);
    CHECK_FALSE(without.masks.front().flip_mean.has_value());
    // The same planes: equal up to the order of the parallel sums of the SSIM mean.
    CHECK(without.shift.dx == Approx(with.shift.dx).epsilon(1e-12));
    CHECK(without.shift.dy == Approx(with.shift.dy).epsilon(1e-12));
    CHECK(*without.masks.front().ssim == Approx(*with.masks.front().ssim).epsilon(1e-12));
    CHECK(with.shift.dx == Approx(0.5).margin(0.1));
}

namespace {

bool has_warning(const cmp::CompareResult& r, const std::string& text) {
    for (const auto& w : r.warnings)
        if (w.find(text) != std::string::npos) return true;
    return false;
}

}  // namespace

TEST_CASE("uniform: an image whose every value is equal is warned about, with the value") {
    const cmp::Image flat = constant(40, 30, 0.25f), textured_b = textured(40, 30);
    const cmp::CompareResult r = cmp::compare_images(flat, textured_b);
    CHECK(has_warning(r, "A is uniform (every value 0.25)"));
    CHECK_FALSE(has_warning(r, "B is uniform"));
    cmp::Image one_off = flat;
    one_off.pixels.back() = 0.2501f;  // the last value of the last parallel block
    CHECK_FALSE(has_warning(cmp::compare_images(one_off, textured_b), "is uniform"));
    cmp::Image signed_zeros = constant(40, 30, 0.0f);
    for (std::size_t i = 0; i < signed_zeros.pixels.size(); i += 7) signed_zeros.pixels[i] = -0.0f;
    CHECK(has_warning(cmp::compare_images(signed_zeros, textured_b), "A is uniform"));
}

TEST_CASE("uniform: with NaN the warning is std::minmax_element's answer, as before") {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (const std::size_t at :
         {std::size_t(0), std::size_t(1), std::size_t(1000), std::size_t(3599)}) {
        INFO("NaN at value " << at);
        cmp::Image a = constant(40, 30, 0.5f);
        a.pixels[at] = nan;
        const auto [lo, hi] = std::minmax_element(a.pixels.begin(), a.pixels.end());
        const bool expected = !(*hi > *lo);
        CHECK(has_warning(cmp::compare_images(a, textured(40, 30)), "A is uniform") == expected);
    }
}
