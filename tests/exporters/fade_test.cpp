// The fade mapping in closed form: POV-Ray's colour·2/(1+(d/D)^p) against
// the native f_att, and what the fidelity table says about each case.
#include <catch2/catch.hpp>
#include <cmath>

#include "exporters/povray/fade.h"
#include "renderer/illumination.h"

using namespace shadecheck;
using namespace shadecheck::exporters;
using namespace shadecheck::exporters::povray;

namespace {

scene::Attenuation quadratic(double c1, double c2, double c3) {
    return {scene::AttenuationModel::quadratic, c1, c2, c3};
}

double worst_relative(const FadeMapping& m, const scene::Attenuation& a, double lo, double hi) {
    double worst = 0;
    for (int k = 0; k <= 400; ++k) {
        const double d = lo * std::pow(hi / lo, k / 400.0);
        worst = std::max(worst, std::abs(m.fade.at(d) / renderer::attenuation_factor(a, d) - 1));
    }
    return worst;
}

}  // namespace

TEST_CASE("fade: c1 + c3*d^2 with c1 >= 1 is exact: fade_power 2, fade_distance sqrt(c1/c3)") {
    const auto a = quadratic(1.5, 0, 0.25);
    const FadeMapping m = map_attenuation(a, {0.5, 20}, "lights[0]");
    CHECK(m.entry.status == Fidelity::exact);
    REQUIRE(m.fade.power);
    CHECK(*m.fade.power == 2);
    CHECK(*m.fade.distance == Approx(std::sqrt(1.5 / 0.25)));
    CHECK(m.fade.colour_scale == Approx(1 / 3.0));
    CHECK(worst_relative(m, a, 1e-3, 1e3) < 1e-14);
}

TEST_CASE("fade: c1 + c2*d is exact with fade_power 1, fade_distance c1/c2") {
    const auto a = quadratic(2, 0.5, 0);
    const FadeMapping m = map_attenuation(a, {0, 50}, "lights[0]");
    CHECK(m.entry.status == Fidelity::exact);
    CHECK(*m.fade.power == 1);
    CHECK(*m.fade.distance == Approx(4));
    CHECK(worst_relative(m, a, 1e-3, 1e3) < 1e-14);
}

TEST_CASE("fade: inverse square is c1 -> 0 with a tiny c1, relative error below float colours") {
    const scene::Attenuation a{scene::AttenuationModel::inverse_square, 0, 0, 0};
    const FadeMapping m = map_attenuation(a, {1.2, 9}, "lights[0]");
    CHECK(m.entry.status == Fidelity::exact);
    REQUIRE(m.entry.bound);
    CHECK(m.entry.bound->kind == BoundKind::relative);
    CHECK(m.entry.bound->value <= 1e-9);
    CHECK(*m.fade.distance > kMinFadeDistance);
    CHECK(worst_relative(m, a, 1.2, 9) <= m.entry.bound->value * 1.0001 + 1e-15);
}

TEST_CASE("fade: a light inside an object's bounds has no bound on its inverse square") {
    const scene::Attenuation a{scene::AttenuationModel::inverse_square, 0, 0, 0};
    CHECK(map_attenuation(a, {0, 9}, "lights[0]").entry.status == Fidelity::unsupported);
}

TEST_CASE("fade: the min(.,1) clamp with c1 < 1 is exact only when no surface is within d*") {
    const auto a = quadratic(0.5, 0, 0.5);  // clamp active for d < d* = 1
    SECTION("every surface beyond d*: exact") {
        CHECK(map_attenuation(a, {1.0, 10}, "lights[0]").entry.status == Fidelity::exact);
    }
    SECTION("surfaces within d*: approximate, bounded by how much brighter POV-Ray is there") {
        const FadeMapping m = map_attenuation(a, {0.5, 10}, "lights[0]");
        CHECK(m.entry.status == Fidelity::approximate);
        REQUIRE(m.entry.bound);
        // At d = 0.5: 1/(0.5 + 0.125) = 1.6 against the clamped 1.
        CHECK(m.entry.bound->value == Approx(0.6));
        CHECK(worst_relative(m, a, 0.5, 10) <= m.entry.bound->value + 1e-12);
    }
    SECTION("c1 = 0 and a surface at the light: unsupported") {
        CHECK(map_attenuation(quadratic(0, 0, 1), {0, 10}, "lights[0]").entry.status ==
              Fidelity::unsupported);
    }
}

TEST_CASE("fade: c2 and c3 both non-zero are fitted, and the stated bound holds") {
    const auto a = quadratic(1, 0.5, 0.25);
    const FadeMapping m = map_attenuation(a, {1.2, 3.7}, "lights[0]");
    CHECK(m.entry.status == Fidelity::approximate);
    REQUIRE(m.entry.bound);
    CHECK(m.entry.bound->value < 0.05);
    CHECK(worst_relative(m, a, 1.2, 3.7) <= m.entry.bound->value * 1.01);
}

TEST_CASE("fade: no attenuation and a constant quadratic need no fade") {
    CHECK_FALSE(map_attenuation({}, {1, 2}, "lights[0]").fade.power);
    const FadeMapping m = map_attenuation(quadratic(4, 0, 0), {1, 2}, "lights[0]");
    CHECK_FALSE(m.fade.power);
    CHECK(m.fade.colour_scale == Approx(0.25));
    CHECK(map_attenuation(quadratic(0.5, 0, 0), {1, 2}, "lights[0]").fade.colour_scale == 1);
}
