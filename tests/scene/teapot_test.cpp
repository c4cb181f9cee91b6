#include "scene/teapot.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "mesh_checks.h"
#include "scene/teapot_data.h"

namespace {

using namespace shadecheck;
using namespace shadecheck::scene;
using Catch::Matchers::WithinAbs;

struct Bounds {
    Vec3 min = Vec3::Constant(1e300), max = Vec3::Constant(-1e300);
};

Bounds bounds(const TriangleMesh& mesh) {
    Bounds b;
    for (const Vec3& p : mesh.positions) {
        b.min = b.min.cwiseMin(p);
        b.max = b.max.cwiseMax(p);
    }
    return b;
}

Vec3 data_point(std::size_t patch, std::size_t k) {
    const auto& p = teapot_data::control_points[teapot_data::patches[patch][k]];
    return {p[0], p[1], p[2]};
}

}  // namespace

TEST_CASE("teapot data: 32 patches of 16 indices into 306 control points", "[teapot][data]") {
    std::set<std::size_t> used;
    for (const auto& patch : teapot_data::patches)
        for (const auto index : patch) {
            REQUIRE(index < teapot_data::point_count);
            used.insert(index);
        }
    // The published set has four points no patch uses (1-based 205, 206, 216, 223:
    // the knob's tiny offsets around its apex).
    REQUIRE(used.size() == teapot_data::point_count - 4);
}

TEST_CASE("teapot data: body, lid and bottom are four copies turned by 90° about the axis",
          "[teapot][data]") {
    // Each group's next patch is this one turned by −90° (rim, body, lid) or
    // +90° (bottom, whose patches run the other way round) about the data's Z axis.
    const std::pair<std::size_t, double> groups[] = {{0, -1},  {4, -1},  {8, -1},
                                                     {20, -1}, {24, -1}, {28, +1}};
    for (const auto& [first, turn] : groups)
        for (std::size_t i = 0; i < 4; ++i) {
            const std::size_t patch = first + i, next = first + (i + 1) % 4;
            INFO("patch " << patch << " → " << next);
            for (std::size_t k = 0; k < 16; ++k) {
                const Vec3 p = data_point(patch, k), q = data_point(next, k);
                const Vec3 turned(-turn * p.y(), turn * p.x(), p.z());
                REQUIRE((turned - q).norm() < 1e-12);
            }
        }
}

TEST_CASE("teapot data: handle and spout patches come in mirror pairs about the y = 0 plane",
          "[teapot][data]") {
    for (const std::size_t first : {12u, 14u, 16u, 18u}) {
        INFO("patches " << first << " and " << first + 1);
        for (std::size_t r = 0; r < 4; ++r)
            for (std::size_t c = 0; c < 4; ++c) {
                const Vec3 p = data_point(first, 4 * r + c);
                const Vec3 q = data_point(first + 1, 4 * r + (3 - c));  // mirrored, reversed in u
                REQUIRE((Vec3(p.x(), -p.y(), p.z()) - q).norm() < 1e-12);
            }
    }
}

TEST_CASE("teapot: triangle count is teapot_triangle_count (64·s² − 8·s, poles dropped)",
          "[teapot]") {
    REQUIRE(teapot_triangle_count(1) == 52);  // 56, less the two flat spout-tip quads
    REQUIRE(teapot_triangle_count(2) == 240);
    REQUIRE(teapot_triangle_count(4) == 992);
    REQUIRE(teapot_triangle_count(64) == 261632);
    for (const int s : {1, 2, 3, 4, 5, 7, 10, 12}) {
        INFO("subdivisions " << s);
        const TriangleMesh mesh = teapot_mesh(s);
        REQUIRE(mesh.triangle_count() == teapot_triangle_count(s));
        REQUIRE(mesh.positions.size() == std::size_t(32 * (s + 1) * (s + 1)));
        REQUIRE(mesh.normals.size() == mesh.positions.size());
        REQUIRE(mesh.material_ids.empty());
    }
}

TEST_CASE("teapot: no NaN, unit normals, and no zero-area triangle", "[teapot]") {
    for (const int s : {1, 2, 4, 16}) {
        INFO("subdivisions " << s);
        const TriangleMesh mesh = teapot_mesh(s);
        for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
            REQUIRE(mesh.positions[i].allFinite());
            REQUIRE(mesh.normals[i].allFinite());
            REQUIRE_THAT(mesh.normals[i].norm(), WithinAbs(1, 1e-12));
        }
        double smallest = 1e300;
        for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
            smallest = std::min(smallest, test::area_vector(mesh, t).norm() / 2);
        // The smallest triangles are at the spout tip; about 1e-3/s² there.
        REQUIRE(smallest > 1e-5 / (s * s));
    }
}

TEST_CASE("teapot: stands on y = 0, 3.15 tall, x from −3 (handle) to 3.43 (spout), z in ±2",
          "[teapot]") {
    const Bounds b = bounds(teapot_mesh(64));
    INFO("min " << b.min.transpose() << ", max " << b.max.transpose());
    CHECK_THAT(b.min.y(), WithinAbs(0, 1e-12));
    CHECK_THAT(b.max.y(), WithinAbs(3.15, 1e-12));
    CHECK_THAT(b.min.x(), WithinAbs(-3.0, 1e-3));
    CHECK_THAT(b.max.x(), WithinAbs(3.434, 1e-3));
    CHECK_THAT(b.min.z(), WithinAbs(-2.0, 1e-12));
    CHECK_THAT(b.max.z(), WithinAbs(2.0, 1e-12));
}

TEST_CASE(
    "teapot: shared patch boundaries coincide, only rim, lid edge, handle and spout "
    "ends are open",
    "[teapot]") {
    // From s = 2: at s = 1 each handle half is one flat quad and the two coincide.
    for (const int s : {2, 3, 6}) {
        INFO("subdivisions " << s);
        const TriangleMesh mesh = teapot_mesh(s);
        const test::EdgeCensus census = test::edge_census(mesh, test::weld(mesh, 1e-9));
        // Open loops: the rim's top (4s edges), the lid's edge (4s), both ends
        // of the handle (2·2s) and of the spout (2·2s).
        CHECK(census.boundary == 16 * s);
        // Every other edge is shared by two triangles wound the same way round.
        CHECK(census.inconsistent == 0);
    }
}

TEST_CASE("teapot: every triangle winds counter-clockwise about its vertex normals", "[teapot]") {
    const TriangleMesh mesh = teapot_mesh(8);
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        Vec3 shading = Vec3::Zero();
        for (const auto i : mesh.triangles[t]) shading += mesh.normals[i];
        INFO("triangle " << t);
        REQUIRE(test::area_vector(mesh, t).normalized().dot(shading.normalized()) > 0.5);
    }
}

TEST_CASE("teapot: normals on the body point away from the Y axis", "[teapot]") {
    const TriangleMesh mesh = teapot_mesh(8);
    int body_vertices = 0;
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
        const Vec3& p = mesh.positions[i];
        const Vec3 radial(p.x(), 0, p.z());
        // Body only: below the rim, above the bottom, clear of handle and spout (|z| ≤ 0.66).
        if (p.y() < 0.2 || p.y() > 2.3 || std::abs(p.z()) < 0.7 || radial.norm() > 2.01) continue;
        ++body_vertices;
        INFO("vertex " << p.transpose() << ", normal " << mesh.normals[i].transpose());
        REQUIRE(mesh.normals[i].dot(radial.normalized()) > 0.3);
    }
    REQUIRE(body_vertices > 100);
}

TEST_CASE("teapot: at the outermost vertex in any direction the normal points that way",
          "[teapot][property]") {
    // Extreme points of the teapot are all inside patches (no open edge is on
    // the outside), so there the outward normal is the direction itself. This
    // checks the handle and spout, which share no edge with the body.
    const TriangleMesh mesh = teapot_mesh(32);
    std::vector<Vec3> directions = {-Vec3::UnitX(),
                                    Vec3::UnitX(),
                                    Vec3(1, 1, 0).normalized(),
                                    Vec3(-1, 0.5, 0.3).normalized(),
                                    -Vec3::UnitY(),
                                    Vec3::UnitY(),
                                    Vec3::UnitZ()};
    const unsigned seed = 71;
    INFO("seed " << seed);
    std::mt19937 rng(seed);
    std::normal_distribution<double> gauss;
    for (int k = 0; k < 200; ++k)
        directions.push_back(Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized());
    for (const Vec3& d : directions) {
        std::size_t outermost = 0;
        for (std::size_t i = 1; i < mesh.positions.size(); ++i)
            if (mesh.positions[i].dot(d) > mesh.positions[outermost].dot(d)) outermost = i;
        INFO("direction " << d.transpose() << ": vertex " << mesh.positions[outermost].transpose()
                          << ", normal " << mesh.normals[outermost].transpose());
        REQUIRE(mesh.normals[outermost].dot(d) > 0.8);
    }
}

TEST_CASE("teapot: normals at the lid knob point up and at the bottom center down", "[teapot]") {
    const TriangleMesh mesh = teapot_mesh(4);
    int poles = 0;
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
        const Vec3& p = mesh.positions[i];
        if (Vec3(p.x(), 0, p.z()).norm() > 1e-9) continue;
        ++poles;
        const double expected = p.y() > 1 ? 1 : -1;
        INFO("pole " << p.transpose() << ", normal " << mesh.normals[i].transpose());
        REQUIRE_THAT(mesh.normals[i].y(), WithinAbs(expected, 1e-3));
    }
    REQUIRE(poles == 2 * 4 * 5);  // 4 knob + 4 bottom patches, s + 1 pole vertices each
}
