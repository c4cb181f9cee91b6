// `auto` picks the cheapest shading whose error stays within tolerance, and says why.
#include <catch2/catch.hpp>

#include "renderer/render.h"
#include "renderer/shading_choice.h"
#include "test_scenes.h"

using namespace shadecheck;

namespace {

renderer::Render render_with(const scene::Scene& s, scene::Shading shading) {
    renderer::RenderOptions o;
    o.shading = shading;
    return renderer::render(s, o);
}

double max_difference(const renderer::Render& a, const renderer::Render& b) {
    double d = 0;
    for (std::size_t k = 0; k < a.rgb.size(); ++k)
        d = std::max(d, double(std::abs(a.rgb[k] - b.rgb[k])));
    return d;
}

}  // namespace

TEST_CASE(
    "auto: a faceted mesh under directional lights seen orthographically is flat, and exact") {
    scene::Scene s = test::empty_scene(64, 64);
    s.camera.type = scene::CameraType::orthographic;
    s.camera.position = Vec3(3, 4, 5);
    s.camera.height = 3;
    const int mat = test::add_material(s, 0.2, 0.6, 0.5, 10);
    s.lights.push_back(test::directional_light(Vec3(-1, -2, -1), Color::Ones()));
    test::add_mesh(s, scene::box_mesh({Vec3(-1, -1, -1), Vec3(1, 1, 1)}),
                   mat);  // a mesh, not a box
    const renderer::Render r = render_with(s, scene::Shading::automatic);
    REQUIRE(r.choices.size() == 1);
    CHECK(r.choices[0].used == scene::Shading::flat);
    CHECK_THAT(r.choices[0].reason, Catch::Contains("exact"));
    CHECK(max_difference(r, render_with(s, scene::Shading::phong)) < 1e-6);
}

TEST_CASE("auto: the same mesh under a point light is not flat (the light is not at infinity)") {
    scene::Scene s = test::empty_scene(32, 32);
    s.camera.type = scene::CameraType::orthographic;
    const int mat = test::add_material(s, 0.2, 0.6, 0.0, 10);
    s.lights.push_back(
        test::point_light(Vec3(0, 0, 3), Color::Ones(), scene::AttenuationModel::inverse_square));
    test::add_mesh(s, scene::box_mesh({Vec3(-1, -1, -1), Vec3(1, 1, 1)}), mat);
    CHECK(render_with(s, scene::Shading::automatic).choices[0].used != scene::Shading::flat);
}

/// A gently curved height field z = k·(x² + y²) over [−1, 1]², n × n quads, analytic normals.
scene::TriangleMesh bowl(int n, double k) {
    scene::TriangleMesh m;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            const double x = -1 + 2.0 * i / n, y = -1 + 2.0 * j / n;
            m.positions.emplace_back(x, y, k * (x * x + y * y));
            m.normals.push_back(Vec3(-2 * k * x, -2 * k * y, 1).normalized());
        }
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const auto v = [&](int di, int dj) {
                return std::uint32_t((j + dj) * (n + 1) + i + di);
            };
            m.triangles.push_back({v(0, 0), v(1, 0), v(1, 1)});
            m.triangles.push_back({v(0, 0), v(1, 1), v(0, 1)});
        }
    return m;
}

TEST_CASE(
    "auto: slowly varying diffuse light on a fine smooth mesh is Gouraud, within tolerance of "
    "Phong") {
    scene::Scene s = test::empty_scene(96, 96);
    const int mat = test::add_material(s, 0.2, 0.7, 0.0, 1);
    s.lights.push_back(test::directional_light(Vec3(-0.3, -0.2, -1), Color::Constant(0.8)));
    test::add_mesh(s, bowl(48, 0.15), mat);
    const renderer::Render r = render_with(s, scene::Shading::automatic);
    INFO(r.choices[0].reason);
    CHECK(r.choices[0].used == scene::Shading::gouraud);
    CHECK(max_difference(r, render_with(s, scene::Shading::phong)) <=
          renderer::kAutoGouraudTolerance);
}

TEST_CASE("auto: a terminator crossing a sphere's triangles keeps it Phong (Gouraud's O(h) kink)") {
    scene::Scene s = test::empty_scene(64, 64);
    const int mat = test::add_material(s, 0.2, 0.7, 0.0, 1);
    s.lights.push_back(test::directional_light(Vec3(-1, -1, -1), Color::Constant(0.8)));
    const scene::TessellatedSphere ts{Vec3::Zero(), 1, 256, 128};
    test::add_mesh(s, scene::uv_sphere_mesh(ts), mat, ts);
    CHECK(render_with(s, scene::Shading::automatic).choices[0].used == scene::Shading::phong);
}

TEST_CASE(
    "auto: a sharp highlight on a coarse sphere needs Phong, and the reason names Gouraud's "
    "error") {
    scene::Scene s = test::empty_scene(64, 64);
    const int mat = test::add_material(s, 0.2, 0.6, 0.5, 100);
    s.lights.push_back(test::directional_light(Vec3(-1, -1, -2), Color::Ones()));
    const scene::TessellatedSphere ts{Vec3::Zero(), 1, 16, 8};
    test::add_mesh(s, scene::uv_sphere_mesh(ts), mat, ts);
    const renderer::Render r = render_with(s, scene::Shading::automatic);
    CHECK(r.choices[0].used == scene::Shading::phong);
    CHECK_THAT(r.choices[0].reason, Catch::Contains("gouraud would be off by"));
}
