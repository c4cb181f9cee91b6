// Screen-space Gouraud (RenderOptions::gouraud_interpolation = screen): the
// lecture notes' scan-line Gouraud, colours interpolated with the affine
// weights λ' of the pixel centre in the projected triangle, against the
// default perspective-correct λ_i = (λ'_i/z_i) / Σ_j λ'_j/z_j. Both are
// predicted here from that closed form and the vertex colours written out,
// and native is held to each.
#include <catch2/catch.hpp>

#include <cmath>
#include <optional>

#include "renderer/camera.h"
#include "renderer/render.h"
#include "scene/teapot.h"
#include "test_scenes.h"
#include "tests/support/interior.h"

using namespace shadecheck;
using renderer::GouraudInterpolation;

namespace {

constexpr double kTolerance = 1e-5;  // relative, interior pixels

/// A coarse floor, `nx` × `nz` quads over x ∈ [−2, 2], z ∈ [z_far, 2], with
/// up vertex normals; a point light close to its near end; a camera that sees
/// it at a grazing angle: strong perspective across each triangle.
scene::Scene grazing_floor(int nx, int nz, double z_far) {
    scene::Scene s = test::empty_scene(160, 120);
    s.camera.position = Vec3(0.3, 1.0, 4.0);
    s.camera.look_at = Vec3(0, 0, -6);
    s.camera.fov_y_deg = 60;
    s.ambient = Color::Constant(0.1);
    const int floor = test::add_material(s, 1.0, 0.9, 0.0, 1, Color(1, 0.8, 0.6));
    scene::TriangleMesh mesh;
    for (int k = 0; k <= nz; ++k)
        for (int i = 0; i <= nx; ++i) {
            mesh.positions.emplace_back(-2 + 4.0 * i / nx, 0, 2 + (z_far - 2) * k / nz);
            mesh.normals.emplace_back(0, 1, 0);
        }
    const auto v = [&](int i, int k) { return std::uint32_t(k * (nx + 1) + i); };
    for (int k = 0; k < nz; ++k)
        for (int i = 0; i < nx; ++i) {
            // Counter-clockwise seen from +y (the front): (b − a) × (c − a) = +y.
            mesh.triangles.push_back({v(i, k + 1), v(i, k), v(i + 1, k + 1)});
            mesh.triangles.push_back({v(i + 1, k + 1), v(i, k), v(i + 1, k)});
        }
    test::add_mesh(s, mesh, floor);
    s.lights = {test::point_light(Vec3(0.2, 0.4, 1.5), Color::Constant(1.0))};
    return s;
}

/// The equation at a vertex, written out: Ia·ka·Od + Ip·kd·Od·max(N·L, 0)
/// (ks = 0, no attenuation, the front side seen).
Color vertex_colour(const scene::Scene& s, const Vec3& P, const Vec3& N) {
    const scene::Material& m = s.materials[0];
    const scene::Light& l = s.lights[0];
    const Vec3 L = (l.position - P).normalized();
    return s.ambient * m.ka * m.Od + l.intensity * m.kd * m.Od * std::max(N.dot(L), 0.0);
}

struct Predicted {
    Color screen, perspective;
};

/// Both predictions at pixel (i, j), or none where the pixel centre is not
/// inside one triangle by a margin.
std::optional<Predicted> predict(const scene::Scene& s, const renderer::CameraModel& cam, int i,
                                 int j) {
    const scene::TriangleMesh& mesh = s.objects[0].mesh;
    const double x = i + 0.5, y = j + 0.5;
    for (const auto& tri : mesh.triangles) {
        Vec2 r[3];
        double z[3];
        for (int k = 0; k < 3; ++k) {
            const Vec3 pc = cam.camera_from_world(mesh.positions[tri[k]]);
            r[k] = cam.raster_from_camera(pc);
            z[k] = pc.z();
        }
        const auto cross = [](const Vec2& a, const Vec2& b) {
            return a.x() * b.y() - a.y() * b.x();
        };
        const Vec2 p(x, y);
        const double den = cross(r[1] - r[0], r[2] - r[0]);
        const double l1 = cross(p - r[0], r[2] - r[0]) / den;
        const double l2 = cross(r[1] - r[0], p - r[0]) / den;
        const double ls[3] = {1 - l1 - l2, l1, l2};
        if (std::min({ls[0], ls[1], ls[2]}) < 1e-3) continue;
        const double q[3] = {ls[0] / z[0], ls[1] / z[1], ls[2] / z[2]};
        const double sum = q[0] + q[1] + q[2];
        Predicted out{Color::Zero(), Color::Zero()};
        for (int k = 0; k < 3; ++k) {
            const Color c = vertex_colour(s, mesh.positions[tri[k]], mesh.normals[tri[k]]);
            out.screen += ls[k] * c;
            out.perspective += q[k] / sum * c;
        }
        return out;
    }
    return std::nullopt;
}

double relative(const Color& a, const Color& b) {
    return ((a - b).abs() / b.abs().max(0.01)).maxCoeff();
}

renderer::Render render(const scene::Scene& s, scene::Method method, GouraudInterpolation g) {
    renderer::RenderOptions o;
    o.method = method;
    o.shading = scene::Shading::gouraud;
    o.gouraud_interpolation = g;
    return renderer::render(s, o);
}

bool interior(const renderer::Render& r, int i, int j) {
    return test::same_object_around(r.object_id, r.width, r.height, i, j);
}

/// The worst relative difference between two renders on pixels interior in both.
double worst_between(const renderer::Render& a, const renderer::Render& b, int* checked) {
    double worst = 0;
    *checked = 0;
    for (int j = 0; j < a.height; ++j)
        for (int i = 0; i < a.width; ++i) {
            if (!interior(a, i, j) || !interior(b, i, j) ||
                a.object_id[std::size_t(j * a.width + i)] == 0)
                continue;
            worst = std::max(worst, relative(renderer::pixel(a, i, j), renderer::pixel(b, i, j)));
            ++*checked;
        }
    return worst;
}

}  // namespace

TEST_CASE("gouraud interpolation: native holds both closed forms to 1e-5 on a grazing floor") {
    const scene::Scene s = grazing_floor(2, 3, -30);
    const renderer::CameraModel cam(s.camera, s.image.width, s.image.height);
    for (auto method : {scene::Method::raster, scene::Method::raytrace}) {
        INFO("method " << scene::to_string(method));
        const renderer::Render persp = render(s, method, GouraudInterpolation::perspective);
        const renderer::Render screen = render(s, method, GouraudInterpolation::screen);
        int checked = 0, over = 0, cross_over = 0;
        double worst_p = 0, worst_s = 0, predicted_gap = 0, native_gap = 0;
        for (int j = 0; j < s.image.height; ++j)
            for (int i = 0; i < s.image.width; ++i) {
                if (!interior(persp, i, j) ||
                    persp.object_id[std::size_t(j * s.image.width + i)] == 0)
                    continue;
                const auto pred = predict(s, cam, i, j);
                if (!pred) continue;
                ++checked;
                const Color np = renderer::pixel(persp, i, j), ns = renderer::pixel(screen, i, j);
                const double ep = relative(np, pred->perspective), es = relative(ns, pred->screen);
                worst_p = std::max(worst_p, ep);
                worst_s = std::max(worst_s, es);
                over += ep > kTolerance || es > kTolerance;
                // The other closed form does not fit: the test tells them apart.
                cross_over += relative(ns, pred->perspective) > 100 * kTolerance;
                predicted_gap = std::max(predicted_gap, relative(pred->screen, pred->perspective));
                native_gap = std::max(native_gap, relative(ns, np));
            }
        INFO("checked " << checked << ", worst perspective " << worst_p << ", worst screen "
                        << worst_s << ", predicted gap " << predicted_gap << ", native gap "
                        << native_gap);
        CHECK(checked > s.image.width * s.image.height / 6);
        CHECK(over == 0);
        // Only the colour's weights change: each pixel still sees the same
        // point (its depth), whichever weights visibility handed over.
        double depth_gap = 0;
        for (std::size_t p = 0; p < persp.depth.size(); ++p)
            if (persp.object_id[p] != 0)
                depth_gap = std::max(
                    depth_gap, std::abs(double(screen.depth[p]) - persp.depth[p]) / persp.depth[p]);
        CHECK(depth_gap <= 1e-6);
        CHECK(predicted_gap > 0.05);  // strong perspective: the two differ by far more than 1e-5
        CHECK(std::abs(native_gap - predicted_gap) <= 2 * kTolerance * (1 + predicted_gap));
        CHECK(cross_over > checked / 10);
    }
}

TEST_CASE("gouraud interpolation: screen space is the same in raster and raytrace") {
    // A teapot seen close up (strong perspective) over the grazing floor.
    scene::Scene s = grazing_floor(3, 4, -20);
    const int porcelain = test::add_material(s, 0.2, 0.6, 0.5, 30, Color(0.9, 0.9, 1));
    scene::Object& pot = test::add_mesh(s, scene::teapot_mesh(4), porcelain, scene::Teapot{4});
    pot.world_from_object = Eigen::Translation3d(0, 0, 0.5) * Eigen::Scaling(0.6);
    s.lights.push_back(test::directional_light(Vec3(1, -1, -0.3), Color(0.2, 0.2, 0.3)));
    const renderer::Render raster = render(s, scene::Method::raster, GouraudInterpolation::screen);
    const renderer::Render traced =
        render(s, scene::Method::raytrace, GouraudInterpolation::screen);
    int checked = 0;
    const double worst = worst_between(raster, traced, &checked);
    INFO("checked " << checked << ", worst " << worst);
    CHECK(checked > s.image.width * s.image.height / 4);
    CHECK(worst <= kTolerance);
    // ... and it is not the perspective-correct image.
    const renderer::Render persp =
        render(s, scene::Method::raster, GouraudInterpolation::perspective);
    CHECK(worst_between(raster, persp, &checked) > 100 * kTolerance);
}

TEST_CASE(
    "gouraud interpolation: orthographic cameras give the perspective-correct image exactly") {
    scene::Scene s = grazing_floor(2, 3, -30);
    s.camera.type = scene::CameraType::orthographic;
    s.camera.height = 4;
    for (auto method : {scene::Method::raster, scene::Method::raytrace}) {
        INFO("method " << scene::to_string(method));
        const renderer::Render p = render(s, method, GouraudInterpolation::perspective);
        const renderer::Render q = render(s, method, GouraudInterpolation::screen);
        std::size_t covered = 0;
        for (float id : p.object_id) covered += id != 0;
        CHECK(covered > p.object_id.size() / 4);
        CHECK(p.rgb == q.rgb);
        CHECK(p.depth == q.depth);
        CHECK(p.normal == q.normal);
    }
}

TEST_CASE(
    "gouraud interpolation: a triangle reaching before the near plane keeps perspective weights") {
    // Two triangles, from behind the eye to far ahead: neither has a
    // projected triangle, so screen space leaves them as they are.
    scene::Scene s = grazing_floor(1, 1, -30);
    s.objects[0].mesh.positions[0].z() = s.objects[0].mesh.positions[1].z() = 10;  // behind the eye
    for (auto method : {scene::Method::raster, scene::Method::raytrace}) {
        INFO("method " << scene::to_string(method));
        const renderer::Render p = render(s, method, GouraudInterpolation::perspective);
        const renderer::Render q = render(s, method, GouraudInterpolation::screen);
        std::size_t covered = 0;
        for (float id : p.object_id) covered += id != 0;
        CHECK(covered > p.object_id.size() / 4);
        CHECK(p.rgb == q.rgb);
    }
}
