// The BVH against brute force: every query must give what testing every
// primitive gives, on random soups with degenerate and non-finite triangles,
// ellipsoids, axis-aligned and in-plane rays, and rays leaving a surface.
#include "renderer/raytrace/bvh.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "renderer/raytrace/triangle.h"
#include "test_scenes.h"

using namespace shadecheck;
using renderer::Ray;
using renderer::raytrace::Bvh;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct BruteHit {
    std::uint32_t primitive = renderer::kNoPrimitive;
    double t = kInf, b1 = 0, b2 = 0;
    int hits = 0;  ///< primitives hit in the interval (brute_force only)
};

/// Tests every primitive but `skip` with the BVH's own primitive tests
/// (watertight triangles, SphereGeometry): the nearest hit in (t_min, t_max),
/// the first in World order among equal t, and how many primitives are hit.
BruteHit brute_force(const renderer::World& w, const Ray& ray, double t_min, double t_max,
                     std::uint32_t skip = renderer::kNoPrimitive) {
    BruteHit best;
    auto take = [&](std::uint32_t primitive, double t, double b1, double b2) {
        ++best.hits;
        if (t < best.t) best = {primitive, t, b1, b2, best.hits};
    };
    for (const auto& m : w.meshes())
        for (std::uint32_t k = 0; k < m.mesh.triangle_count(); ++k) {
            if (m.first_primitive + k == skip) continue;
            const auto& tri = m.mesh.triangles[k];
            const auto& p = m.mesh.positions;
            if (auto h = renderer::raytrace::intersect_triangle_watertight(
                    ray, p[tri[0]], p[tri[1]], p[tri[2]], t_min, t_max))
                take(m.first_primitive + k, h->t, h->b1, h->b2);
        }
    for (const auto& s : w.spheres()) {
        if (s.primitive == skip) continue;
        if (auto t = s.geometry.intersect(ray, t_min, t_max)) take(s.primitive, *t, 0, 0);
    }
    return best;
}

/// The hit of one primitive alone, t in (t_min, ∞).
BruteHit hit_of(const renderer::World& w, std::uint32_t primitive, const Ray& ray, double t_min) {
    const renderer::PrimitiveRef ref = w.resolve(primitive);
    if (ref.sphere) {
        if (auto t = ref.sphere->geometry.intersect(ray, t_min, kInf)) return {primitive, *t, 0, 0};
        return {};
    }
    const auto& tri = ref.mesh->mesh.triangles[ref.triangle];
    const auto& p = ref.mesh->mesh.positions;
    if (auto h = renderer::raytrace::intersect_triangle_watertight(ray, p[tri[0]], p[tri[1]],
                                                                   p[tri[2]], t_min, kInf))
        return {primitive, h->t, h->b1, h->b2};
    return {};
}

bool close_rel(double a, double b, double rel) {
    return std::abs(a - b) <= rel * std::max(std::abs(a), std::abs(b));
}

/// Checks closest_hit and any_hit (with and without skipping the nearest
/// primitive) against brute force for one ray; returns whether it hit.
bool check_ray(const renderer::World& w, const Bvh& bvh, const Ray& ray, double t_min,
               double t_max) {
    INFO("ray o " << ray.o.transpose() << " d " << ray.d.transpose() << " t in (" << t_min << ", "
                  << t_max << ")");
    const BruteHit ref = brute_force(w, ray, t_min, t_max);
    const bool expect = ref.primitive != renderer::kNoPrimitive;
    const auto got = bvh.closest_hit(ray, t_min, t_max);
    REQUIRE(bool(got) == expect);
    REQUIRE(bvh.any_hit(ray, t_min, t_max) == expect);
    if (!expect) return false;
    INFO("brute force: primitive " << ref.primitive << " t " << ref.t << "; bvh: " << got->primitive
                                   << " t " << got->t);
    REQUIRE(close_rel(got->t, ref.t, 1e-9));
    if (got->primitive != ref.primitive) {
        // A tie (a shared edge, coincident triangles): the BVH's hit must be real.
        const BruteHit own = hit_of(w, got->primitive, ray, t_min);
        REQUIRE(own.primitive == got->primitive);
        REQUIRE(close_rel(own.t, ref.t, 1e-9));
    } else {
        CHECK(got->t == ref.t);
        CHECK(got->b1 == ref.b1);
        CHECK(got->b2 == ref.b2);
    }
    REQUIRE(bvh.any_hit(ray, t_min, t_max, ref.primitive) == (ref.hits > 1));
    return true;
}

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

/// A soup of `count` triangles in [−1, 1]³: ordinary ones of every size, fans
/// sharing edges, zero-area ones (repeated or collinear vertices) and
/// triangles with an edge on the plane z = 0 (for in-plane rays).
scene::TriangleMesh random_soup(std::mt19937& rng, int count) {
    std::uniform_real_distribution<double> u(0, 1);
    scene::TriangleMesh m;
    auto add = [&m](const Vec3& a, const Vec3& b, const Vec3& c) {
        const auto k = std::uint32_t(m.positions.size());
        m.positions.insert(m.positions.end(), {a, b, c});
        m.triangles.push_back({k, k + 1, k + 2});
    };
    for (int k = 0; k < count; ++k) {
        const double kind = u(rng);
        const Vec3 c = random_point(rng, 1.0);
        const double size = std::pow(10.0, -2.0 + 2.0 * u(rng));
        const Vec3 a = c + size * random_unit(rng), b = c + size * random_unit(rng);
        if (kind < 0.6) {
            add(a, b, c + size * random_unit(rng));
        } else if (kind < 0.7 && !m.triangles.empty()) {
            // A fan: shares the previous triangle's edge (1, 2).
            const auto prev = m.triangles.back();
            m.positions.push_back(m.positions[prev[1]] + size * random_unit(rng));
            m.triangles.push_back({prev[2], prev[1], std::uint32_t(m.positions.size() - 1)});
        } else if (kind < 0.75) {
            add(a, a, b);  // repeated vertex
        } else if (kind < 0.8) {
            add(a, b, a + u(rng) * (b - a));  // collinear
        } else if (kind < 0.83) {
            add(c, c, c);  // a point
        } else {
            add(Vec3(a.x(), a.y(), 0), Vec3(b.x(), b.y(), 0),
                Vec3(c.x(), c.y(), std::abs(c.z()) + 0.01));
        }
    }
    return m;
}

/// A random world: a soup, the same soup again through a non-uniform scale
/// and rotation, a mesh with NaN and ±∞ vertices, and spheres (some of them
/// ellipsoids). `triangles` of the soup, `spheres` spheres.
scene::Scene random_scene(std::mt19937& rng, int triangles, int spheres) {
    scene::Scene s = test::empty_scene(8, 8);
    const int mat = test::add_material(s, 0.1, 0.8, 0.2, 10);
    const scene::TriangleMesh soup = random_soup(rng, triangles);
    test::add_mesh(s, soup, mat);
    test::add_mesh(s, random_soup(rng, triangles / 4 + 1), mat).world_from_object =
        Eigen::Translation3d(0.3, -0.2, 0.1) * Eigen::AngleAxisd(0.7, random_unit(rng)) *
        Eigen::Scaling(1.7, 0.4, 1.1);
    scene::TriangleMesh bad;
    bad.positions = {Vec3(kNaN, 0, 0),  Vec3(0, 1, 0),   Vec3(1, 0, 0),   Vec3(0, kInf, 0),
                     Vec3(-kInf, 0, 0), Vec3(0, 0, 0.5), Vec3(1, 1, 0.5), Vec3(0, 1, 0.5)};
    bad.triangles = {{0, 1, 2}, {3, 1, 2}, {4, 5, 6}, {5, 6, 7}, {0, 3, 4}};
    test::add_mesh(s, bad, mat);
    std::uniform_real_distribution<double> u(0, 1);
    for (int k = 0; k < spheres; ++k) {
        scene::Object& o = test::add_sphere(s, random_point(rng, 1.0), 0.05 + 0.4 * u(rng), mat);
        if (k % 2)
            o.world_from_object = Eigen::AngleAxisd(u(rng) * 3, random_unit(rng)) *
                                  Eigen::Scaling(0.3 + u(rng), 0.3 + u(rng), 0.3 + u(rng));
    }
    return s;
}

/// A random ray of one of several kinds, with its interval.
struct RayQuery {
    Ray ray;
    double t_min, t_max;
};

RayQuery random_query(std::mt19937& rng) {
    std::uniform_real_distribution<double> u(0, 1);
    std::uniform_int_distribution<int> kind(0, 3), axis(0, 2);
    Ray r{random_point(rng, 3.0), random_unit(rng)};
    switch (kind(rng)) {
        case 1:  // from outside, aimed into the soup
            r.d = (random_point(rng, 1.0) - r.o).normalized();
            break;
        case 2: {  // along an axis; the other components are +0 or −0
            const int a = axis(rng);
            r.d = Vec3(u(rng) < 0.5 ? 0.0 : -0.0, u(rng) < 0.5 ? 0.0 : -0.0,
                       u(rng) < 0.5 ? 0.0 : -0.0);
            r.d[a] = u(rng) < 0.5 ? 1 : -1;
            break;
        }
        case 3:  // in the plane z = 0, where triangles have edges and boxes have faces
            r.o.z() = 0;
            r.d.z() = u(rng) < 0.5 ? 0.0 : -0.0;
            r.d.normalize();
            break;
        default:
            break;
    }
    const double t_min = u(rng) < 0.5 ? 0.0 : u(rng);
    const double t_max = u(rng) < 0.5 ? kInf : t_min + 4 * u(rng);
    return {r, t_min, t_max};
}

}  // namespace

TEST_CASE("bvh: closest_hit and any_hit equal brute force on random soups and random rays") {
    for (int seed = 1; seed <= 6; ++seed) {
        INFO("seed " << seed);
        std::mt19937 rng(seed);
        const scene::Scene s = random_scene(rng, 50 + 40 * seed, 1 + seed % 5);
        const renderer::World w(s, scene::Shading::phong);
        const Bvh bvh(w);
        const auto st = bvh.stats();
        CHECK(st.skipped == 4);  // the four triangles with a non-finite vertex
        CHECK(st.primitives + st.skipped == w.primitive_count());
        CHECK(st.nodes == 2 * st.leaves - 1);
        CHECK(st.max_depth < 128);
        int hits = 0;
        for (int k = 0; k < 1500; ++k) {
            const RayQuery q = random_query(rng);
            hits += check_ray(w, bvh, q.ray, q.t_min, q.t_max);
        }
        CHECK(hits > 150);  // the rays must test something
    }
}

TEST_CASE("bvh: worlds far below and far above float's range agree with brute force") {
    // Float bounds become subnormal (moved to 0 or FLT_MIN), or overflow to
    // ±FLT_MAX and ±∞; the boxes must still contain their primitives.
    for (double scale : {1e-39, 1e-20, 1e20, 1e40, 1e80}) {
        INFO("scale " << scale);
        std::mt19937 rng(31);
        scene::Scene s = random_scene(rng, 200, 3);
        for (scene::Object& o : s.objects)
            o.world_from_object = Eigen::Scaling(scale) * o.world_from_object;
        const renderer::World w(s, scene::Shading::phong);
        const Bvh bvh(w);
        int hits = 0;
        for (int k = 0; k < 600; ++k) {
            const RayQuery q = random_query(rng);
            hits += check_ray(w, bvh, {scale * q.ray.o, q.ray.d}, scale * q.t_min, scale * q.t_max);
        }
        CHECK(hits > 100);
    }
}

TEST_CASE(
    "bvh: rays leaving a surface agree with brute force, and any_hit skips the start primitive") {
    for (int seed = 21; seed <= 23; ++seed) {
        INFO("seed " << seed);
        std::mt19937 rng(seed);
        std::uniform_real_distribution<double> u(0, 1);
        const scene::Scene s = random_scene(rng, 300, 4);
        const renderer::World w(s, scene::Shading::phong);
        const Bvh bvh(w);
        for (int k = 0; k < 600; ++k) {
            // Start at a random point of a random primitive (the soup or a sphere).
            const Ray probe{random_point(rng, 3.0), random_unit(rng)};
            const BruteHit start = brute_force(w, probe, 0, kInf);
            if (start.primitive == renderer::kNoPrimitive) continue;
            const Ray r{probe.o + start.t * probe.d, random_unit(rng)};
            check_ray(w, bvh, r, 0, kInf);
            check_ray(w, bvh, r, 1e-9, kInf);
            const bool other = brute_force(w, r, 0, kInf, start.primitive).hits > 0;
            REQUIRE(bvh.any_hit(r, 0, kInf, start.primitive) == other);
        }
    }
}

TEST_CASE("bvh: rays in a triangle's plane agree with brute force") {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0, 1);
    const scene::Scene s = random_scene(rng, 400, 2);
    const renderer::World w(s, scene::Shading::phong);
    const Bvh bvh(w);
    const auto& m = w.meshes()[0].mesh;
    for (std::size_t k = 0; k < m.triangle_count(); ++k) {
        const auto& tri = m.triangles[k];
        const Vec3 &a = m.positions[tri[0]], &b = m.positions[tri[1]], &c = m.positions[tri[2]];
        // Along an edge, and across the triangle from outside it, in its plane.
        check_ray(w, bvh, {a - (b - a), (b - a).normalized()}, 0, kInf);
        const Vec3 inside = a + 0.3 * (b - a) + 0.3 * (c - a);
        const Vec3 dir = (inside - a).normalized();
        if (dir.allFinite()) check_ray(w, bvh, {a - 2 * dir, dir}, 0, kInf);
    }
}

TEST_CASE("bvh: of nearly coincident layers the nearest is found, from either side") {
    // 48 parallel sheets 1e-6 apart (relative gap ~2e-7 ≫ the 1e-9 tie
    // tolerance, yet comparable to float bounds): pruning a sibling whose box
    // starts a hair before the best hit so far would return a farther sheet.
    std::mt19937 rng(17);
    std::uniform_real_distribution<double> u(-1, 1);
    scene::Scene s = test::empty_scene(8, 8);
    const int mat = test::add_material(s, 0.1, 0.8, 0.2, 10);
    scene::TriangleMesh m;
    std::vector<int> order(48);
    for (int k = 0; k < 48; ++k) order[std::size_t(k)] = k;
    std::shuffle(order.begin(), order.end(), rng);
    for (int k : order) {
        const double z = 1.0 + 1e-6 * k;
        const auto v = std::uint32_t(m.positions.size());
        for (const Vec2& c : {Vec2(-2, -2), Vec2(2, -2), Vec2(2, 2), Vec2(-2, 2)})
            m.positions.push_back(Vec3(c.x() + 1e-3 * u(rng), c.y() + 1e-3 * u(rng), z));
        m.triangles.push_back({v, v + 1, v + 2});
        m.triangles.push_back({v, v + 2, v + 3});
    }
    test::add_mesh(s, m, mat);
    const renderer::World w(s, scene::Shading::phong);
    const Bvh bvh(w);
    for (int k = 0; k < 2000; ++k) {
        const double side = k % 2 ? 1 : -1;
        const Vec3 o(u(rng), u(rng), 1 + side * 4);
        const Vec3 target(u(rng), u(rng), 1);
        REQUIRE(check_ray(w, bvh, {o, (target - o).normalized()}, 0, kInf));
    }
}

TEST_CASE("bvh: rays through a triangle's vertex at the corner of its box agree with brute force") {
    // A lone triangle (its box is the root) with vertex 0 at the box's low
    // corner and vertex 1 at its high corner, all coordinates exact in float.
    // A ray aimed at a corner, entering the box along x and z as it leaves
    // along y, meets the box in that one point, which rounding alone could
    // make empty.
    std::mt19937 rng(23);
    std::uniform_int_distribution<int> q(1, 64);
    std::uniform_real_distribution<double> u(0.2, 1);
    int hits = 0;
    for (int k = 0; k < 64; ++k) {
        scene::Scene s = test::empty_scene(8, 8);
        const int mat = test::add_material(s, 0.1, 0.8, 0.2, 10);
        const Vec3 c(q(rng) / 16.0, q(rng) / 16.0, q(rng) / 16.0);
        const Vec3 e1(q(rng) / 64.0, q(rng) / 64.0, q(rng) / 64.0);
        const Vec3 e2(q(rng) / 128.0, q(rng) / 128.0, q(rng) / 128.0);
        scene::TriangleMesh m;
        m.positions = {c, c + e1 + e2, c + e2};
        m.triangles = {{0, 1, 2}};
        test::add_mesh(s, m, mat);
        const renderer::World w(s, scene::Shading::phong);
        const Bvh bvh(w);
        for (int corner = 0; corner < 2; ++corner) {
            const Vec3 v = m.positions[std::size_t(corner)];
            const double sign = corner == 0 ? -1 : 1;
            for (int r = 0; r < 40; ++r) {
                const Vec3 o = v + sign * Vec3(u(rng), -0.01 * u(rng), u(rng));
                hits += check_ray(w, bvh, {o, (v - o).normalized()}, 0, kInf);
            }
        }
    }
    CHECK(hits > 100);
}

TEST_CASE("bvh: an empty world has no nodes and no hits") {
    const scene::Scene s = test::empty_scene(4, 4);
    const renderer::World w(s, scene::Shading::phong);
    const Bvh bvh(w);
    CHECK(bvh.stats().nodes == 0);
    CHECK(bvh.stats().primitives == 0);
    const Ray r{Vec3(0, 0, 5), Vec3(0, 0, -1)};
    CHECK_FALSE(bvh.closest_hit(r, 0, kInf));
    CHECK_FALSE(bvh.any_hit(r, 0, kInf));
}

TEST_CASE("bvh: a single triangle or a single sphere is hit where brute force hits it") {
    std::mt19937 rng(3);
    for (bool sphere : {false, true}) {
        scene::Scene s = test::empty_scene(4, 4);
        const int mat = test::add_material(s, 0.1, 0.8, 0.2, 10);
        if (sphere) {
            test::add_sphere(s, Vec3(0.2, 0.1, 0), 0.7, mat).world_from_object =
                Eigen::Scaling(1.0, 2.0, 0.5);
        } else {
            scene::TriangleMesh m;
            m.positions = {Vec3(-1, -1, 0), Vec3(1, -1, 0), Vec3(0, 1, 0)};
            m.triangles = {{0, 1, 2}};
            test::add_mesh(s, m, mat);
        }
        const renderer::World w(s, scene::Shading::phong);
        const Bvh bvh(w);
        CHECK(bvh.stats().nodes == 1);
        const auto hit = bvh.closest_hit({Vec3(0, 0, 5), Vec3(0, 0, -1)}, 0, kInf);
        REQUIRE(hit);
        CHECK(hit->primitive == 0);
        // The ellipsoid ((x−0.2)/0.7)² + ((y−0.2)/1.4)² + (z/0.35)² = 1 at x = y = 0.
        const double z = 0.35 * std::sqrt(1 - std::pow(0.2 / 0.7, 2) - std::pow(0.2 / 1.4, 2));
        CHECK(hit->t == Approx(sphere ? 5 - z : 5).epsilon(1e-12));
        CHECK_FALSE(bvh.any_hit({Vec3(0, 0, 5), Vec3(0, 0, -1)}, 0, kInf, 0));  // skipped
        int hits = 0;
        for (int k = 0; k < 2000; ++k) {
            const Vec3 o = random_point(rng, 3.0);
            hits += check_ray(w, bvh, {o, (random_point(rng, 1.0) - o).normalized()}, 0, kInf);
        }
        CHECK(hits > 300);
    }
}

TEST_CASE("bvh: non-finite rays and empty intervals miss") {
    std::mt19937 rng(5);
    const scene::Scene s = random_scene(rng, 200, 2);
    const renderer::World w(s, scene::Shading::phong);
    const Bvh bvh(w);
    const Ray down{Vec3(0, 0, 5), Vec3(0, 0, -1)};
    CHECK_FALSE(bvh.closest_hit({Vec3(kNaN, 0, 5), down.d}, 0, kInf));
    CHECK_FALSE(bvh.closest_hit({down.o, Vec3(0, kInf, -1)}, 0, kInf));
    CHECK_FALSE(bvh.closest_hit(down, 2, 2));
    CHECK_FALSE(bvh.closest_hit(down, kNaN, kInf));
    CHECK_FALSE(bvh.any_hit(down, 3, 1));
}

TEST_CASE("bvh: a 100k-triangle soup agrees with brute force on a subset of rays") {
    std::mt19937 rng(99);
    scene::Scene s = test::empty_scene(8, 8);
    const int mat = test::add_material(s, 0.1, 0.8, 0.2, 10);
    std::uniform_real_distribution<double> u(0, 1);
    scene::TriangleMesh m;
    for (std::uint32_t k = 0; k < 100000; ++k) {
        const Vec3 c = random_point(rng, 1.0);
        for (int v = 0; v < 3; ++v) m.positions.push_back(c + 0.03 * random_unit(rng));
        m.triangles.push_back({3 * k, 3 * k + 1, 3 * k + 2});
    }
    test::add_mesh(s, std::move(m), mat);
    const renderer::World w(s, scene::Shading::phong);
    const Bvh bvh(w);
    const auto st = bvh.stats();
    INFO("nodes " << st.nodes << " leaves " << st.leaves << " depth " << st.max_depth);
    CHECK(st.primitives == 100000);
    CHECK(st.leaves >= 100000 / 4);
    CHECK(st.max_depth < 64);
    int hits = 0;
    for (int k = 0; k < 60; ++k) {
        RayQuery q = random_query(rng);
        if (k % 2) q.ray.d = (random_point(rng, 1.0) - q.ray.o).normalized();  // into the soup
        hits += check_ray(w, bvh, q.ray, q.t_min, q.t_max);
    }
    CHECK(hits > 15);
}
