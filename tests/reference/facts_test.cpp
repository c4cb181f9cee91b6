// The POV-Ray facts the exporter rests on (docs/povray.md, "The mapping, fact by fact"),
// each pinned by a real render against a closed form.
#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "renderer/camera.h"
#include "tests/reference/povray_support.h"

using namespace shadecheck;
using exporters::Fidelity;

namespace {

constexpr double kTol = 2e-5;  ///< on top of the stated output precision

scene::Scene make_scene(const std::string& json) {
    return scene::parse_scene(json, "fact.json", SHADECHECK_TEST_DATA);
}

std::string vec3(const Vec3& v) {
    return fmt::format("[{}, {}, {}]", v.x(), v.y(), v.z());
}

/// An orthographic camera on +Z looking at the origin, `h` world units high.
std::string ortho_camera(double h) {
    return fmt::format(R"("camera": {{"type": "orthographic", "position": [0, 0, 5],
        "look_at": [0, 0, 0], "up": [0, 1, 0], "height": {}}})",
                       h);
}

Color pov_pixel(const reference::PovrayResult& r, int i, int j) {
    return {r.image.at(i, j, 0), r.image.at(i, j, 1), r.image.at(i, j, 2)};
}

}  // namespace

TEST_CASE(
    "povray fact: rays pass through pixel centres, angle is horizontal, nothing is mirrored") {
    // Tiny spheres on the native rays through three pixel centres of a 24x16
    // perspective image, each 0.2 px in radius: off-centre sampling, a
    // vertical angle or a mirrored image would light other pixels.
    scene::Camera cam;
    cam.position = {0, 0, 5};
    cam.fov_y_deg = 30;
    const renderer::CameraModel model(cam, 24, 16);
    struct Dot {
        int i, j;
        Color c;
    };
    const std::vector<Dot> dots = {{3, 2, {1, 0, 0}}, {20, 5, {0, 1, 0}}, {11, 13, {0, 0, 1}}};
    const double radius = 5 * 2 * std::tan(15 * std::numbers::pi / 180) / 16 * 0.2;
    std::string materials, objects;
    for (std::size_t k = 0; k < dots.size(); ++k) {
        const renderer::Ray ray = model.ray(dots[k].i + 0.5, dots[k].j + 0.5);
        materials +=
            fmt::format(R"({}"m{}": {{"ka": 1, "kd": 0, "ks": 0, "m": 1, "diffuse_color": {}}})",
                        k ? "," : "", k, vec3(dots[k].c.matrix()));
        objects +=
            fmt::format(R"({}{{"shape": "sphere", "center": {}, "radius": {}, "material": "m{}"}})",
                        k ? "," : "", vec3(ray.o + 5 * ray.d), radius, k);
    }
    const scene::Scene s =
        make_scene(fmt::format(R"({{"format": "shadecheck-scene/1", "name": "centres",
        "image": {{"width": 24, "height": 16}},
        "camera": {{"type": "perspective", "position": [0, 0, 5], "look_at": [0, 0, 0],
                    "up": [0, 1, 0], "fov_y_deg": 30}},
        "ambient": [1, 1, 1], "materials": {{{}}}, "objects": [{}]}})",
                               materials, objects));
    const reference::PovrayResult r = test::render_pov(s);
    for (int j = 0; j < 16; ++j)
        for (int i = 0; i < 24; ++i) {
            Color expect = Color::Zero();
            for (const Dot& d : dots)
                if (d.i == i && d.j == j) expect = d.c;
            INFO("pixel (" << i << ", " << j << ")");
            CHECK((pov_pixel(r, i, j) - expect).abs().maxCoeff() < 1e-4);
        }
}

TEST_CASE("povray fact: orthographic pixel centres decide coverage at sub-pixel edges") {
    // 16x16 pixels over 16x16 world units: pixel i has its centre at x = i − 7.5.
    // Square A: left edge x = −2.55, top y = 6.55 (covers the centres of column 5
    // and row 1); square B: left −2.45, top −1.55 (misses them by 0.05 px).
    const scene::Scene s =
        make_scene(fmt::format(R"({{"format": "shadecheck-scene/1", "name": "edges",
        "image": {{"width": 16, "height": 16}}, {},
        "ambient": [1, 1, 1], "materials": {{"white": {{"ka": 1, "kd": 0, "ks": 0, "m": 1}}}},
        "objects": [
          {{"shape": "plane", "point": [-0.55, 4.55, 0], "normal": [0, 0, 1], "size": 4, "material": "white"}},
          {{"shape": "plane", "point": [-0.45, -3.55, 0], "normal": [0, 0, 1], "size": 4, "material": "white"}}]}})",
                               ortho_camera(16)));
    const reference::PovrayResult r = test::render_pov(s);
    const auto lit = [&](int i, int j) { return r.image.at(i, j, 0) > 0.5f; };
    CHECK(lit(5, 2));
    CHECK_FALSE(lit(4, 2));
    CHECK(lit(6, 1));
    CHECK_FALSE(lit(6, 0));
    CHECK(lit(6, 11));
    CHECK_FALSE(lit(5, 11));
    CHECK(lit(7, 10));
    CHECK_FALSE(lit(7, 9));
    // The native renderer agrees pixel for pixel.
    const renderer::Render n = test::render_native(s);
    for (int j = 0; j < 16; ++j)
        for (int i = 0; i < 16; ++i) CHECK(lit(i, j) == (renderer::pixel(n, i, j)[0] > 0.5));
}

namespace {

/// A white plane z = 0 filling an orthographic view, lit by one point light
/// at (0.3, −0.2, 1.5): I = kd·Ip·(N·L)·f_att(d) in closed form per pixel.
void check_plane_fade(const std::string& attenuation, const std::function<double(double)>& f_att) {
    const Vec3 light(0.3, -0.2, 1.5);
    const double kd = 0.8, Ip = 2;
    const scene::Scene s =
        make_scene(fmt::format(R"({{"format": "shadecheck-scene/1", "name": "fade",
        "image": {{"width": 32, "height": 32}}, {},
        "lights": [{{"type": "point", "position": {}, "intensity": [{}, {}, {}], "shadows": false,
                     "attenuation": {}}}],
        "materials": {{"wall": {{"ka": 0, "kd": {}, "ks": 0, "m": 1}}}},
        "objects": [{{"shape": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "size": 8, "material": "wall"}}]}})",
                               ortho_camera(4), vec3(light), Ip, Ip, Ip, attenuation, kd));
    const exporters::povray::Export e = exporters::povray::export_scene(s);
    CHECK(e.fidelity.overall() == Fidelity::exact);
    test::require_povray();
    const reference::PovrayResult r = reference::render_povray(e, test::test_options());
    double worst = 0;
    for (int j = 0; j < 32; ++j)
        for (int i = 0; i < 32; ++i) {
            const Vec3 P((i + 0.5) / 8 - 2, 2 - (j + 0.5) / 8, 0);
            const double d = (light - P).norm();
            const double expect = kd * Ip * (light.z() / d) * f_att(d);
            worst = std::max(worst, std::abs(r.image.at(i, j, 1) - expect));
        }
    INFO("max |POV-Ray - closed form| = " << worst << ", precision " << r.precision_bound);
    CHECK(worst <= kTol + r.precision_bound);
}

}  // namespace

TEST_CASE(
    "povray fact: fade_power 2, fade_distance sqrt(c1/c3), colour/(2 c1) is 1/(c1 + c3 d^2)") {
    check_plane_fade(R"({"model": "quadratic", "c1": 1, "c2": 0, "c3": 0.5})",
                     [](double d) { return 1 / (1 + 0.5 * d * d); });
}

TEST_CASE("povray fact: fade_power 1 gives 1/(c1 + c2 d), clamp inactive beyond d*") {
    check_plane_fade(R"({"model": "quadratic", "c1": 0.5, "c2": 0.8, "c3": 0})",
                     [](double d) { return std::min(1 / (0.5 + 0.8 * d), 1.0); });
}

TEST_CASE("povray fact: inverse square through a tiny c1 matches 1/d^2") {
    check_plane_fade(R"({"model": "inverse_square"})", [](double d) { return 1 / (d * d); });
}

TEST_CASE("povray fact: phong_size m is (R.V)^m and roughness 1/m is (N.H)^m") {
    // Two unit spheres under a directional light, orthographic view from +Z:
    // left Phong m = 7.5, right Blinn m = 40; the closed form at every pixel
    // centre well inside either sphere.
    const Vec3 L = Vec3(1, 0.6, 1).normalized(), V(0, 0, 1);
    const double Ia = 0.3, ka = 0.1, kd = 0.5, ks = 0.6;
    const Color Od(0.8, 0.3, 0.2);
    const scene::Scene s =
        make_scene(fmt::format(R"({{"format": "shadecheck-scene/1", "name": "exponents",
        "image": {{"width": 96, "height": 48}}, {}, "ambient": [{}, {}, {}],
        "lights": [{{"type": "directional", "direction": [-1, -0.6, -1], "intensity": [1, 1, 1], "shadows": false}}],
        "materials": {{
          "p": {{"ka": {}, "kd": {}, "ks": {}, "m": 7.5, "diffuse_color": [0.8, 0.3, 0.2], "highlight": "phong"}},
          "b": {{"ka": {}, "kd": {}, "ks": {}, "m": 40, "diffuse_color": [0.8, 0.3, 0.2], "highlight": "blinn"}}}},
        "objects": [{{"shape": "sphere", "center": [-1.2, 0, 0], "radius": 1, "material": "p"}},
                    {{"shape": "sphere", "center": [1.2, 0, 0], "radius": 1, "material": "b"}}]}})",
                               ortho_camera(2.4), Ia, Ia, Ia, ka, kd, ks, ka, kd, ks));
    const reference::PovrayResult r = test::render_pov(s);
    const auto closed = [&](const Vec3& N, bool phong, double m) -> Color {
        const double n_dot_l = N.dot(L);
        double spec = 0;
        if (n_dot_l > 0) {
            const double c = phong ? (2 * n_dot_l * N - L).dot(V) : N.dot((L + V).normalized());
            spec = c > 0 ? std::pow(c, m) : 0;
        }
        return Ia * ka * Od + kd * Od * std::max(n_dot_l, 0.0) + ks * spec;
    };
    double worst = 0, wrong_exponent = 0;
    int pixels = 0;
    for (int j = 0; j < 48; ++j)
        for (int i = 0; i < 96; ++i) {
            const double x = (i + 0.5) * 0.05 - 2.4, y = 1.2 - (j + 0.5) * 0.05;
            const bool phong = x < 0;
            const double dx = x - (phong ? -1.2 : 1.2);
            if (dx * dx + y * y > 0.81) continue;  // away from the silhouette
            const Vec3 N(dx, y, std::sqrt(1 - dx * dx - y * y));
            const double m = phong ? 7.5 : 40;
            const Color expect = closed(N, phong, m);
            worst = std::max(worst, (pov_pixel(r, i, j) - expect).abs().maxCoeff());
            wrong_exponent =
                std::max(wrong_exponent, (closed(N, phong, 1.1 * m) - expect).abs().maxCoeff());
            ++pixels;
        }
    INFO("pixels " << pixels << ", max |POV-Ray - closed form| " << worst);
    CHECK(pixels > 1000);
    CHECK(worst <= kTol + r.precision_bound);
    CHECK(wrong_exponent > 100 * (kTol + r.precision_bound));  // the check can tell m from 1.1 m
}
