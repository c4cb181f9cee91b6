// Bad geometry and extreme configurations: no NaN in any output, no crash, a
// warning where the input was repaired; shadow rays robust at any scale.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "renderer/render.h"
#include "scene/error.h"
#include "test_scenes.h"

using namespace shadecheck;

namespace {

void require_finite(const renderer::Render& r) {
    for (float v : r.rgb) REQUIRE(std::isfinite(v));
    for (float v : r.depth) REQUIRE(std::isfinite(v));
    for (float v : r.normal) REQUIRE(std::isfinite(v));
}

std::vector<renderer::Render> render_all_ways(const scene::Scene& s) {
    std::vector<renderer::Render> out;
    for (auto method : {scene::Method::raster, scene::Method::raytrace})
        for (auto shading : {scene::Shading::flat, scene::Shading::gouraud, scene::Shading::phong,
                             scene::Shading::automatic}) {
            renderer::RenderOptions o;
            o.method = method, o.shading = shading, o.shadows = scene::ShadowMode::ray;
            out.push_back(renderer::render(s, o));
        }
    return out;
}

bool warned(const renderer::Render& r, const std::string& text) {
    for (const auto& w : r.warnings)
        if (w.find(text) != std::string::npos) return true;
    return false;
}

}  // namespace

TEST_CASE(
    "robustness: degenerate, zero-area and non-finite triangles and normals give no NaN, and "
    "warn") {
    scene::Scene s = test::empty_scene(48, 48);
    const int mat = test::add_material(s, 0.2, 0.6, 0.5, 10);
    auto light = test::point_light(Vec3(2, 3, 4), Color::Ones());
    light.shadows = true;
    s.lights = {light};
    const double nan = std::numeric_limits<double>::quiet_NaN();
    scene::TriangleMesh m;
    m.positions = {Vec3(-1, -1, 0),  Vec3(1, -1, 0),  Vec3(0, 1, 0),    // a good triangle
                   Vec3(0, 0, 0.5),  Vec3(0, 0, 0.5), Vec3(1, 1, 0.5),  // two coincident vertices
                   Vec3(-1, 0, 0.2), Vec3(0, 0, 0.2), Vec3(1, 0, 0.2),  // collinear
                   Vec3(nan, 0, 0),  Vec3(0, 1, 1),   Vec3(1, 0, 1)};   // non-finite
    m.normals = {Vec3::Zero(),  Vec3(0, 0, 1), Vec3(nan, 0, 1), Vec3(0, 0, 1),
                 Vec3(0, 0, 1), Vec3(0, 0, 1), Vec3(0, 0, 1),   Vec3(0, 0, 1),
                 Vec3(0, 0, 1), Vec3(0, 0, 1), Vec3(0, 0, 1),   Vec3(0, 0, 1)};
    m.triangles = {{0, 1, 2}, {3, 4, 5}, {6, 7, 8}, {9, 10, 11}};
    test::add_mesh(s, m, mat);
    for (const renderer::Render& r : render_all_ways(s)) {
        require_finite(r);
        CHECK(warned(r, "zero or non-finite vertex normals replaced"));
        CHECK(warned(r, "non-finite vertices are not drawn"));
        CHECK(warned(r, "zero-area triangles"));
        CHECK(r.object_id[std::size_t(24 * 48 + 24)] == 1.0f);  // the good triangle is drawn
    }
}

TEST_CASE("robustness: a camera inside a sphere and inside a box sees walls everywhere, no NaN") {
    for (bool sphere : {true, false}) {
        scene::Scene s = test::empty_scene(32, 32);
        s.camera.position = Vec3(0.1, -0.2, 0.3);
        s.camera.look_at = Vec3(0.5, 0, -1);
        s.camera.fov_y_deg = 120;
        const int mat = test::add_material(s, 0.2, 0.6, 0.5, 10);
        if (sphere)
            test::add_sphere(s, Vec3::Zero(), 2, mat);
        else
            test::add_box(s, Vec3::Constant(-2), Vec3::Constant(2), mat);
        auto inside = test::point_light(Vec3(0, 1, 0), Color::Ones(),
                                        scene::AttenuationModel::inverse_square);
        auto outside = test::point_light(Vec3(0, 10, 0), Color::Constant(50),
                                         scene::AttenuationModel::inverse_square);
        inside.shadows = outside.shadows = true;
        s.lights = {inside, outside};
        for (const renderer::Render& r : render_all_ways(s)) {
            require_finite(r);
            for (float id : r.object_id) REQUIRE(id == 1.0f);
        }
        // The outside light cannot reach the inner walls: rendering with it alone
        // leaves only the ambient term (0.2 · Ia) everywhere.
        scene::Scene dark = s;
        dark.lights = {outside};
        dark.ambient = Color::Constant(1);
        for (auto method : {scene::Method::raster, scene::Method::raytrace}) {
            renderer::RenderOptions o;
            o.method = method;
            o.shadows = scene::ShadowMode::ray;
            const renderer::Render r = renderer::render(dark, o);
            for (float v : r.rgb) REQUIRE(v == Approx(0.2).epsilon(1e-6));
        }
    }
}

TEST_CASE("robustness: rays parallel to a plane and a light in a surface's plane give no NaN") {
    scene::Scene s = test::empty_scene(40, 40);
    s.camera.position = Vec3(0, 0, 5);  // the plane y = 0 is seen edge-on
    const int mat = test::add_material(s, 0.2, 0.6, 0.5, 10);
    test::add_plane(s, Vec3::Zero(), Vec3::UnitY(), 4, mat);
    test::add_box(s, Vec3(-0.5, 0.5, -0.5), Vec3(0.5, 1.0, 0.5), mat);
    auto grazing =
        test::point_light(Vec3(3, 0.5, 0), Color::Ones());  // in the plane of the box's bottom
    auto along = test::directional_light(Vec3(1, 0, 0), Color::Ones());  // parallel to the floor
    grazing.shadows = along.shadows = true;
    s.lights = {grazing, along};
    for (const renderer::Render& r : render_all_ways(s)) require_finite(r);
}

TEST_CASE("shadow rays: no acne on a lone plane at any scale, from 1e-4 to coordinates near 1e5") {
    for (double scale : {1e-4, 1.0, 1e3}) {
        for (double offset : {0.0, 1e5}) {
            INFO("scale " << scale << " offset " << offset);
            scene::Scene s = test::empty_scene(64, 64);
            const Vec3 o = Vec3::Constant(offset);
            s.camera.position = o + scale * Vec3(0.3, 3, 4);
            s.camera.look_at = o;
            const int mat = test::add_material(s, 0.1, 0.8, 0.3, 5);
            test::add_plane(s, o, Vec3(0.1, 1, 0.05), 20 * scale, mat);
            auto point = test::point_light(o + scale * Vec3(1, 2, 0.5), Color::Ones());
            auto sun =
                test::directional_light(Vec3(-0.5, -0.3, -0.2), Color::Constant(0.5));  // grazing
            point.shadows = sun.shadows = true;
            s.lights = {point, sun};
            for (auto method : {scene::Method::raster, scene::Method::raytrace}) {
                renderer::RenderOptions with, without;
                with.method = without.method = method;
                with.shadows = scene::ShadowMode::ray;
                without.shadows = scene::ShadowMode::none;
                const renderer::Render a = renderer::render(s, with),
                                       b = renderer::render(s, without);
                std::size_t acne = 0;
                for (std::size_t k = 0; k < a.rgb.size(); ++k) acne += a.rgb[k] != b.rgb[k];
                CHECK(acne == 0);
            }
        }
    }
}

TEST_CASE("shadow rays: a thin closed box (1e-4 thick) leaks no light") {
    scene::Scene s = test::empty_scene(64, 64);
    s.camera.position = Vec3(0, 6, 0.01);
    s.camera.look_at = Vec3::Zero();
    s.camera.fov_y_deg = 20;
    const int mat = test::add_material(s, 0, 1, 0, 1);
    test::add_plane(s, Vec3::Zero(), Vec3::UnitY(), 10, mat);
    test::add_box(s, Vec3(-3, 1, -3), Vec3(3, 1.0001, 3),
                  mat);  // covers the whole view from the light
    auto light = test::point_light(Vec3(0, 3, 0), Color::Ones());
    light.shadows = true;
    s.lights = {light};
    s.camera.position = Vec3(0, 0.9, 0.01);  // between the box and the floor, looking down
    for (auto method : {scene::Method::raster, scene::Method::raytrace}) {
        renderer::RenderOptions o;
        o.method = method;
        o.shadows = scene::ShadowMode::ray;
        const renderer::Render r = renderer::render(s, o);
        for (std::size_t p = 0; p < r.object_id.size(); ++p)
            if (r.object_id[p] == 1.0f) REQUIRE(r.rgb[3 * p] == 0.0f);
    }
}

TEST_CASE(
    "time limit: a render that outlives its limit throws an Error naming the limit and "
    "--time-limit") {
    scene::Scene s = test::empty_scene(64, 64);
    const int m = test::add_material(s, 0.1, 0.7, 0.2, 10);
    test::add_sphere(s, Vec3::Zero(), 1, m);
    s.lights.push_back(test::point_light(Vec3(3, 4, 5), Color::Ones()));
    renderer::RenderOptions o;
    o.time_limit = 1e-9;  // seconds: over before the first block is shaded
    for (const auto method : {scene::Method::raster, scene::Method::raytrace}) {
        o.method = method;
        CAPTURE(scene::to_string(method));
        CHECK_THROWS_AS(renderer::render(s, o), Error);
        CHECK_THROWS_WITH(renderer::render(s, o),
                          Catch::Contains("within 1e-09 s") && Catch::Contains("--time-limit"));
    }
    o.time_limit = 3600;  // a limit the render meets changes nothing
    const renderer::Render limited = renderer::render(s, o);
    o.time_limit.reset();
    const renderer::Render unlimited = renderer::render(s, o);
    CHECK(limited.rgb == unlimited.rgb);
    o.time_limit = 0;
    CHECK_THROWS_WITH(renderer::render(s, o), Catch::Contains("expected a positive number"));
}
