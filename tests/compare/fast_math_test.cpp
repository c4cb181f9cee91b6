// The vectorisable cube root and power FLIP uses, against std::cbrt and
// std::pow in double: the 1-ulp bound fast_math.h states.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "compare/fast_math.h"

namespace cmp = shadecheck::compare;

namespace {

/// |got − exact| in units of the float spacing at the float nearest `exact`.
double ulps(float got, double exact) {
    const float nearest = float(exact);
    const double spacing =
        double(std::nextafter(nearest, std::numeric_limits<float>::infinity())) - nearest;
    return std::abs(double(got) - exact) / spacing;
}

}  // namespace

TEST_CASE("fast math: cbrt_fast is within 1 ulp of the cube root for every float lab_f uses") {
    // Every float in [0.008, 1.2]: lab_f takes the root above (6/29)³ = 0.00886,
    // of X/Xn, Y/Yn, Z/Zn of RGB clamped to [0,1] (at most 1 up to rounding).
    double worst = 0.0;
    float where = 0.0f;
    for (float t = 0.008f; t <= 1.2f; t = std::nextafter(t, 2.0f)) {
        const double u = ulps(cmp::cbrt_fast(t), std::cbrt(double(t)));
        if (u > worst) worst = u, where = t;
    }
    INFO("worst " << worst << " ulp at " << where);
    CHECK(worst <= 1.0);
}

TEST_CASE("fast math: cbrt_fast is within 1 ulp over the normal floats from 1e-30 to 1e30") {
    double worst = 0.0;
    for (float t = 1e-30f; t < 1e30f; t = std::nextafter(t, 2e30f) * 1.0001f)
        worst = std::max(worst, ulps(cmp::cbrt_fast(t), std::cbrt(double(t))));
    INFO("worst " << worst << " ulp");
    CHECK(worst <= 1.0);
}

TEST_CASE("fast math: pow_fast is within 1 ulp of x^y for FLIP's bases and exponents") {
    // FLIP raises HyAB distances (0 to about 200) to 0.7, colour errors in
    // [0,1] to 1 − sqrt(Δf/√2) in [0,1], and the display luminance to 1/2.4.
    const unsigned seed = 5;
    INFO("seed " << seed);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> hyab(0.0f, 200.0f), unit(0.0f, 1.0f);
    std::uniform_int_distribution<int> octave(0, 120);
    double worst = 0.0;
    float wx = 0, wy = 0;
    for (int i = 0; i < 2'000'000; ++i) {
        const float x = i % 2 ? hyab(rng) : std::ldexp(unit(rng), -octave(rng));
        const float y = i % 3 == 0 ? 0.7f : i % 3 == 1 ? 1.0f / 2.4f : unit(rng);
        const double u = ulps(cmp::pow_fast(x, y), std::pow(double(x), double(y)));
        if (u > worst) worst = u, wx = x, wy = y;
    }
    INFO("worst " << worst << " ulp at " << wx << "^" << wy);
    CHECK(worst <= 1.0);
}

TEST_CASE("fast math: pow_fast keeps std::pow's special values 0^y = 0, x^0 = 1, 1^y = 1") {
    CHECK(cmp::pow_fast(0.0f, 0.5f) == 0.0f);
    CHECK(cmp::pow_fast(0.0f, 1.0f) == 0.0f);
    CHECK(cmp::pow_fast(0.0f, 0.0f) == 1.0f);
    CHECK(cmp::pow_fast(0.37f, 0.0f) == 1.0f);
    CHECK(cmp::pow_fast(1.0f, 0.3f) == 1.0f);
    CHECK(cmp::pow_fast(2.0f, 1.0f) == 2.0f);
    CHECK(cmp::pow_fast(8.0f, 1.0f / 3.0f) == Approx(2.0).epsilon(1e-7));
}

TEST_CASE("fast math: log2_fast within 2e-9 and exp2_fast within 1e-11 relative, as stated") {
    const unsigned seed = 8;
    INFO("seed " << seed);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> mantissa(1.0, 2.0), z(-1000.0, 1000.0);
    std::uniform_int_distribution<int> octave(-140, 140);
    double log_worst = 0.0, exp_worst = 0.0;
    for (int i = 0; i < 1'000'000; ++i) {
        const double x = std::ldexp(mantissa(rng), octave(rng)), zi = z(rng);
        log_worst = std::max(log_worst, std::abs(cmp::log2_fast(x) - std::log2(x)));
        exp_worst = std::max(exp_worst, std::abs(cmp::exp2_fast(zi) / std::exp2(zi) - 1.0));
    }
    INFO("log2 " << log_worst << ", exp2 " << exp_worst);
    CHECK(log_worst < 2e-9);
    CHECK(exp_worst < 1e-11);
}
