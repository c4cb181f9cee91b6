// Tessellated spheres against the analytic sphere: flat shading converges as
// O(N⁻¹), Phong as O(N⁻²), and Gouraud misses a highlight that falls inside
// one triangle (the seed's point that Phong catches what Gouraud misses).
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "renderer/render.h"
#include "test_scenes.h"
#include "tests/support/interior.h"

using namespace shadecheck;

namespace {

constexpr int kSize = 160;

scene::Scene sphere_scene(double m) {
    scene::Scene s = test::empty_scene(kSize, kSize);
    s.camera.fov_y_deg = 30;
    s.ambient = Color::Constant(0.1);
    test::add_material(s, 0.3, 0.7, 0.3, m);
    return s;
}

struct Errors {
    double mean = 0, max = 0;
};

/// Error over pixels that both renders see as the sphere, away from its silhouette.
Errors compare(const renderer::Render& a, const renderer::Render& b) {
    Errors e;
    int n = 0;
    for (int j = 1; j + 1 < a.height; ++j)
        for (int i = 1; i + 1 < a.width; ++i) {
            if (!test::neighbourhood_agrees(
                    a.width, a.height, i, j, [&](std::size_t, std::size_t q) {
                        return a.object_id[q] == 1.0f && b.object_id[q] == 1.0f;
                    }))
                continue;
            const double d = (renderer::pixel(a, i, j) - renderer::pixel(b, i, j)).abs().maxCoeff();
            e.mean += d, e.max = std::max(e.max, d), ++n;
        }
    REQUIRE(n > 1000);
    e.mean /= n;
    return e;
}

/// Least-squares slope of log(error) against log(N).
double fitted_slope(const std::vector<double>& n, const std::vector<double>& err) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double k = double(n.size());
    for (std::size_t i = 0; i < n.size(); ++i) {
        const double x = std::log(n[i]), y = std::log(err[i]);
        sx += x, sy += y, sxx += x * x, sxy += x * y;
    }
    return (k * sxy - sx * sy) / (k * sxx - sx * sx);
}

renderer::Render render_tessellated(scene::Scene s, int segments, scene::Shading shading) {
    const scene::TessellatedSphere ts{Vec3::Zero(), 1.0, segments, segments / 2};
    test::add_mesh(s, scene::uv_sphere_mesh(ts), 0, ts);
    renderer::RenderOptions o;
    o.shading = shading;
    return renderer::render(s, o);
}

Vec3 direction(double longitude_deg, double latitude_deg) {
    const double lo = longitude_deg * std::numbers::pi / 180,
                 la = latitude_deg * std::numbers::pi / 180;
    return {std::cos(la) * std::sin(lo), std::sin(la), std::cos(la) * std::cos(lo)};
}

}  // namespace

TEST_CASE("convergence: against the analytic sphere, flat falls as O(1/N) and Phong as O(1/N²)") {
    scene::Scene base = sphere_scene(11);
    base.lights.push_back(test::directional_light(Vec3(-1, -0.6, -1), Color::Constant(0.9)));
    base.lights.push_back(test::point_light(Vec3(3, 2, 4), Color::Constant(20),
                                            scene::AttenuationModel::inverse_square));
    scene::Scene analytic = base;
    test::add_sphere(analytic, Vec3::Zero(), 1.0, 0);
    const renderer::Render reference = renderer::render(analytic);

    const std::vector<double> levels = {8, 16, 32, 64, 128};
    std::vector<double> flat, phong;
    for (double n : levels) {
        flat.push_back(
            compare(render_tessellated(base, int(n), scene::Shading::flat), reference).mean);
        phong.push_back(
            compare(render_tessellated(base, int(n), scene::Shading::phong), reference).mean);
        INFO("N " << n << " flat " << flat.back() << " phong " << phong.back());
        CHECK(phong.back() < flat.back());
    }
    const double flat_slope = fitted_slope(levels, flat), phong_slope = fitted_slope(levels, phong);
    INFO("flat slope " << flat_slope << ", phong slope " << phong_slope);
    CHECK(flat_slope == Approx(-1.0).margin(0.3));
    CHECK(phong_slope == Approx(-2.0).margin(0.3));
}

TEST_CASE("convergence: Gouraud misses a highlight inside one triangle, Phong catches it") {
    // A sharp highlight (m = 200, half width ≈ 2.4° of normal) centred at a
    // normal 7° east and 5° north of the view axis: never on a vertex of the
    // 45°, 22.5° or 11.25° grids below.
    scene::Scene base = sphere_scene(200);
    const Vec3 peak_normal = direction(7, 5);
    const Vec3 V = (base.camera.position - peak_normal).normalized();
    const Vec3 L = 2 * peak_normal.dot(V) * peak_normal - V;  // mirror V about the normal
    base.lights.push_back(test::directional_light(-L, Color::Ones()));
    scene::Scene analytic = base;
    test::add_sphere(analytic, Vec3::Zero(), 1.0, 0);
    const renderer::Render reference = renderer::render(analytic);
    const double peak = 0.3;  // ks·Ip: the highlight's height
    // N = 16 and 32: cells of 22.5° and 11.25°, every vertex ≥ 4° of normal
    // from the peak, where (cos 8°)^200 < 0.15 of it: Gouraud loses nearly the
    // whole highlight while Phong's interpolated normals find it.
    double last_gouraud = 0;
    for (int n : {16, 32}) {
        const Errors g = compare(render_tessellated(base, n, scene::Shading::gouraud), reference);
        const Errors p = compare(render_tessellated(base, n, scene::Shading::phong), reference);
        INFO("N " << n << " gouraud max " << g.max << " phong max " << p.max);
        CHECK(g.max > 0.8 * peak);
        CHECK(p.max < 0.3 * g.max);
        last_gouraud = g.max;
    }
    // N = 64: a vertex lies 1.5° from the peak and Gouraud starts to see it.
    const Errors g64 = compare(render_tessellated(base, 64, scene::Shading::gouraud), reference);
    INFO("N 64 gouraud max " << g64.max);
    CHECK(g64.max < 0.75 * last_gouraud);
}
