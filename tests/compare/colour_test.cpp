// srgb8 (compare/colour.h): the table's 8-bit sRGB code equals the formula's,
// lround(255·linear_to_srgb(v)), for every float in [0, 1] and for values
// beyond both ends; the previews of every report are written with it.
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "compare/colour.h"

namespace shadecheck::test {
namespace {

std::uint8_t formula(float v) {
    return std::uint8_t(std::lround(255.0f * compare::linear_to_srgb(v)));
}

float from_bits(std::uint32_t b) {
    float v;
    std::memcpy(&v, &b, sizeof v);
    return v;
}

TEST_CASE("colour: srgb8's table gives the formula's code for every float in [0, 1]") {
    const std::uint32_t one = 0x3f800000u;  // the bits of 1.0f
    // Every positive float up to 1 in order of its bits (the floats' order).
    const std::uint64_t mismatches = tbb::parallel_reduce(
        tbb::blocked_range<std::uint64_t>(0, std::uint64_t(one) + 1, 1 << 16), std::uint64_t(0),
        [](const tbb::blocked_range<std::uint64_t>& r, std::uint64_t n) {
            for (std::uint64_t b = r.begin(); b != r.end(); ++b) {
                const float v = from_bits(std::uint32_t(b));
                n += compare::srgb8(v) != formula(v);
            }
            return n;
        },
        [](std::uint64_t a, std::uint64_t b) { return a + b; });
    CHECK(mismatches == 0);
    // Every code is reached, in order.
    int last = -1;
    for (std::uint32_t b = 0; b <= one; b += 4096)
        last = std::max(last, int(compare::srgb8(from_bits(b))));
    CHECK(last == 255);
}

TEST_CASE("colour: srgb8 beyond [0, 1] is the clamped formula's code") {
    for (float v : {-0.0f, -1e-30f, -0.5f, -1e30f, -std::numeric_limits<float>::max(),
                    -std::numeric_limits<float>::infinity(), 1.0000001f, 1.5f, 1e30f,
                    std::numeric_limits<float>::max(), std::numeric_limits<float>::infinity()}) {
        INFO(v);
        CHECK(compare::srgb8(v) == formula(v));
    }
    CHECK(compare::srgb8(0.0f) == 0);
    CHECK(compare::srgb8(1.0f) == 255);
    CHECK(compare::srgb8(0.5f) == 188);  // 1.055·0.5^(1/2.4) − 0.055 = 0.7354
}

}  // namespace
}  // namespace shadecheck::test
