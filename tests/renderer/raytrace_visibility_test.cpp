// Primary visibility: ray casting through the BVH sees, at every interior
// pixel, the same primitive at the same view depth as the Z-buffer rasterizer.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

#include "renderer/raster/rasterizer.h"
#include "renderer/raytrace/bvh.h"
#include "renderer/raytrace/raytracer.h"
#include "test_scenes.h"
#include "tests/support/interior.h"

using namespace shadecheck;

namespace {

int object_of(const renderer::World& w, std::uint32_t primitive) {
    if (primitive == renderer::kNoPrimitive) return -1;
    const renderer::PrimitiveRef ref = w.resolve(primitive);
    return ref.sphere ? ref.sphere->object : ref.mesh->object;
}

/// True when no object changes in the pixel's 3×3 neighbourhood (raster's ids).
bool interior(const std::vector<int>& ids, int width, int height, int i, int j) {
    return test::same_object_around(ids, width, height, i, j);
}

/// Screen distance in pixels from (x, y) to the nearest edge of a triangle's
/// projection (+∞ when a vertex is behind the eye).
double edge_distance(const renderer::World& w, std::uint32_t primitive, double x, double y) {
    const renderer::PrimitiveRef ref = w.resolve(primitive);
    const auto& tri = ref.mesh->mesh.triangles[ref.triangle];
    Vec2 r[3];
    for (int k = 0; k < 3; ++k) {
        const Vec3 pc = w.camera().camera_from_world(ref.mesh->mesh.positions[tri[std::size_t(k)]]);
        if (!w.camera().orthographic() && pc.z() <= 0) return INFINITY;
        r[k] = w.camera().raster_from_camera(pc);
    }
    double best = INFINITY;
    const Vec2 p(x, y);
    for (int k = 0; k < 3; ++k) {
        const Vec2 a = r[k], e = r[(k + 1) % 3] - a;
        const double s = std::clamp((p - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
        best = std::min(best, (a + s * e - p).norm());
    }
    return best;
}

struct Agreement {
    int interior = 0;   ///< interior pixels compared
    int surface = 0;    ///< of which showed a surface
    int objects = 0;    ///< distinct objects seen on interior pixels
    int edge_ties = 0;  ///< pixel centers on an edge inside one object
};

/// Requires the traced buffer to equal the rasterized one on interior pixels.
Agreement compare_visibility(const scene::Scene& s) {
    const renderer::World w(s, scene::Shading::phong);
    const renderer::raster::VisibilityBuffer raster = renderer::raster::rasterize(w);
    const renderer::raytrace::Bvh bvh(w);
    const renderer::raster::VisibilityBuffer traced = renderer::raytrace::trace_primary(w, bvh);
    REQUIRE(traced.width == raster.width);
    REQUIRE(traced.height == raster.height);
    REQUIRE(traced.hits.size() == raster.hits.size());
    std::vector<int> ids(raster.hits.size());
    for (std::size_t p = 0; p < ids.size(); ++p) ids[p] = object_of(w, raster.hits[p].primitive);
    Agreement a;
    std::vector<bool> seen(s.objects.size(), false);
    for (int j = 0; j < raster.height; ++j)
        for (int i = 0; i < raster.width; ++i) {
            if (!interior(ids, raster.width, raster.height, i, j)) continue;
            const std::size_t p = std::size_t(j * raster.width + i);
            const renderer::SurfaceHit &r = raster.hits[p], &t = traced.hits[p];
            INFO("pixel (" << i << ", " << j << ") raster primitive " << r.primitive << " depth "
                           << raster.depth[p] << "; traced primitive " << t.primitive << " depth "
                           << traced.depth[p]);
            ++a.interior;
            if (t.primitive != r.primitive && ids[p] == object_of(w, t.primitive) &&
                !w.resolve(r.primitive).sphere &&
                edge_distance(w, r.primitive, i + 0.5, j + 0.5) <= 1.0 / 4096) {
                // The raster snaps vertices to 1/16384 pixel for coverage: a center
                // that close to an edge shared inside one object may go to either side.
                ++a.edge_ties;
                CHECK(std::abs(traced.depth[p] - raster.depth[p]) <= 1e-3 * raster.depth[p]);
                continue;
            }
            REQUIRE(t.primitive == r.primitive);
            if (r.primitive == renderer::kNoPrimitive) {
                CHECK(std::isinf(traced.depth[p]));
                continue;
            }
            ++a.surface;
            seen[std::size_t(ids[p])] = true;
            REQUIRE(std::abs(traced.depth[p] - raster.depth[p]) <= 1e-9 * raster.depth[p]);
            // The view depth is t·(d·forward) for the pixel's ray.
            const renderer::Ray ray = w.camera().ray(i + 0.5, j + 0.5);
            CHECK(traced.depth[p] == Approx(t.t * ray.d.dot(w.camera().forward())).epsilon(1e-15));
            if (!w.resolve(t.primitive).sphere) {
                // The rasterizer interpolates weights perspective-correctly; equal to rounding.
                CHECK(std::abs(t.b1 - r.b1) <= 1e-9);
                CHECK(std::abs(t.b2 - r.b2) <= 1e-9);
            }
        }
    for (bool b : seen) a.objects += b;
    CHECK(a.edge_ties <= a.interior / 200);
    return a;
}

/// Sphere, tilted plane, rotated box and an ellipsoid (raster_test's scene).
scene::Scene analytic_scene(scene::CameraType type) {
    scene::Scene s = test::empty_scene(96, 72);
    s.camera.type = type;
    s.camera.position = Vec3(1.5, 2.0, 6.0);
    s.camera.look_at = Vec3(0, 0.3, 0);
    s.camera.height = 5;
    const int red = test::add_material(s, 0.3, 0.7, 0.5, 11, Color(1, 0.2, 0.1));
    const int grey = test::add_material(s, 0.2, 0.8, 0.3, 3);
    test::add_sphere(s, Vec3(-0.6, 0.5, 0), 1.0, red);
    test::add_plane(s, Vec3(0, -0.5, 0), Vec3(0, 1, 0.1), 8, grey);
    scene::Object& box = test::add_box(s, Vec3(-0.5, -0.5, -0.5), Vec3(0.5, 0.5, 0.5), red);
    box.world_from_object = Eigen::Translation3d(1.3, 0.2, 0.5) *
                            Eigen::AngleAxisd(0.6, Vec3::UnitY()) *
                            Eigen::AngleAxisd(0.3, Vec3::UnitX());
    scene::Object& ellipsoid = test::add_sphere(s, Vec3::Zero(), 0.5, grey);
    ellipsoid.world_from_object =
        Eigen::Translation3d(0.4, 1.6, -1.0) * Eigen::Scaling(1.6, 0.7, 1.0);
    return s;
}

}  // namespace

TEST_CASE(
    "raytrace primary: an analytic scene shows the raster's primitive and depth at every interior "
    "pixel") {
    for (auto type : {scene::CameraType::perspective, scene::CameraType::orthographic}) {
        INFO(
            "camera " << (type == scene::CameraType::perspective ? "perspective" : "orthographic"));
        const scene::Scene s = analytic_scene(type);
        const Agreement a = compare_visibility(s);
        INFO("interior " << a.interior << " with a surface " << a.surface);
        CHECK(a.interior > 96 * 72 / 2);
        CHECK(a.surface > a.interior / 2);
        CHECK(a.objects == 4);
    }
}

TEST_CASE(
    "raytrace primary: tessellated ellipsoids agree with the raster, seen through many triangles") {
    scene::Scene s = test::empty_scene(160, 120);
    s.camera.position = Vec3(0.7, 1.2, 4.5);
    const int mat = test::add_material(s, 0.2, 0.8, 0.3, 5);
    scene::TessellatedSphere ts{Vec3::Zero(), 1.0, 24, 12};
    test::add_mesh(s, scene::uv_sphere_mesh(ts), mat, ts).world_from_object =
        Eigen::Translation3d(-0.6, 0, 0) * Eigen::AngleAxisd(0.4, Vec3(1, 1, 0).normalized()) *
        Eigen::Scaling(0.8, 1.3, 0.6);
    test::add_mesh(s, scene::uv_sphere_mesh({Vec3(1, 0.2, -0.5), 0.7, 40, 20}), mat, ts);
    test::add_plane(s, Vec3(0, -1.2, 0), Vec3(0, 1, 0), 10, mat);
    const Agreement a = compare_visibility(s);
    INFO("interior " << a.interior << " with a surface " << a.surface << ", edge ties "
                     << a.edge_ties);
    CHECK(a.surface > 160 * 120 / 3);
    CHECK(a.objects == 3);
}

TEST_CASE("raytrace primary: the near plane cuts the same surfaces as the raster's clipping") {
    // A camera inside a box, and a triangle that crosses the eye plane.
    scene::Scene s = test::empty_scene(64, 48);
    s.camera.position = Vec3(0.1, 0.2, 0.3);
    s.camera.look_at = Vec3(1, 0.1, -2);
    s.camera.fov_y_deg = 100;
    const int mat = test::add_material(s, 0.2, 0.8, 0.3, 5);
    test::add_box(s, Vec3(-1, -1, -1), Vec3(1, 1, 1), mat);
    scene::TriangleMesh crossing;
    crossing.positions = {Vec3(-2, -0.5, 8), Vec3(2, -0.5, 8), Vec3(0.3, -0.5, -10)};
    crossing.triangles = {{0, 1, 2}};
    test::add_mesh(s, crossing, mat);
    const Agreement a = compare_visibility(s);
    CHECK(a.surface == a.interior);  // the box surrounds the eye
    CHECK(a.objects == 2);
}
