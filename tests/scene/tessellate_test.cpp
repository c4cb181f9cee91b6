#include "scene/tessellate.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>

#include "mesh_checks.h"

namespace {

using namespace shadecheck;
using namespace shadecheck::scene;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

Vec3 random_unit(std::mt19937& rng) {
    std::normal_distribution<double> gauss;
    Vec3 v;
    do v = Vec3(gauss(rng), gauss(rng), gauss(rng));
    while (v.norm() < 1e-3);
    return v.normalized();
}

bool parallel(const Vec3& a, const Vec3& b, double tolerance) {
    return a.normalized().cross(b.normalized()).norm() <= tolerance;
}

}  // namespace

// ---- plane_u_axis ----------------------------------------------------------

TEST_CASE("plane_u_axis: a floor (normal +Y) has u = world X", "[tessellate][plane]") {
    const Vec3 u = plane_u_axis(Vec3::UnitY());
    REQUIRE((u - Vec3::UnitX()).norm() < 1e-15);
}

TEST_CASE("plane_u_axis: a tilted normal gets world X projected onto the plane, normalised",
          "[tessellate][plane]") {
    const Vec3 u = plane_u_axis(Vec3(1, 1, 0).normalized());
    REQUIRE((u - Vec3(1, -1, 0).normalized()).norm() < 1e-15);
}

TEST_CASE("plane_u_axis: a normal parallel to X (either sign) gets u = world Z",
          "[tessellate][plane]") {
    REQUIRE((plane_u_axis(Vec3::UnitX()) - Vec3::UnitZ()).norm() < 1e-15);
    REQUIRE((plane_u_axis(-Vec3::UnitX()) - Vec3::UnitZ()).norm() < 1e-15);
}

TEST_CASE("plane_u_axis: u is a unit vector in the plane, along X's projection",
          "[tessellate][plane][property]") {
    for (const unsigned seed : {11u, 12u, 13u, 14u}) {
        INFO("seed " << seed);
        std::mt19937 rng(seed);
        for (int trial = 0; trial < 100; ++trial) {
            const Vec3 n = random_unit(rng);
            const Vec3 u = plane_u_axis(n);
            INFO("normal " << n.transpose() << ", u " << u.transpose());
            REQUIRE_THAT(u.norm(), WithinAbs(1, 1e-12));
            REQUIRE_THAT(u.dot(n), WithinAbs(0, 1e-12));
            const Vec3 x_projected = Vec3::UnitX() - n.x() * n;
            REQUIRE(u.dot(x_projected) > 0);
            REQUIRE(parallel(u, x_projected, 1e-9));
        }
    }
}

// ---- plane_mesh ------------------------------------------------------------

TEST_CASE("plane_mesh: a square of side size centered at point, edges along u and n × u",
          "[tessellate][plane][property]") {
    for (const unsigned seed : {21u, 22u, 23u}) {
        INFO("seed " << seed);
        std::mt19937 rng(seed);
        std::uniform_real_distribution<double> coordinate(-5, 5), size(0.1, 30);
        for (int trial = 0; trial < 50; ++trial) {
            Plane plane;
            plane.normal = trial == 0 ? Vec3::UnitX() : random_unit(rng);
            plane.point = Vec3(coordinate(rng), coordinate(rng), coordinate(rng));
            plane.size = size(rng);
            const TriangleMesh mesh = plane_mesh(plane);
            INFO("normal " << plane.normal.transpose() << ", size " << plane.size);

            REQUIRE(mesh.triangle_count() == 2);
            REQUIRE_FALSE(mesh.has_vertex_normals());
            REQUIRE_THAT(test::surface_area(mesh), WithinRel(plane.size * plane.size, 1e-12));
            Vec3 centroid = Vec3::Zero();
            for (const Vec3& p : mesh.positions) centroid += p / double(mesh.positions.size());
            REQUIRE((centroid - plane.point).norm() < 1e-12 * (1 + plane.point.norm()));

            const Vec3 u = plane_u_axis(plane.normal), v = plane.normal.cross(u);
            for (std::size_t t = 0; t < 2; ++t)
                for (int k = 0; k < 3; ++k) {
                    const Vec3 edge = test::corner(mesh, t, (k + 1) % 3) - test::corner(mesh, t, k);
                    const bool along_u_or_v = parallel(edge, u, 1e-9) || parallel(edge, v, 1e-9);
                    const bool diagonal =
                        parallel(edge, u + v, 1e-9) || parallel(edge, u - v, 1e-9);
                    REQUIRE((along_u_or_v || diagonal));
                }
        }
    }
}

TEST_CASE("plane_mesh: both triangles wind counter-clockwise about the plane normal",
          "[tessellate][plane][property]") {
    std::mt19937 rng(31);
    INFO("seed 31");
    for (int trial = 0; trial < 100; ++trial) {
        Plane plane;
        plane.normal = trial == 0 ? -Vec3::UnitX() : random_unit(rng);
        plane.size = 2;
        const TriangleMesh mesh = plane_mesh(plane);
        for (std::size_t t = 0; t < 2; ++t) {
            const Vec3 n = test::area_vector(mesh, t).normalized();
            INFO("normal " << plane.normal.transpose() << ", triangle normal " << n.transpose());
            REQUIRE_THAT(n.dot(plane.normal), WithinAbs(1, 1e-12));
        }
    }
}

// ---- box_mesh --------------------------------------------------------------

TEST_CASE("box_mesh: twelve faceted triangles on the eight corners", "[tessellate][box]") {
    const TriangleMesh mesh = box_mesh(Box{Vec3(-1, -2, -3), Vec3(4, 5, 6)});
    REQUIRE(mesh.triangle_count() == 12);
    REQUIRE(mesh.positions.size() == 8);
    REQUIRE_FALSE(mesh.has_vertex_normals());
    for (const Vec3& p : mesh.positions)
        for (int a = 0; a < 3; ++a) {
            const bool at_min = std::abs(p[a] - Vec3(-1, -2, -3)[a]) < 1e-15;
            const bool at_max = std::abs(p[a] - Vec3(4, 5, 6)[a]) < 1e-15;
            REQUIRE((at_min || at_max));
        }
}

TEST_CASE("box_mesh: closed, every edge shared by exactly two consistently wound triangles",
          "[tessellate][box]") {
    const TriangleMesh mesh = box_mesh(Box{});
    const test::EdgeCensus census = test::edge_census(mesh, test::identity_ids(mesh));
    CHECK(census.boundary == 0);
    CHECK(census.inconsistent == 0);
    CHECK(census.paired == 18);  // 12 cube edges + 6 face diagonals
}

TEST_CASE("box_mesh: winds outward, signed volume and area equal the box's",
          "[tessellate][box][property]") {
    std::mt19937 rng(41);
    INFO("seed 41");
    std::uniform_real_distribution<double> corner(-10, 10), extent(0.01, 10);
    for (int trial = 0; trial < 50; ++trial) {
        Box box;
        box.min = Vec3(corner(rng), corner(rng), corner(rng));
        const Vec3 size(extent(rng), extent(rng), extent(rng));
        box.max = box.min + size;
        const TriangleMesh mesh = box_mesh(box);
        const double volume = size.prod();
        const double area = 2 * (size.x() * size.y() + size.y() * size.z() + size.z() * size.x());
        REQUIRE_THAT(test::signed_volume(mesh), WithinRel(volume, 1e-9));
        REQUIRE_THAT(test::surface_area(mesh), WithinRel(area, 1e-12));
        const Vec3 center = (box.min + box.max) / 2;
        for (std::size_t t = 0; t < 12; ++t) {
            const Vec3 n = test::area_vector(mesh, t).normalized();
            const Vec3 centroid =
                (test::corner(mesh, t, 0) + test::corner(mesh, t, 1) + test::corner(mesh, t, 2)) /
                3;
            REQUIRE(n.dot(centroid - center) > 0);
            REQUIRE_THAT(n.cwiseAbs().maxCoeff(), WithinAbs(1, 1e-12));  // axis-aligned
        }
    }
}

// ---- uv_sphere_mesh --------------------------------------------------------

TEST_CASE("uv_sphere_mesh: segments·(rings−1) + 2 vertices and 2·segments·(rings−1) triangles",
          "[tessellate][sphere]") {
    for (const auto& [segments, rings] : {std::pair{3, 2}, {4, 3}, {16, 8}, {7, 5}, {64, 32}}) {
        INFO(segments << " segments, " << rings << " rings");
        const TriangleMesh mesh = uv_sphere_mesh({Vec3::Zero(), 1, segments, rings});
        REQUIRE(mesh.positions.size() == std::size_t(segments * (rings - 1) + 2));
        REQUIRE(mesh.normals.size() == mesh.positions.size());
        REQUIRE(mesh.triangle_count() == std::size_t(2 * segments * (rings - 1)));
    }
}

TEST_CASE("uv_sphere_mesh: vertices on the sphere, unit radial normals, poles on ±Y",
          "[tessellate][sphere][property]") {
    std::mt19937 rng(51);
    INFO("seed 51");
    std::uniform_int_distribution<int> segments(3, 40), rings(2, 20);
    std::uniform_real_distribution<double> coordinate(-5, 5), radius(0.01, 10);
    for (int trial = 0; trial < 30; ++trial) {
        const TessellatedSphere sphere{Vec3(coordinate(rng), coordinate(rng), coordinate(rng)),
                                       radius(rng), segments(rng), rings(rng)};
        INFO(sphere.segments << " segments, " << sphere.rings << " rings, r " << sphere.radius);
        const TriangleMesh mesh = uv_sphere_mesh(sphere);
        double top = -1e300, bottom = 1e300;
        for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
            const Vec3 radial = mesh.positions[i] - sphere.center;
            REQUIRE_THAT(radial.norm(), WithinRel(sphere.radius, 1e-12));
            REQUIRE_THAT(mesh.normals[i].norm(), WithinAbs(1, 1e-12));
            REQUIRE_THAT(mesh.normals[i].dot(radial.normalized()), WithinAbs(1, 1e-12));
            top = std::max(top, radial.y());
            bottom = std::min(bottom, radial.y());
        }
        REQUIRE_THAT(top, WithinRel(sphere.radius, 1e-12));
        REQUIRE_THAT(bottom, WithinRel(-sphere.radius, 1e-12));
    }
}

TEST_CASE("uv_sphere_mesh: closed, outward, no degenerate triangles (one per pole segment)",
          "[tessellate][sphere][property]") {
    std::mt19937 rng(61);
    INFO("seed 61");
    std::uniform_int_distribution<int> segments(3, 40), rings(2, 20);
    for (int trial = 0; trial < 30; ++trial) {
        const TessellatedSphere sphere{Vec3(1, 2, 3), 2, segments(rng), rings(rng)};
        INFO(sphere.segments << " segments, " << sphere.rings << " rings");
        const TriangleMesh mesh = uv_sphere_mesh(sphere);
        const test::EdgeCensus census = test::edge_census(mesh, test::identity_ids(mesh));
        REQUIRE(census.boundary == 0);
        REQUIRE(census.inconsistent == 0);
        for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
            const Vec3 area = test::area_vector(mesh, t);
            const Vec3 centroid =
                (test::corner(mesh, t, 0) + test::corner(mesh, t, 1) + test::corner(mesh, t, 2)) /
                3;
            REQUIRE(area.norm() > 1e-6);
            REQUIRE(area.dot(centroid - sphere.center) > 0);
        }
        REQUIRE(test::signed_volume(mesh) > 0);
    }
}

TEST_CASE("uv_sphere_mesh: volume rises to 4/3·π·r³ as segments and rings grow, error ~ 1/n²",
          "[tessellate][sphere]") {
    const double r = 1.5, exact = 4.0 / 3.0 * std::numbers::pi * r * r * r;
    double previous_error = 1;
    for (int segments = 4; segments <= 256; segments *= 2) {
        const TriangleMesh mesh = uv_sphere_mesh({Vec3(0.5, -1, 2), r, segments, segments / 2});
        const double error = (exact - test::signed_volume(mesh)) / exact;
        INFO(segments << " segments, " << segments / 2 << " rings: relative volume deficit "
                      << error << ", previous " << previous_error);
        REQUIRE(error > 0);  // an inscribed polyhedron
        REQUIRE(error < previous_error);
        // Second order once past the coarsest meshes: about 4× smaller per doubling.
        if (segments >= 16) REQUIRE(previous_error / error > 3.5);
        previous_error = error;
    }
    REQUIRE(previous_error < 3e-4);
}
