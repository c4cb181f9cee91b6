// Closed-form checks of every term of the illumination equation, first on the
// functions, then at pixels whose geometry is known exactly (a facing plane's
// center pixel, a sphere's center pixel, grazing light, light behind).
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "renderer/illumination.h"
#include "renderer/render.h"
#include "test_scenes.h"

using namespace shadecheck;
using Catch::Matchers::WithinRel;
using scene::AttenuationModel;

namespace {

constexpr int kSize = 33;  // odd: the center pixel's ray is the view axis
constexpr double kRel = 1e-5;

/// A camera at (0,0,5) looking at a facing plane z = 0 (N = +Z).
scene::Scene facing_plane(double ka, double kd, double ks, double m,
                          scene::Highlight h = scene::Highlight::phong, Color Od = Color::Ones(),
                          Color Os = Color::Ones()) {
    scene::Scene s = test::empty_scene(kSize, kSize);
    const int mat = test::add_material(s, ka, kd, ks, m, Od, Os, h);
    test::add_plane(s, Vec3::Zero(), Vec3::UnitZ(), 4, mat);
    return s;
}

Color center(const scene::Scene& s) {
    const renderer::Render r = renderer::render(s);
    return renderer::pixel(r, kSize / 2, kSize / 2);
}

void check_color(const Color& got, const Color& want) {
    for (int c = 0; c < 3; ++c) CHECK_THAT(got[c], WithinRel(want[c], kRel));
}

}  // namespace

TEST_CASE(
    "attenuation: none is 1, inverse_square is 1/d², quadratic is min(1/(c1+c2·d+c3·d²), 1)") {
    const auto l = [](AttenuationModel m, double c1 = 0, double c2 = 0, double c3 = 0) {
        return test::point_light(Vec3::Zero(), Color::Ones(), m, c1, c2, c3);
    };
    CHECK(renderer::attenuation_factor(l(AttenuationModel::none), 7.0) == 1.0);
    CHECK_THAT(renderer::attenuation_factor(l(AttenuationModel::inverse_square), 3.0),
               WithinRel(1.0 / 9.0, 1e-15));
    CHECK_THAT(renderer::attenuation_factor(l(AttenuationModel::quadratic, 1, 0.5, 0.25), 2.0),
               WithinRel(1.0 / 3.0, 1e-15));
    // c1 < 1 near the light: the min(·, 1) clamp holds the factor at 1.
    CHECK(renderer::attenuation_factor(l(AttenuationModel::quadratic, 0.1, 0, 0.1), 0.5) == 1.0);
    CHECK(renderer::attenuation_factor(test::directional_light(-Vec3::UnitY(), Color::Ones()),
                                       1e9) == 1.0);
}

TEST_CASE("specular: no highlight where N·L ≤ 0, even when R·V or N·H would be positive") {
    const Vec3 N = Vec3::UnitZ();
    const Vec3 V = Vec3(0.6, 0, 0.8);
    const Vec3 L_behind = Vec3(-0.6, 0, -0.8);
    CHECK(renderer::specular_factor(scene::Highlight::phong, 3, N, L_behind, V) == 0.0);
    CHECK(renderer::specular_factor(scene::Highlight::blinn, 3, N, Vec3(1, 0, 0), V) == 0.0);
}

TEST_CASE("ambient: a facing plane shows Ia·ka·Od and nothing else") {
    scene::Scene s = facing_plane(0.3, 0.7, 0.2, 5, scene::Highlight::phong, Color(1, 0.5, 0.25));
    s.ambient = Color(0.2, 0.4, 0.8);
    check_color(center(s), Color(0.2 * 0.3, 0.4 * 0.3 * 0.5, 0.8 * 0.3 * 0.25));
}

TEST_CASE("lambert: a facing plane lit head-on at distance d is Ip·kd·Od·f_att(d)") {
    const double d = 2.5, Ip = 7.0, kd = 0.6;
    scene::Scene s = facing_plane(0, kd, 0, 1, scene::Highlight::phong, Color(1, 0.5, 0.2));
    const Color Od(1, 0.5, 0.2);
    SECTION("no attenuation") {
        s.lights.push_back(test::point_light(Vec3(0, 0, d), Color::Constant(Ip)));
        check_color(center(s), Ip * kd * Od);
    }
    SECTION("inverse square: 1/d²") {
        s.lights.push_back(test::point_light(Vec3(0, 0, d), Color::Constant(Ip),
                                             AttenuationModel::inverse_square));
        check_color(center(s), Ip * kd * Od / (d * d));
    }
    SECTION("quadratic: 1/(c1 + c2·d + c3·d²)") {
        s.lights.push_back(test::point_light(Vec3(0, 0, d), Color::Constant(Ip),
                                             AttenuationModel::quadratic, 1.0, 0.3, 0.2));
        check_color(center(s), Ip * kd * Od / (1.0 + 0.3 * d + 0.2 * d * d));
    }
    SECTION("quadratic with c1 < 1 close to the light is clamped at 1") {
        s.lights.push_back(test::point_light(Vec3(0, 0, 0.5), Color::Constant(Ip),
                                             AttenuationModel::quadratic, 0.1, 0.0, 0.2));
        check_color(center(s), Ip * kd * Od);
    }
}

TEST_CASE("lambert: a directional light at angle θ gives Ip·kd·cosθ, at grazing too") {
    for (double theta_deg : {0.0, 30.0, 60.0, 89.9}) {
        INFO("theta " << theta_deg);
        const double th = theta_deg * std::numbers::pi / 180;
        scene::Scene s = facing_plane(0, 0.8, 0, 1);
        // The light travels towards the plane: direction = −L.
        s.lights.push_back(
            test::directional_light(-Vec3(std::sin(th), 0, std::cos(th)), Color(1, 2, 3)));
        check_color(center(s), Color(1, 2, 3) * 0.8 * std::cos(th));
    }
}

TEST_CASE("lambert: a light behind the surface adds nothing (N·L < 0), highlight included") {
    scene::Scene s = facing_plane(0.5, 0.8, 0.9, 2);
    s.ambient = Color::Constant(0.1);
    s.lights.push_back(test::directional_light(Vec3(0.1, 0, 1), Color::Constant(5)));
    check_color(center(s), Color::Constant(0.05));
}

TEST_CASE("phong: with V = N and the light at θ, R·V = cosθ and the highlight is ks·Os·cos^m θ") {
    for (double m : {1.0, 3.0, 11.0, 0.5}) {
        for (double theta_deg : {10.0, 35.0, 70.0}) {
            INFO("m " << m << " theta " << theta_deg);
            const double th = theta_deg * std::numbers::pi / 180;
            scene::Scene s = facing_plane(0, 0.3, 0.7, m, scene::Highlight::phong, Color::Ones(),
                                          Color(1, 0.5, 0.25));
            s.lights.push_back(
                test::directional_light(-Vec3(std::sin(th), 0, std::cos(th)), Color::Constant(2)));
            const double c = std::cos(th);
            check_color(center(s), 2 * (0.3 * c + 0.7 * Color(1, 0.5, 0.25) * std::pow(c, m)));
        }
    }
}

TEST_CASE("blinn: with V = N and the light at θ, N·H = cos(θ/2)") {
    for (double m : {1.0, 3.0, 11.0, 50.0}) {
        const double th = 40 * std::numbers::pi / 180;
        INFO("m " << m);
        scene::Scene s = facing_plane(0, 0.3, 0.7, m, scene::Highlight::blinn);
        s.lights.push_back(
            test::directional_light(-Vec3(std::sin(th), 0, std::cos(th)), Color::Ones()));
        check_color(center(s),
                    Color::Constant(0.3 * std::cos(th) + 0.7 * std::pow(std::cos(th / 2), m)));
    }
}

TEST_CASE(
    "sphere: the center pixel sees N = V = L and I = Ia·ka·Od + Ip·(kd·Od + ks·Os)/(D − r)²") {
    scene::Scene s = test::empty_scene(kSize, kSize);
    const int mat = test::add_material(s, 0.2, 0.6, 0.4, 11, Color(1, 0.2, 0.1));
    test::add_sphere(s, Vec3::Zero(), 1.25, mat);
    s.ambient = Color::Constant(0.5);
    s.lights.push_back(
        test::point_light(Vec3(0, 0, 5), Color::Constant(30), AttenuationModel::inverse_square));
    const double d = 5 - 1.25;
    check_color(center(s),
                0.5 * 0.2 * Color(1, 0.2, 0.1) + 30 * (0.6 * Color(1, 0.2, 0.1) + 0.4) / (d * d));
}

TEST_CASE("several lights add: two coloured lights give the sum of their terms") {
    scene::Scene s = facing_plane(0, 0.5, 0, 1);
    s.lights.push_back(test::directional_light(-Vec3::UnitZ(), Color(1, 0, 0)));
    s.lights.push_back(
        test::point_light(Vec3(0, 0, 2), Color(0, 4, 0), AttenuationModel::inverse_square));
    check_color(center(s), Color(0.5, 0.5, 0));
}

TEST_CASE("depth cue: s is s_near before near, s_far after far, linear between") {
    scene::Scene s = facing_plane(1, 0, 0, 1);  // I = Ia at every pixel
    s.ambient = Color::Constant(0.8);
    const double z = 5;  // the plane's view depth at the center pixel
    const Color dc(0.1, 0.2, 0.3);
    struct Case {
        double near, far, s_expected;
    };
    for (const Case& k :
         {Case{2, 10, 1.0 + (z - 2) / 8 * (0.2 - 1.0)}, Case{6, 10, 1.0}, Case{1, 4, 0.2}}) {
        INFO("near " << k.near << " far " << k.far);
        s.depth_cue = scene::DepthCue{k.near, k.far, 1.0, 0.2, dc};
        CHECK_THAT(renderer::depth_cue_factor(*s.depth_cue, z), WithinRel(k.s_expected, 1e-15));
        check_color(center(s), k.s_expected * 0.8 + (1 - k.s_expected) * dc);
    }
}
