// The Z-buffer rasterizer against an independent per-pixel evaluation
// (brute-force ray casting), its fill rule, and its clipping.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "moller_trumbore.h"
#include "renderer/illumination.h"
#include "renderer/raster/rasterizer.h"
#include "renderer/render.h"
#include "test_scenes.h"
#include "tests/support/interior.h"

using namespace shadecheck;

namespace {

/// Independent reference: cast the pixel ray against every primitive by brute
/// force, and evaluate the equation at the nearest hit with the exact normal.
struct Reference {
    Color rgb;
    int object;  // −1 for background
};

Reference reference_pixel(const scene::Scene& s, const renderer::CameraModel& cam, int i, int j) {
    const renderer::Ray ray = cam.ray(i + 0.5, j + 0.5);
    const double t_min = cam.near() / ray.d.dot(cam.forward());
    double best = INFINITY;
    int object = -1;
    Vec3 N = Vec3::Zero();
    for (std::size_t k = 0; k < s.objects.size(); ++k) {
        const scene::Object& o = s.objects[k];
        if (const auto* sp = std::get_if<scene::Sphere>(&o.shape)) {
            const renderer::SphereGeometry g(o.world_from_object, sp->center, sp->radius);
            if (auto t = g.intersect(ray, t_min, best))
                best = *t, object = int(k), N = g.normal_at(ray.o + *t * ray.d);
            continue;
        }
        const scene::TriangleMesh m = scene::transformed(o.mesh, o.world_from_object);
        for (const auto& tri : m.triangles) {
            const Vec3 &a = m.positions[tri[0]], &b = m.positions[tri[1]], &c = m.positions[tri[2]];
            if (auto h = test::intersect_triangle(ray, a, b, c, t_min, best))
                best = h->t, object = int(k), N = (b - a).cross(c - a).normalized();
        }
    }
    if (object < 0) return {s.background, -1};
    const Vec3 P = ray.o + best * ray.d;
    const Vec3 V = -ray.d;
    const scene::Material& mat = s.materials[std::size_t(s.objects[std::size_t(object)].material)];
    Color I = renderer::shade(s, mat, {P, renderer::facing_viewer(N, V), V});
    if (s.depth_cue) I = renderer::apply_depth_cue(*s.depth_cue, I, cam.view_depth(P));
    return {I, object};
}

/// True when no object edge lies in the pixel's 3×3 neighbourhood.
bool interior(const renderer::Render& r, int i, int j) {
    return test::same_object_around(r.object_id, r.width, r.height, i, j);
}

scene::Scene analytic_scene(scene::CameraType type) {
    scene::Scene s = test::empty_scene(96, 72);
    s.camera.type = type;
    s.camera.position = Vec3(1.5, 2.0, 6.0);
    s.camera.look_at = Vec3(0, 0.3, 0);
    s.camera.height = 5;
    s.ambient = Color(0.1, 0.1, 0.12);
    const int red = test::add_material(s, 0.3, 0.7, 0.5, 11, Color(1, 0.2, 0.1));
    const int grey = test::add_material(s, 0.2, 0.8, 0.3, 3, Color(0.8, 0.8, 0.8), Color::Ones(),
                                        scene::Highlight::blinn);
    const int blue = test::add_material(s, 0.2, 0.5, 0.6, 30, Color(0.2, 0.3, 1));
    test::add_sphere(s, Vec3(-0.6, 0.5, 0), 1.0, red);
    test::add_plane(s, Vec3(0, -0.5, 0), Vec3(0, 1, 0.1), 8, grey);
    scene::Object& box = test::add_box(s, Vec3(-0.5, -0.5, -0.5), Vec3(0.5, 0.5, 0.5), blue);
    box.world_from_object = Eigen::Translation3d(1.3, 0.2, 0.5) *
                            Eigen::AngleAxisd(0.6, Vec3::UnitY()) *
                            Eigen::AngleAxisd(0.3, Vec3::UnitX());
    scene::Object& ellipsoid = test::add_sphere(s, Vec3::Zero(), 0.5, blue);
    ellipsoid.world_from_object =
        Eigen::Translation3d(0.4, 1.6, -1.0) * Eigen::Scaling(1.6, 0.7, 1.0);
    s.lights.push_back(test::point_light(Vec3(4, 5, 6), Color(30, 30, 28),
                                         scene::AttenuationModel::inverse_square));
    s.lights.push_back(test::directional_light(Vec3(-1, -1, -0.5), Color(0.3, 0.3, 0.4)));
    s.lights.push_back(test::point_light(Vec3(-3, 1, 3), Color(0.5, 0.4, 0.2),
                                         scene::AttenuationModel::quadratic, 0.5, 0.2, 0.05));
    return s;
}

}  // namespace

TEST_CASE(
    "raster: an analytic scene equals an independent per-pixel evaluation on interior pixels") {
    for (auto type : {scene::CameraType::perspective, scene::CameraType::orthographic}) {
        scene::Scene s = analytic_scene(type);
        s.depth_cue = scene::DepthCue{4, 9, 1.0, 0.3, Color(0.05, 0.05, 0.1)};
        const renderer::Render r = renderer::render(s);
        const renderer::CameraModel cam(s.camera, s.image.width, s.image.height);
        int checked = 0, objects_seen = 0;
        double worst = 0;
        for (int j = 0; j < r.height; ++j)
            for (int i = 0; i < r.width; ++i) {
                if (!interior(r, i, j)) continue;
                const Reference ref = reference_pixel(s, cam, i, j);
                REQUIRE(int(r.object_id[std::size_t(j * r.width + i)]) == ref.object + 1);
                const Color got = renderer::pixel(r, i, j);
                worst =
                    std::max(worst, ((got - ref.rgb).abs() / ref.rgb.abs().max(1e-3)).maxCoeff());
                ++checked;
                objects_seen += ref.object >= 0;
            }
        INFO("camera " << int(type) << " checked " << checked << " worst relative " << worst);
        CHECK(checked > r.width * r.height / 2);
        CHECK(objects_seen > checked / 3);
        CHECK(worst <= 1e-5);
    }
}

TEST_CASE("raster fill rule: a screen-covering mesh shades every pixel exactly once") {
    // A jittered grid of triangles past the image borders, plus vertices placed
    // exactly on pixel centers so that edges pass through centers (the tie case).
    for (int seed : {1, 2, 3}) {
        INFO("seed " << seed);
        std::mt19937 rng(seed);
        std::uniform_real_distribution<double> jitter(-0.3, 0.3);
        scene::Scene s = test::empty_scene(64, 48);
        s.camera.type = scene::CameraType::orthographic;
        s.camera.height = 48;  // one world unit per pixel
        s.camera.position = Vec3(0, 0, 10);
        const int mat = test::add_material(s, 1, 0, 0, 1);
        s.ambient = Color::Ones();
        scene::TriangleMesh mesh;
        const int nx = 13, ny = 11;
        for (int y = 0; y <= ny; ++y)
            for (int x = 0; x <= nx; ++x) {
                const bool interior_vertex = x > 0 && y > 0 && x < nx && y < ny;
                // Odd seeds: vertices on pixel centers (x.5); even: jittered.
                double px = -34 + 68.0 * x / nx, py = -26 + 52.0 * y / ny;
                if (interior_vertex && seed % 2 == 0) px += jitter(rng), py += jitter(rng);
                if (seed % 2 == 1) px = std::round(px) + 0.5, py = std::round(py) + 0.5;
                mesh.positions.emplace_back(px, py, 0.0);
            }
        for (int y = 0; y < ny; ++y)
            for (int x = 0; x < nx; ++x) {
                const auto v = [&](int dx, int dy) {
                    return std::uint32_t((y + dy) * (nx + 1) + x + dx);
                };
                if ((x + y + seed) % 2) {
                    mesh.triangles.push_back({v(0, 0), v(1, 0), v(1, 1)});
                    mesh.triangles.push_back({v(0, 0), v(1, 1), v(0, 1)});
                } else {
                    mesh.triangles.push_back({v(0, 0), v(1, 0), v(0, 1)});
                    mesh.triangles.push_back({v(1, 0), v(1, 1), v(0, 1)});
                }
            }
        test::add_mesh(s, mesh, mat);
        const renderer::World world(s, scene::Shading::flat);
        renderer::raster::RasterStats stats;
        const auto vb = renderer::raster::rasterize(world, &stats);
        std::size_t covered = 0;
        for (const auto& h : vb.hits) covered += h.primitive != renderer::kNoPrimitive;
        CHECK(covered == vb.hits.size());          // no gaps
        CHECK(stats.fragments == vb.hits.size());  // no pixel drawn twice
    }
}

TEST_CASE("raster clipping: a camera inside a box sees its walls at every pixel, without NaN") {
    scene::Scene s = test::empty_scene(40, 30);
    s.camera.position = Vec3(0.1, 0.2, 0.3);
    s.camera.look_at = Vec3(1, 0.1, -2);
    s.camera.fov_y_deg = 100;
    const int mat = test::add_material(s, 0.2, 0.8, 0.3, 5);
    s.ambient = Color::Constant(0.2);
    s.lights.push_back(test::point_light(Vec3(0, 0, 0), Color::Constant(2),
                                         scene::AttenuationModel::inverse_square));
    test::add_box(s, Vec3(-1, -1, -1), Vec3(1, 1, 1), mat);
    const renderer::Render r = renderer::render(s);
    const renderer::CameraModel cam(s.camera, 40, 30);
    for (int j = 0; j < r.height; ++j)
        for (int i = 0; i < r.width; ++i) {
            const std::size_t p = std::size_t(j * r.width + i);
            REQUIRE(r.object_id[p] == 1.0f);
            const Color c = renderer::pixel(r, i, j);
            REQUIRE(c.isFinite().all());
            if (interior(r, i, j))
                CHECK(((c - reference_pixel(s, cam, i, j).rgb).abs() <= 1e-5 * c.max(1.0)).all());
        }
}

TEST_CASE(
    "raster clipping: triangles behind the camera are not drawn, one crossing the eye plane is "
    "cut") {
    scene::Scene s = test::empty_scene(50, 50);
    const int mat = test::add_material(s, 1, 0, 0, 1);
    s.ambient = Color::Ones();
    scene::TriangleMesh behind;
    behind.positions = {Vec3(-1, -1, 7), Vec3(1, -1, 7),
                        Vec3(0, 1, 7)};  // camera at z = 5 looks to −Z
    behind.triangles = {{0, 1, 2}};
    test::add_mesh(s, behind, mat);
    scene::TriangleMesh crossing;  // from behind the eye to well in front of it
    crossing.positions = {Vec3(-2, -0.5, 8), Vec3(2, -0.5, 8), Vec3(0, -0.5, -10)};
    crossing.triangles = {{0, 1, 2}};
    test::add_mesh(s, crossing, mat);
    const renderer::Render r = renderer::render(s);
    const renderer::CameraModel cam(s.camera, 50, 50);
    int drawn = 0;
    for (int j = 0; j < r.height; ++j)
        for (int i = 0; i < r.width; ++i) {
            const float id = r.object_id[std::size_t(j * r.width + i)];
            CHECK(id != 1.0f);
            drawn += id == 2.0f;
            if (interior(r, i, j)) CHECK(int(id) == reference_pixel(s, cam, i, j).object + 1);
            CHECK(renderer::pixel(r, i, j).isFinite().all());
        }
    CHECK(drawn > 100);  // the floor-like triangle fills the lower part of the image
}
