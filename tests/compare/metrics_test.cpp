// Pixel metrics against values worked out by hand, and the known cases.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "compare/compare.h"
#include "compare_test_images.h"

using namespace compare_test;
using Catch::Detail::Approx;

namespace {

std::vector<std::uint8_t> everything(const cmp::Image& img) {
    return std::vector<std::uint8_t>(img.pixel_count(), 1);
}

// Two pixels, worked by hand: d = (0.05, 0, -0.1), (0.001, -0.2, 0).
const cmp::Image kA = cmp::make_image(2, 1, {"R", "G", "B"}, {0.2f, 0.4f, 0.6f, 0.0f, 1.0f, 0.5f});
const cmp::Image kB =
    cmp::make_image(2, 1, {"R", "G", "B"}, {0.25f, 0.4f, 0.5f, 0.001f, 0.8f, 0.5f});

}  // namespace

TEST_CASE("metrics: MAE, RMSE and PSNR equal the hand computation on a 2-pixel image") {
    const cmp::PixelMetrics m = cmp::pixel_metrics(kA, kB, everything(kA), {});
    CHECK(m.pixels == 2);
    CHECK(m.mean_abs == Approx(0.351 / 6).epsilon(1e-6));
    CHECK(m.mean_signed == Approx(-0.249 / 6).epsilon(1e-5));
    CHECK(m.rmse == Approx(std::sqrt(0.052501 / 6)).epsilon(1e-6));
    CHECK(m.psnr == Approx(20.0 * std::log10(1.0 / std::sqrt(0.052501 / 6))).epsilon(1e-6));
}

TEST_CASE("metrics: the max absolute error names its pixel, channel and both values") {
    const cmp::PixelMetrics m = cmp::pixel_metrics(kA, kB, everything(kA), {});
    CHECK(m.max_abs.error == Approx(0.2).epsilon(1e-6));
    CHECK(m.max_abs.x == 1);
    CHECK(m.max_abs.y == 0);
    CHECK(m.max_abs.channel == "G");
    CHECK(m.max_abs.a == Approx(1.0));
    CHECK(m.max_abs.b == Approx(0.8));
}

TEST_CASE("metrics: relative error is |B-A| / max(|A|, floor), floor 0.01 by default") {
    const cmp::PixelMetrics m = cmp::pixel_metrics(kA, kB, everything(kA), {});
    // 0.05/0.2, 0, 0.1/0.6, 0.001/0.01 (floored), 0.2/1, 0
    CHECK(m.mean_rel == Approx((0.25 + 0.1 / 0.6 + 0.1 + 0.2) / 6).epsilon(1e-5));
    CHECK(m.max_rel.error == Approx(0.25).epsilon(1e-5));
    CHECK(m.max_rel.channel == "R");
    cmp::MetricOptions o;
    o.relative_floor = 0.1;
    CHECK(cmp::pixel_metrics(kA, kB, everything(kA), o).mean_rel ==
          Approx((0.25 + 0.1 / 0.6 + 0.01 + 0.2) / 6).epsilon(1e-5));
}

TEST_CASE(
    "metrics: a pixel counts once over a threshold, and a relative limit must also be exceeded") {
    cmp::MetricOptions o;
    o.over = {{0.06, 0.0}, {0.15, 0.0}, {0.04, 0.2}, {0.3, 0.0}};
    const cmp::PixelMetrics m = cmp::pixel_metrics(kA, kB, everything(kA), o);
    REQUIRE(m.over.size() == 4);
    CHECK(m.over[0].pixels == 2);
    CHECK(m.over[0].percent == Approx(100.0));
    CHECK(m.over[1].pixels == 1);  // only pixel 1 (0.2); pixel 0's worst is 0.1
    CHECK(m.over[2].pixels == 1);  // pixel 1's 0.2 has relative exactly 0.2, not over
    CHECK(m.over[3].pixels == 0);
}

TEST_CASE("metrics: identical images give zero error and infinite PSNR") {
    const cmp::Image a = noise(17, 9, 7);
    const cmp::PixelMetrics m = cmp::pixel_metrics(a, a, everything(a), {});
    CHECK(m.mean_abs == 0.0);
    CHECK(m.rmse == 0.0);
    CHECK(m.max_abs.error == 0.0);
    CHECK(std::isinf(m.psnr));
    CHECK(m.psnr > 0);
}

TEST_CASE("metrics: a constant offset delta gives max = mean = RMSE = delta") {
    for (double delta : {1e-4, 0.0625, 0.5}) {
        INFO("delta " << delta);
        const cmp::Image a = constant(8, 8, 0.25f);
        const cmp::Image b = constant(8, 8, float(0.25 + delta));
        const cmp::PixelMetrics m = cmp::pixel_metrics(a, b, everything(a), {});
        // Margin: 0.25 + delta is rounded to float (spacing 3e-8 near 0.25).
        CHECK(m.max_abs.error == Approx(delta).margin(3e-8));
        CHECK(m.mean_abs == Approx(m.max_abs.error).epsilon(1e-12));
        CHECK(m.rmse == Approx(m.max_abs.error).epsilon(1e-12));
        CHECK(m.mean_signed == Approx(m.max_abs.error).epsilon(1e-12));
    }
}

TEST_CASE("metrics: PSNR uses the stated peak, not the data") {
    const cmp::Image a = constant(4, 4, 0.0f), b = constant(4, 4, 0.1f);
    cmp::MetricOptions o;
    CHECK(cmp::pixel_metrics(a, b, everything(a), o).psnr == Approx(20.0).epsilon(1e-5));
    o.psnr_peak = 10.0;
    CHECK(cmp::pixel_metrics(a, b, everything(a), o).psnr == Approx(40.0).epsilon(1e-5));
}

TEST_CASE("metrics: NaN and Inf are counted per image and kept out of the statistics") {
    cmp::Image a = constant(4, 1, 0.5f), b = constant(4, 1, 0.5f);
    a.pixels[0] = std::numeric_limits<float>::quiet_NaN();
    b.pixels[0] = std::numeric_limits<float>::quiet_NaN();  // NaN in both is still reported
    b.pixels[4] = std::numeric_limits<float>::infinity();
    b.pixels[9] = 0.75f;
    const cmp::PixelMetrics m = cmp::pixel_metrics(a, b, everything(a), {});
    CHECK(m.nonfinite_a == 1);
    CHECK(m.nonfinite_b == 2);
    CHECK(m.nan_a == 1);
    CHECK(m.nan_b == 1);
    CHECK(m.pixels == 2);
    CHECK(m.max_abs.error == Approx(0.25));
    CHECK(m.max_abs.x == 3);
}

TEST_CASE("metrics: only pixels inside the mask count") {
    const cmp::Image a = constant(2, 1, 0.0f);
    const cmp::Image b =
        cmp::make_image(2, 1, {"R", "G", "B"}, {0.5f, 0.5f, 0.5f, 0.1f, 0.1f, 0.1f});
    const cmp::PixelMetrics m = cmp::pixel_metrics(a, b, {0, 1}, {});
    CHECK(m.mask_pixels == 1);
    CHECK(m.max_abs.error == Approx(0.1));
    CHECK(m.mean_abs == Approx(0.1));
}

TEST_CASE("metrics: a mismatch in size or channels is an error, never padding") {
    const cmp::Image a = constant(4, 4, 0.0f), b = constant(4, 5, 0.0f);
    const cmp::Image grey = cmp::make_image(4, 4, {"Y"}, std::vector<float>(16, 0.0f));
    CHECK_THROWS_AS(cmp::compare_images(a, b), shadecheck::Error);
    try {
        cmp::compare_images(a, grey);
        FAIL("no error");
    } catch (const shadecheck::Error& e) {
        CHECK(cmp::exit_code_for(e) == 3);
        CHECK_THAT(e.what(), Catch::Contains("channel mismatch"));
    }
}
