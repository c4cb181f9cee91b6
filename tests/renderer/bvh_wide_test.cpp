// The 4-wide BVH's float box test against brute force where rounding could
// cull a box that holds a hit: flat boxes (axis-aligned sheets with
// float-exact coordinates, whose boxes have no extent on one axis), boxes of
// no extent at all (points, axis-aligned segments), rays along the axes, rays
// starting on box faces or just off them, rays through shared edges and
// vertices and rays running in a sheet's plane. Each query must give what testing every
// triangle gives: the same nearest t bit for bit, the same triangle (on an
// exact tie, one that is itself hit at that t) with the same barycentric
// weights, and the same occlusion, with and without skipping a triangle.
#include <bit>
#include <catch2/catch.hpp>
#include <cstdint>
#include <limits>
#include <random>

#include "renderer/raytrace/bvh.h"
#include "renderer/raytrace/triangle.h"
#include "test_scenes.h"

using namespace shadecheck;
using renderer::Ray;
using renderer::raytrace::Bvh;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Brute {
    std::uint32_t primitive = renderer::kNoPrimitive;
    double t = kInf, b1 = 0, b2 = 0;
    int hits = 0;  ///< triangles hit in the interval
};

/// The watertight test on every triangle of every mesh but `skip`: the
/// nearest hit (the first in World order among equal t) and the hit count.
Brute brute_force(const renderer::World& w, const Ray& ray, double t_min, double t_max,
                  std::uint32_t skip = renderer::kNoPrimitive) {
    Brute best;
    const renderer::raytrace::TriangleRay tri_ray(ray);
    for (const auto& m : w.meshes())
        for (std::uint32_t k = 0; k < m.mesh.triangle_count(); ++k) {
            if (m.first_primitive + k == skip) continue;
            const auto& tri = m.mesh.triangles[k];
            const auto& p = m.mesh.positions;
            const auto h = tri_ray.intersect(p[tri[0]], p[tri[1]], p[tri[2]], t_min, t_max);
            if (!h) continue;
            ++best.hits;
            if (h->t < best.t) best = {m.first_primitive + k, h->t, h->b1, h->b2, best.hits};
        }
    return best;
}

std::uint64_t bits(double x) {
    return std::bit_cast<std::uint64_t>(x);
}

/// What the test saw: rays, those with a hit, exact ties between triangles,
/// and rays whose boxes were tested in float.
struct Tally {
    int rays = 0, hits = 0, ties = 0, float_rays = 0;
};

void check_ray(const renderer::World& w, const Bvh& bvh, const Ray& ray, double t_min, double t_max,
               Tally& tally) {
    INFO("ray o " << ray.o.transpose() << " d " << ray.d.transpose() << " t in (" << t_min << ", "
                  << t_max << ")");
    ++tally.rays;
    tally.float_rays += bvh.float_boxes(ray, t_min);
    const Brute ref = brute_force(w, ray, t_min, t_max);
    const auto got = bvh.closest_hit(ray, t_min, t_max);
    REQUIRE(bool(got) == (ref.hits > 0));
    REQUIRE(bvh.any_hit(ray, t_min, t_max) == (ref.hits > 0));
    if (!got) return;
    ++tally.hits;
    INFO("brute force: triangle " << ref.primitive << " t " << ref.t << "; bvh: triangle "
                                  << got->primitive << " t " << got->t);
    REQUIRE(bits(got->t) == bits(ref.t));
    if (got->primitive != ref.primitive) {
        // Two triangles hit at the very same t (a shared edge or vertex): the
        // BVH's must be one of them, with its own weights.
        ++tally.ties;
        const auto own = brute_force(w, ray, t_min, std::nextafter(ref.t, kInf));
        const renderer::PrimitiveRef r = w.resolve(got->primitive);
        const auto& tri = r.mesh->mesh.triangles[r.triangle];
        const auto& p = r.mesh->mesh.positions;
        const auto h = renderer::raytrace::intersect_triangle_watertight(ray, p[tri[0]], p[tri[1]],
                                                                         p[tri[2]], t_min, t_max);
        REQUIRE(own.hits >= 2);
        REQUIRE(h);
        REQUIRE(bits(h->t) == bits(ref.t));
        CHECK(bits(got->b1) == bits(h->b1));
        CHECK(bits(got->b2) == bits(h->b2));
    } else {
        CHECK(bits(got->b1) == bits(ref.b1));
        CHECK(bits(got->b2) == bits(ref.b2));
    }
    // Occlusion with the nearest triangle skipped (a shadow ray leaving it).
    const bool other = brute_force(w, ray, t_min, t_max, ref.primitive).hits > 0;
    REQUIRE(bvh.any_hit(ray, t_min, t_max, ref.primitive) == other);
}

/// An n×n grid of squares of side `step` (two triangles each, sharing the
/// diagonal and their sides with their neighbours) in the plane normal to
/// `axis` at `level`, from `lo` on the other two axes. With float-exact
/// inputs every box of the grid is flat on `axis`.
void add_sheet(scene::TriangleMesh& m, int axis, double level, double lo, int n, double step) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    const auto first = std::uint32_t(m.positions.size());
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            Vec3 p;
            p[axis] = level;
            p[u] = lo + step * i;
            p[v] = lo + step * j;
            m.positions.push_back(p);
        }
    const auto at = [&](int i, int j) { return first + std::uint32_t(j * (n + 1) + i); };
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
            m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        }
}

/// Three crossing sheets (flat boxes on x, y and z), an axis-aligned box
/// (its own mesh: 12 triangles), and degenerate triangles whose boxes have no
/// extent at all (points) or extent on one axis only (axis-aligned segments),
/// all at multiples of 1/16.
scene::Scene flat_scene() {
    scene::Scene s = test::empty_scene(8, 8);
    const int mat = test::add_material(s, 0.1, 0.8, 0.2, 10);
    scene::TriangleMesh sheets;
    add_sheet(sheets, 2, 0.5, 0, 16, 0.125);
    add_sheet(sheets, 0, 0.75, 0, 8, 0.25);
    add_sheet(sheets, 1, 1.25, 0, 4, 0.5);
    test::add_mesh(s, sheets, mat);
    test::add_box(s, Vec3(0.375, 0.375, 0.875), Vec3(1.625, 1.125, 1.625), mat);
    scene::TriangleMesh degenerate;
    for (int k = 0; k < 24; ++k) {
        const Vec3 p(0.0625 * (k % 5 + 3), 0.0625 * (k % 7 + 2), 0.0625 * (k % 3 + 5));
        const auto v = std::uint32_t(degenerate.positions.size());
        Vec3 q = p;
        q[k % 3] += 0.0625;
        degenerate.positions.insert(degenerate.positions.end(), {p, q});
        // A point (all three corners at p) or a segment (p, q, p).
        degenerate.triangles.push_back(k % 2 ? std::array<std::uint32_t, 3>{v, v, v}
                                             : std::array<std::uint32_t, 3>{v, v + 1, v});
    }
    test::add_mesh(s, degenerate, mat);
    return s;
}

/// A grid coordinate in [−1/8, 17/8] (a multiple of 1/16), or a random one.
double coordinate(std::mt19937& rng) {
    std::uniform_int_distribution<int> k(-2, 34);
    std::uniform_real_distribution<double> u(-0.2, 2.2);
    return rng() % 3 ? k(rng) / 16.0 : u(rng);
}

Vec3 random_unit(std::mt19937& rng) {
    std::normal_distribution<double> n(0, 1);
    for (;;) {
        const Vec3 v(n(rng), n(rng), n(rng));
        if (v.norm() > 1e-6) return v.normalized();
    }
}

/// ±0 at random.
double signed_zero(std::mt19937& rng) {
    return rng() % 2 ? 0.0 : -0.0;
}

}  // namespace

TEST_CASE(
    "bvh: the float box test equals brute force on flat and zero-extent boxes, "
    "axis-parallel rays, rays from box faces and rays through shared edges") {
    const scene::Scene s = flat_scene();
    const renderer::World w(s, scene::Shading::phong);
    const Bvh bvh(w);
    REQUIRE(bvh.stats().wide_nodes > 10);
    std::mt19937 rng(41);
    std::uniform_real_distribution<double> u(0, 1);
    std::uniform_int_distribution<int> axis_of(0, 2);
    Tally axis, face, near, edge, plane, vertex;
    for (int k = 0; k < 800; ++k) {
        {
            // Along an axis (the other components ±0), from outside or inside,
            // on grid lines: in the planes of box faces.
            const int a = axis_of(rng);
            Vec3 o(coordinate(rng), coordinate(rng), coordinate(rng));
            Vec3 d(signed_zero(rng), signed_zero(rng), signed_zero(rng));
            d[a] = rng() % 2 ? 1 : -1;
            if (rng() % 2) o[a] = d[a] > 0 ? -1 : 3;
            check_ray(w, bvh, {o, d}, 0, kInf, axis);
        }
        {
            // From a point of a sheet (on the face of its flat boxes), or of
            // the box's face z = 0.875, in a random direction.
            Vec3 o(coordinate(rng), coordinate(rng), 0.5);
            if (rng() % 2) o = Vec3(0.375 + 1.25 * u(rng), 0.375 + 0.75 * u(rng), 0.875);
            const Ray r{o, random_unit(rng)};
            check_ray(w, bvh, r, 0, kInf, face);
            check_ray(w, bvh, r, 1e-9, kInf, face);
        }
        {
            // From just off the z sheet (2^-24 to 2^-8 away), towards it: the
            // box test's rounding is then a large part of the distance.
            std::uniform_int_distribution<int> e(8, 24);
            const double side = rng() % 2 ? 1 : -1;
            const Vec3 o(coordinate(rng), coordinate(rng), 0.5 + side * std::ldexp(1.0, -e(rng)));
            Vec3 d = random_unit(rng);
            d.z() = -side * std::abs(d.z());
            check_ray(w, bvh, {o, d}, 0, kInf, near);
        }
        {
            // Through a point of a shared edge of the z sheet: a side (x or y on
            // the grid) or a square's diagonal.
            const double i = std::floor(16 * u(rng)) / 8, f = u(rng) * 0.125;
            Vec3 target(i, i + f, 0.5);
            if (rng() % 3 == 0) target = Vec3(i + f, i, 0.5);
            if (rng() % 3 == 0) target = Vec3(i + f, std::floor(16 * u(rng)) / 8 + f, 0.5);
            const Vec3 o = target + (1 + 2 * u(rng)) * random_unit(rng);
            check_ray(w, bvh, {o, (target - o).normalized()}, 0, kInf, edge);
        }
        {
            // In the plane z = 0.5 (d.z = ±0), along a grid line or across it:
            // grazing every triangle of the sheet edge-on.
            const double y = rng() % 2 ? std::floor(17 * u(rng)) / 8 : 2 * u(rng);
            const Vec3 o(-0.5, y, 0.5);
            const Vec3 d(1, rng() % 2 ? signed_zero(rng) : u(rng) - 0.5, signed_zero(rng));
            check_ray(w, bvh, {o, d.normalized()}, 0, kInf, plane);
        }
        {
            // At a grid vertex (shared by six triangles) or at a degenerate
            // triangle's point, from anywhere.
            Vec3 target(std::floor(17 * u(rng)) / 8, std::floor(17 * u(rng)) / 8, 0.5);
            if (rng() % 4 == 0) {
                const int j = int(rng() % 24);
                target = Vec3(0.0625 * (j % 5 + 3), 0.0625 * (j % 7 + 2), 0.0625 * (j % 3 + 5));
            }
            const Vec3 o = target + (0.5 + 2 * u(rng)) * random_unit(rng);
            check_ray(w, bvh, {o, (target - o).normalized()}, 0, kInf, vertex);
        }
    }
    const Tally* all[] = {&axis, &face, &near, &edge, &plane, &vertex};
    const char* names[] = {"axis", "face", "near", "edge", "plane", "vertex"};
    for (int k = 0; k < 6; ++k) {
        INFO(names[k] << ": " << all[k]->rays << " rays, " << all[k]->hits << " hits, "
                      << all[k]->ties << " ties, " << all[k]->float_rays << " in float");
        CHECK(all[k]->hits > all[k]->rays / 4);     // the rays test something
        CHECK(all[k]->float_rays == all[k]->rays);  // and the float box test
    }
    CHECK(edge.ties + vertex.ties > 0);  // exact ties do occur, and are real ones
}

TEST_CASE(
    "bvh: rays the float box test cannot take (t_min < 0, a direction component below "
    "2^-60) equal brute force through the double test") {
    const scene::Scene s = flat_scene();
    const renderer::World w(s, scene::Shading::phong);
    const Bvh bvh(w);
    std::mt19937 rng(43);
    std::uniform_real_distribution<double> u(0, 1);
    Tally tally;
    for (int k = 0; k < 400; ++k) {
        const Vec3 target(coordinate(rng), coordinate(rng), 0.5);
        Vec3 d = random_unit(rng);
        if (k % 2) {
            // From beyond the target, t_min < 0 reaching back to it.
            check_ray(w, bvh, {target + d, d}, -3, kInf, tally);
        } else {
            // A direction component of 1e-19 (below 2^-60, not zero).
            d[k % 3] = (k % 4 ? 1e-19 : -1e-19) * (1 + u(rng));
            check_ray(w, bvh, {target - 2 * d, d}, 0, kInf, tally);
        }
    }
    INFO(tally.rays << " rays, " << tally.hits << " hits");
    CHECK(tally.float_rays == 0);
    CHECK(tally.hits > 100);
}

TEST_CASE("bvh: the float box test equals brute force on flat boxes near float's limits") {
    // Scaled so that the grid's coordinates are tiny (products of the box
    // test near FLT_MIN) or large (still within 2^60): both within the float
    // test's range.
    for (double scale : {0x1p-118, 0x1p-60, 0x1p40, 0x1p55}) {
        INFO("scale " << scale);
        scene::Scene s = flat_scene();
        for (scene::Object& o : s.objects)
            o.world_from_object = Eigen::Scaling(scale) * o.world_from_object;
        const renderer::World w(s, scene::Shading::phong);
        const Bvh bvh(w);
        std::mt19937 rng(47);
        std::uniform_real_distribution<double> u(0, 1);
        Tally tally;
        for (int k = 0; k < 300; ++k) {
            const Vec3 target(coordinate(rng), coordinate(rng), 0.5);
            const Vec3 o = target + (0.5 + 2 * u(rng)) * random_unit(rng);
            check_ray(w, bvh, {scale * o, (target - o).normalized()}, 0, kInf, tally);
            const Ray start{scale * Vec3(coordinate(rng), coordinate(rng), 0.5), random_unit(rng)};
            check_ray(w, bvh, start, 0, kInf, tally);
        }
        INFO(tally.rays << " rays, " << tally.hits << " hits, " << tally.float_rays << " in float");
        CHECK(tally.float_rays == tally.rays);
        CHECK(tally.hits > 150);
    }
}
