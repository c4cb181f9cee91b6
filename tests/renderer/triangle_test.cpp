// The ray tracer's watertight triangle test: it agrees with Möller–Trumbore
// where both are well conditioned, leaves no crack along shared edges, and
// reports no hit off the triangle for rays in or near its plane.
#include "renderer/raytrace/triangle.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "moller_trumbore.h"
#include "scene/tessellate.h"

using namespace shadecheck;
using renderer::Ray;
using renderer::raytrace::intersect_triangle_watertight;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Vec3 random_unit(std::mt19937& rng) {
    std::normal_distribution<double> n(0, 1);
    for (;;) {
        const Vec3 v(n(rng), n(rng), n(rng));
        if (v.norm() > 1e-6) return v.normalized();
    }
}

Vec3 random_point(std::mt19937& rng, double half) {
    std::uniform_real_distribution<double> u(-half, half);
    return {u(rng), u(rng), u(rng)};
}

}  // namespace

TEST_CASE(
    "watertight triangle: t and the weights of vertices 1 and 2 equal Möller–Trumbore's away from "
    "edges") {
    for (int seed = 1; seed <= 4; ++seed) {
        INFO("seed " << seed);
        std::mt19937 rng(seed);
        int hits = 0;
        for (int k = 0; k < 20000; ++k) {
            const Vec3 a = random_point(rng, 1), b = random_point(rng, 1), c = random_point(rng, 1);
            std::uniform_real_distribution<double> u(-0.2, 1.2);
            const Vec3 o = random_point(rng, 4), target = a + u(rng) * (b - a) + u(rng) * (c - a);
            const Ray ray{o, (target - o).normalized()};
            const auto mt = test::intersect_triangle(ray, a, b, c, 0, kInf);
            const auto wt = intersect_triangle_watertight(ray, a, b, c, 0, kInf);
            // Where Möller–Trumbore's answer is within 1e-9 of an edge either may hold.
            if (mt && std::min({mt->b1, mt->b2, 1 - mt->b1 - mt->b2}) < 1e-9) continue;
            REQUIRE(bool(mt) == bool(wt));
            if (!mt) continue;
            ++hits;
            CHECK(wt->t == Approx(mt->t).epsilon(1e-9));
            CHECK(wt->b1 == Approx(mt->b1).margin(1e-9));
            CHECK(wt->b2 == Approx(mt->b2).margin(1e-9));
            // The point at t is the point with those weights.
            const Vec3 P = ray.o + wt->t * ray.d,
                       Q = (1 - wt->b1 - wt->b2) * a + wt->b1 * b + wt->b2 * c;
            CHECK((P - Q).norm() <= 1e-9 * (1 + P.norm()));
        }
        CHECK(hits > 4000);
    }
}

TEST_CASE(
    "watertight triangle: rays through the shared edges and vertices of a closed mesh never slip "
    "through") {
    // From the center of a tessellated sphere, aim at its vertices and at
    // points on its edges: every ray must hit some triangle.
    const scene::TriangleMesh m = scene::uv_sphere_mesh({Vec3(0.1, -0.2, 0.3), 1.3, 37, 19});
    const Vec3 center(0.1, -0.2, 0.3);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0, 1);
    auto hit_any = [&](const Ray& ray) {
        for (const auto& t : m.triangles)
            if (intersect_triangle_watertight(ray, m.positions[t[0]], m.positions[t[1]],
                                              m.positions[t[2]], 0, kInf))
                return true;
        return false;
    };
    int rays = 0;
    for (const auto& t : m.triangles) {
        for (int e = 0; e < 3; ++e) {
            const Vec3 &p = m.positions[t[std::size_t(e)]],
                       &q = m.positions[t[std::size_t((e + 1) % 3)]];
            for (const Vec3& target : {p, Vec3(p + u(rng) * (q - p)), Vec3(0.5 * (p + q))}) {
                INFO("target " << target.transpose());
                REQUIRE(hit_any({center, (target - center).normalized()}));
                ++rays;
            }
        }
    }
    CHECK(rays == 9 * int(m.triangles.size()));
}

TEST_CASE(
    "watertight triangle: a ray in the triangle's plane is a miss, and a near-grazing hit stays on "
    "the triangle") {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(0, 1);
    int grazing_hits = 0;
    for (int k = 0; k < 20000; ++k) {
        const Vec3 a = random_point(rng, 1), b = random_point(rng, 1), c = random_point(rng, 1);
        const Vec3 n = (b - a).cross(c - a).normalized();
        // Through a point of the triangle (or just outside it), in its plane.
        const Vec3 target = a + (2 * u(rng) - 0.5) * (b - a) + (2 * u(rng) - 0.5) * (c - a);
        Vec3 in_plane = random_unit(rng);
        in_plane = (in_plane - in_plane.dot(n) * n).normalized();
        CHECK_FALSE(
            intersect_triangle_watertight({target - 3 * in_plane, in_plane}, a, b, c, 0, kInf));
        // Tilted out of the plane by a small angle: a hit must lie on the triangle.
        const double angle = std::pow(10.0, -12 + 10 * u(rng));
        const Vec3 d = (in_plane + angle * n).normalized();
        const Ray ray{target - 3 * d, d};
        if (const auto h = intersect_triangle_watertight(ray, a, b, c, 0, kInf)) {
            ++grazing_hits;
            INFO("angle " << angle << " b1 " << h->b1 << " b2 " << h->b2);
            CHECK(h->b1 >= 0);
            CHECK(h->b2 >= 0);
            CHECK(h->b1 + h->b2 <= 1 + 1e-15);
            const Vec3 P = ray.o + h->t * ray.d;
            const Vec3 lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
            CHECK(((P.array() >= lo.array() - 1e-9) && (P.array() <= hi.array() + 1e-9)).all());
        }
    }
    CHECK(grazing_hits > 1000);
}

TEST_CASE("watertight triangle: zero-area and non-finite triangles are never hit") {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const Ray ray{Vec3(0.2, 0.1, 5), Vec3(0, 0, -1)};
    const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
    CHECK(intersect_triangle_watertight(ray, a, b, c, 0, kInf));
    CHECK_FALSE(intersect_triangle_watertight(ray, a, a, c, 0, kInf));
    CHECK_FALSE(intersect_triangle_watertight(ray, a, b, Vec3(2, 0, 0), 0, kInf));
    CHECK_FALSE(intersect_triangle_watertight(ray, Vec3(nan, 0, 0), b, c, 0, kInf));
    CHECK_FALSE(intersect_triangle_watertight(ray, a, Vec3(kInf, 0, 0), c, 0, kInf));
    CHECK_FALSE(intersect_triangle_watertight(ray, a, b, Vec3(0, -kInf, 0), 0, kInf));
    CHECK_FALSE(intersect_triangle_watertight({ray.o, Vec3::Zero()}, a, b, c, 0, kInf));
}
