// One scene, one equation, two visible-surface methods: the rasterizer and the
// ray tracer give the same image on interior pixels, in every shading mode,
// with and without shadows.
#include <catch2/catch.hpp>

#include "renderer/render.h"
#include "scene/teapot.h"
#include "test_scenes.h"
#include "tests/support/interior.h"

using namespace shadecheck;

namespace {

scene::Scene mixed_scene() {
    scene::Scene s = test::empty_scene(128, 96);
    s.camera.position = Vec3(1, 3.5, 8);
    s.camera.look_at = Vec3(0, 0.8, 0);
    s.ambient = Color::Constant(0.15);
    const int porcelain = test::add_material(s, 0.2, 0.6, 0.5, 30, Color(0.9, 0.9, 1));
    const int red = test::add_material(s, 0.2, 0.6, 0.4, 8, Color(0.9, 0.2, 0.1), Color::Ones(),
                                       scene::Highlight::blinn);
    const int floor = test::add_material(s, 0.3, 0.7, 0, 1, Color(0.7, 0.7, 0.6));
    test::add_plane(s, Vec3::Zero(), Vec3::UnitY(), 12, floor);
    scene::Object& pot = test::add_mesh(s, scene::teapot_mesh(6), porcelain, scene::Teapot{6});
    pot.world_from_object = Eigen::Translation3d(-1.2, 0, 0) * Eigen::Scaling(0.5);
    const scene::TessellatedSphere ts{Vec3(1.8, 0.8, 0), 0.8, 20, 10};
    test::add_mesh(s, scene::uv_sphere_mesh(ts), red, ts);
    test::add_sphere(s, Vec3(0.4, 0.5, 1.5), 0.5, red);
    auto key = test::point_light(Vec3(4, 6, 5), Color::Constant(40),
                                 scene::AttenuationModel::inverse_square);
    auto fill = test::directional_light(Vec3(1, -1, -0.3), Color(0.2, 0.2, 0.3));
    key.shadows = true, fill.shadows = true;
    s.lights = {key, fill};
    return s;
}

bool interior(const renderer::Render& r, int i, int j) {
    return test::same_object_around(r.object_id, r.width, r.height, i, j);
}

}  // namespace

TEST_CASE("methods: raster and raytrace agree to 1e-5 on interior pixels in every shading mode") {
    const scene::Scene s = mixed_scene();
    for (auto shadows : {scene::ShadowMode::none, scene::ShadowMode::ray})
        for (auto shading :
             {scene::Shading::flat, scene::Shading::gouraud, scene::Shading::phong}) {
            INFO("shading " << scene::to_string(shading) << ", shadows "
                            << scene::to_string(shadows));
            renderer::RenderOptions o;
            o.shading = shading, o.shadows = shadows, o.method = scene::Method::raster;
            const renderer::Render raster = renderer::render(s, o);
            o.method = scene::Method::raytrace;
            const renderer::Render traced = renderer::render(s, o);
            int checked = 0, differ = 0;
            double worst = 0;
            for (int j = 0; j < s.image.height; ++j)
                for (int i = 0; i < s.image.width; ++i) {
                    if (!interior(raster, i, j) || !interior(traced, i, j)) continue;
                    const Color a = renderer::pixel(raster, i, j),
                                b = renderer::pixel(traced, i, j);
                    const double e = ((a - b).abs() / a.abs().max(1.0)).maxCoeff();
                    worst = std::max(worst, e);
                    differ += e > 1e-5;
                    ++checked;
                }
            INFO("checked " << checked << ", worst " << worst);
            CHECK(checked > s.image.width * s.image.height / 2);
            CHECK(differ == 0);
        }
}
