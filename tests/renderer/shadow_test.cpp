// Hard shadows against a closed form: a sphere over a plane. A floor point Q
// is in the shadow of light l exactly when the segment from Q towards the
// light passes within r of the sphere's center, so every floor pixel's
// expected value is known; pixels within a small margin of the boundary are
// left out (their pixel footprint straddles it).
#include <catch2/catch.hpp>
#include <cmath>

#include "renderer/camera.h"
#include "renderer/render.h"
#include "test_scenes.h"

using namespace shadecheck;

namespace {

const Vec3 kCenter(0.3, 1.2, -0.2);
constexpr double kRadius = 0.7;

/// Signed clearance of the segment Q → light from the sphere: < 0 in shadow.
double clearance(const scene::Light& light, const Vec3& Q) {
    Vec3 L;
    double t_end;
    if (light.type == scene::LightType::directional) {
        L = -light.direction, t_end = INFINITY;
    } else {
        L = (light.position - Q).normalized(), t_end = (light.position - Q).norm();
    }
    const double t = std::clamp((kCenter - Q).dot(L), 0.0, t_end);
    return (Q + t * L - kCenter).norm() - kRadius;
}

scene::Scene sphere_over_plane(std::vector<scene::Light> lights) {
    scene::Scene s = test::empty_scene(120, 90);
    s.camera.position = Vec3(0, 5, 7);
    s.camera.look_at = Vec3(0, 0, 0);
    s.ambient = Color::Constant(0.1);
    const int floor = test::add_material(s, 0.5, 0.8, 0, 1, Color(0.9, 0.8, 0.7));
    const int ball = test::add_material(s, 0.5, 0.8, 0, 1);
    test::add_plane(s, Vec3::Zero(), Vec3::UnitY(), 12, floor);
    test::add_sphere(s, kCenter, kRadius, ball);
    s.lights = std::move(lights);
    s.render.shadows = scene::ShadowMode::ray;
    return s;
}

struct Counts {
    int inside = 0, outside = 0;  ///< checked pixels in some light's shadow, and lit by all
    int blocked = 0;              ///< checked pixels whose segment to some light the sphere blocks
};

/// Checks every floor pixel whose shadow state is at least `margin` from a
/// boundary for every light; returns how many were checked in and out of shadow,
/// and how many lie behind the sphere from a light (in its shadow had it
/// cast one).
Counts check_floor(const scene::Scene& s, const renderer::Render& r) {
    const renderer::CameraModel cam(s.camera, s.image.width, s.image.height);
    const scene::Material& floor = s.materials[0];
    Counts n;
    for (int j = 0; j < r.height; ++j)
        for (int i = 0; i < r.width; ++i) {
            if (r.object_id[std::size_t(j * r.width + i)] != 1.0f) continue;
            const renderer::Ray ray = cam.ray(i + 0.5, j + 0.5);
            const Vec3 Q = ray.o + (-ray.o.y() / ray.d.y()) * ray.d;
            Color expected = s.ambient * floor.ka * floor.Od;
            bool near_boundary = false, any_shadow = false, any_blocked = false;
            for (const scene::Light& l : s.lights) {
                const double c = clearance(l, Q);
                near_boundary |= std::abs(c) < 0.03;
                const bool shadowed = l.shadows && c < 0;
                any_shadow |= shadowed;
                any_blocked |= c < 0;
                const Vec3 L = l.type == scene::LightType::directional
                                   ? Vec3(-l.direction)
                                   : Vec3((l.position - Q).normalized());
                if (!shadowed) expected += l.intensity * floor.kd * floor.Od * std::max(L.y(), 0.0);
            }
            if (near_boundary) continue;
            INFO("pixel " << i << "," << j);
            const Color got = renderer::pixel(r, i, j);
            REQUIRE(((got - expected).abs() <= 1e-5 * expected.max(1e-3)).all());
            (any_shadow ? n.inside : n.outside)++;
            n.blocked += any_blocked;
        }
    return n;
}

void check_methods(const scene::Scene& s, int min_inside) {
    for (auto method : {scene::Method::raytrace, scene::Method::raster}) {
        INFO("method " << scene::to_string(method));
        renderer::RenderOptions o;
        o.method = method;
        const Counts n = check_floor(s, renderer::render(s, o));
        CHECK(n.inside >= min_inside);
        CHECK(n.outside > 1000);
    }
}

}  // namespace

TEST_CASE("shadows: a point light's shadow of a sphere on a plane matches the closed form") {
    auto light = test::point_light(Vec3(1.5, 5, 1), Color::Constant(1));
    light.shadows = true;
    check_methods(sphere_over_plane({light}), 200);
}

TEST_CASE("shadows: a directional light's shadow of a sphere on a plane matches the closed form") {
    auto light = test::directional_light(Vec3(-0.4, -1, -0.3), Color::Constant(0.8));
    light.shadows = true;
    check_methods(sphere_over_plane({light}), 100);
}

TEST_CASE("shadows: several lights shadow independently, and shadows=false lights pass through") {
    auto a = test::point_light(Vec3(-2, 5, 1), Color(0.6, 0.2, 0.2), scene::AttenuationModel::none);
    auto b = test::point_light(Vec3(2.5, 4, 0), Color(0.2, 0.6, 0.2));
    auto c = test::directional_light(Vec3(0.3, -1, -0.5), Color(0.1, 0.1, 0.5));
    a.shadows = true, b.shadows = true, c.shadows = false;
    check_methods(sphere_over_plane({a, b, c}), 300);
}

TEST_CASE("shadows: --shadows none renders every light unshadowed, also behind the sphere") {
    auto light = test::point_light(Vec3(1.5, 5, 1), Color::Constant(1));
    light.shadows = true;
    scene::Scene s = sphere_over_plane({light});
    renderer::RenderOptions o;
    o.shadows = scene::ShadowMode::none;
    s.lights[0].shadows = false;  // the closed form without shadows
    const scene::Scene expected = s;
    s.lights[0].shadows = true;
    const renderer::Render r = renderer::render(s, o);
    // Floor pixels behind the sphere from the light hold the unshadowed value.
    const Counts n = check_floor(expected, r);
    CHECK(n.blocked >= 200);
    CHECK(n.outside > 1000);
}
