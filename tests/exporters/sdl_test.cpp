// SDL text: numbers round-trip, matrices in POV-Ray's row-vector layout,
// comments that no string can escape.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <random>

#include "exporters/povray/sdl.h"
#include "scene/error.h"
#include "scene/transform.h"

using namespace shadecheck;
using namespace shadecheck::exporters::povray;

TEST_CASE("sdl: every number is written so that it reads back as the same double") {
    const std::uint32_t seed = 20240611;
    INFO("seed " << seed);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
    std::uniform_int_distribution<int> exponent(-30, 30);
    for (int k = 0; k < 20000; ++k) {
        const double v = std::ldexp(mantissa(rng), exponent(rng));
        const std::string s = num(v);
        INFO(s);
        REQUIRE(std::strtod(s.c_str(), nullptr) == v);
    }
    CHECK(num(0.1) == "0.1");  // shortest, not %.17g noise
    CHECK(num(-0.0) == "0");
    CHECK(num(1e-10) == "1e-10");
}

TEST_CASE("sdl: NaN and infinity cannot be written") {
    CHECK_THROWS_AS(num(std::nan("")), Error);
    CHECK_THROWS_AS(num(INFINITY), Error);
}

TEST_CASE("sdl: matrix lists the images of X, Y, Z, then the translation (P' = P*M)") {
    const Affine a = scene::make_world_from_object({1, 2, 3}, {0, 0, 90}, {4, 5, 6});
    // X scaled by 1 then turned 90° about Z: (0, 1, 0); Y scaled by 2: (−2, 0, 0); Z: (0, 0, 3).
    const std::string m = matrix(a);
    CHECK_THAT(m, Catch::StartsWith("matrix <"));
    std::vector<double> v;
    const char* p = m.c_str() + 8;
    for (int k = 0; k < 12; ++k) {
        char* end = nullptr;
        v.push_back(std::strtod(p, &end));
        p = end + 1;
    }
    const std::vector<double> expect = {0, 1, 0, -2, 0, 0, 0, 0, 3, 4, 5, 6};
    for (int k = 0; k < 12; ++k)
        CHECK(v[std::size_t(k)] == Approx(expect[std::size_t(k)]).margin(1e-15));
}

TEST_CASE("sdl: comment text keeps no newline, quote, directive, brace or comment marker") {
    const std::string hostile =
        "a\"b\n#declare X = 1; #fopen F \"/etc/passwd\" read } /* */ //\r\x01\x7f\xc3\xa9";
    const std::string c = comment_text(hostile, 200);
    for (char bad : std::string("\"\n\r#{}/*;\x01\x7f")) CHECK(c.find(bad) == std::string::npos);
    for (unsigned char ch : c) CHECK(ch < 0x7f);
    CHECK(c.find("declare") != std::string::npos);  // still legible, just inert
    CHECK(comment_text(std::string(300, 'x'), 40).size() == 40);
    CHECK_THAT(comment_text(std::string(300, 'x'), 40), Catch::EndsWith("..."));
    CHECK(comment_text("phong-m1.json") == "phong-m1.json");
}

TEST_CASE("sdl: generated identifiers are SC_ names of [A-Za-z0-9_]") {
    CHECK(is_generated_identifier("SC_Material_3"));
    CHECK_FALSE(is_generated_identifier("SC_"));
    CHECK_FALSE(is_generated_identifier("red_plastic"));
    CHECK_FALSE(is_generated_identifier("SC_a}b"));
}
