#pragma once
/// Cube root and power for the per-pixel colour math of FLIP and the display
/// luminance, written as straight-line arithmetic so that GCC vectorises the
/// loops that call them (std::cbrt and std::pow are scalar library calls,
/// and were most of FLIP's time). Both work in double and round once to
/// float, so each result is within 1 ulp of the float nearest the exact value:
/// the bound tests/compare/fast_math_test.cpp checks against std::cbrt and
/// std::pow in double.
#include <bit>
#include <cstdint>

namespace shadecheck::compare {

/// Cube root of a normal float t > 0 (FLIP's lab_f asks only for t > 0.0089).
[[gnu::always_inline]] inline float cbrt_fast(float t) {
    // First guess from the bits: the biased exponent divided by 3 (fdlibm's
    // cbrtf constant), within 4% of the root; two Halley steps
    // y ← y(y³ + 2t)/(2y³ + t) each cube the relative error (4e-2 → 1e-4 → 1e-12).
    const double td = t;
    double y = std::bit_cast<float>(std::bit_cast<std::uint32_t>(t) / 3u + 709958130u);
    auto halley = [td](double r) {
        const double r3 = r * r * r;
        return r * (r3 + 2.0 * td) / (2.0 * r3 + td);
    };
    y = halley(halley(y));
    return float(y);
}

/// log2 of a finite double x > 0 (normal): absolute error below 2e-9.
[[gnu::always_inline]] inline double log2_fast(double x) {
    // x = 2^e·m with m in [1/√2, √2); ln m = 2·atanh(s), s = (m − 1)/(m + 1),
    // |s| ≤ 0.172, summed to s⁹ (the first term left out is below 4e-10).
    const std::uint64_t bits = std::bit_cast<std::uint64_t>(x);
    const std::uint64_t top = bits & 0x000f'ffff'ffff'ffffULL;
    const bool high = top > 0x0006'a09e'667f'3bcdULL;  // mantissa of √2
    const double m =
        std::bit_cast<double>(top | (high ? 0x3fe0'0000'0000'0000ULL : 0x3ff0'0000'0000'0000ULL));
    // The biased exponent k as a double: 2^52 + k has k in its low mantissa bits.
    constexpr double k2p52 = 4503599627370496.0;  // 2^52
    const double e = std::bit_cast<double>((bits >> 52) | std::bit_cast<std::uint64_t>(k2p52)) -
                     k2p52 - (high ? 1022.0 : 1023.0);
    const double s = (m - 1.0) / (m + 1.0), s2 = s * s;
    const double ln_m =
        2.0 * s * (1.0 + s2 * (1.0 / 3 + s2 * (1.0 / 5 + s2 * (1.0 / 7 + s2 * (1.0 / 9)))));
    return e + ln_m * 1.4426950408889634;  // 1 / ln 2
}

/// 2^z for z in [−1000, 1000]: relative error below 1e-11.
[[gnu::always_inline]] inline double exp2_fast(double z) {
    // z = n + f with n the nearest integer (rounded by adding 1.5·2^52, whose
    // low mantissa bits then hold n) and |f| ≤ ½; 2^f = e^g, g = f·ln 2, by
    // its Taylor series to g¹⁰ (|g| ≤ 0.347: the remainder is below 1e-12).
    constexpr double kRound = 6755399441055744.0;  // 1.5 · 2^52
    const double shifted = z + kRound;
    const double n = shifted - kRound;
    const double g = (z - n) * 0.6931471805599453;
    // Horner: e^g = 1 + g(1 + g/2(1 + g/3(... (1 + g/10)))).
    double p = 1.0 + g * (1.0 / 10);
    p = 1.0 + g * p * (1.0 / 9);
    p = 1.0 + g * p * (1.0 / 8);
    p = 1.0 + g * p * (1.0 / 7);
    p = 1.0 + g * p * (1.0 / 6);
    p = 1.0 + g * p * (1.0 / 5);
    p = 1.0 + g * p * (1.0 / 4);
    p = 1.0 + g * p * (1.0 / 3);
    p = 1.0 + g * p * (1.0 / 2);
    p = 1.0 + g * p;
    // 2^n from n + 1023 placed in the exponent field.
    const std::uint64_t scale = (std::bit_cast<std::uint64_t>(shifted) + 1023u) << 52;
    return p * std::bit_cast<double>(scale);
}

/// x^y for finite x ≥ 0 and y with |y·log2 x| < 1000, as std::pow: 0^y = 0
/// for y > 0 and x^0 = 1. Within 1 ulp of the float nearest the exact power.
[[gnu::always_inline]] inline float pow_fast(float x, float y) {
    const double p = exp2_fast(double(y) * log2_fast(x > 0.0f ? double(x) : 1.0));
    return (x > 0.0f) | (y == 0.0f) ? float(p) : 0.0f;  // `|`: no branch, so the loop vectorises
}

}  // namespace shadecheck::compare
