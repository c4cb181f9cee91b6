#include "scene/tessellate.h"

#include <cassert>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace shadecheck::scene {

namespace {

using Index = std::uint32_t;

Index index_of(std::size_t i) {
    return static_cast<Index>(i);
}

}  // namespace

Vec3 plane_u_axis(const Vec3& normal) {
    const Vec3 n = normal.normalized();
    // World X projected onto the plane; when that vanishes (n ∥ X) world Z,
    // which then lies in the plane already.
    const Vec3 x_in_plane = Vec3::UnitX() - Vec3::UnitX().dot(n) * n;
    if (x_in_plane.norm() > 1e-9) return x_in_plane.normalized();
    return (Vec3::UnitZ() - Vec3::UnitZ().dot(n) * n).normalized();
}

TriangleMesh plane_mesh(const Plane& plane) {
    const Vec3 n = plane.normal.normalized();
    const Vec3 u = plane_u_axis(n);
    const Vec3 v = n.cross(u);  // u × v = n, so (u, v) order is counter-clockwise about n
    const double h = plane.size / 2;
    TriangleMesh mesh;
    mesh.positions = {plane.point - h * u - h * v, plane.point + h * u - h * v,
                      plane.point + h * u + h * v, plane.point - h * u + h * v};
    mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
    return mesh;
}

TriangleMesh box_mesh(const Box& box) {
    TriangleMesh mesh;
    // Corner c has bit a set when its coordinate on axis a is box.max.
    for (int c = 0; c < 8; ++c)
        mesh.positions.emplace_back(c & 1 ? box.max.x() : box.min.x(),
                                    c & 2 ? box.max.y() : box.min.y(),
                                    c & 4 ? box.max.z() : box.min.z());
    for (int a = 0; a < 3; ++a) {
        // Face edges along axes b and d, with e_b × e_d = e_a.
        const Index bit_a = 1u << a, bit_b = 1u << ((a + 1) % 3), bit_d = 1u << ((a + 2) % 3);
        for (const bool at_max : {false, true}) {
            const Index base = at_max ? bit_a : 0;
            Index quad[4] = {base, base | bit_b, base | bit_b | bit_d, base | bit_d};
            if (!at_max) std::swap(quad[1], quad[3]);  // the −e_a face winds the other way
            mesh.triangles.push_back({quad[0], quad[1], quad[2]});
            mesh.triangles.push_back({quad[0], quad[2], quad[3]});
        }
    }
    return mesh;
}

TriangleMesh uv_sphere_mesh(const TessellatedSphere& sphere) {
    assert(sphere.segments >= 3 && sphere.rings >= 2);
    const auto segments = static_cast<std::size_t>(sphere.segments);
    const auto rings = static_cast<std::size_t>(sphere.rings);
    TriangleMesh mesh;
    auto add_vertex = [&](const Vec3& dir) {
        mesh.positions.push_back(sphere.center + sphere.radius * dir);
        mesh.normals.push_back(dir);
    };
    // Vertex 0 is the +Y pole, then rings−1 latitude circles of `segments`
    // vertices each (φ turning counter-clockwise about +Y), then the −Y pole.
    add_vertex(Vec3::UnitY());
    for (std::size_t k = 1; k < rings; ++k) {
        const double theta = std::numbers::pi * static_cast<double>(k) / static_cast<double>(rings);
        for (std::size_t j = 0; j < segments; ++j) {
            const double phi =
                2 * std::numbers::pi * static_cast<double>(j) / static_cast<double>(segments);
            add_vertex(Vec3(std::sin(theta) * std::sin(phi), std::cos(theta),
                            std::sin(theta) * std::cos(phi)));
        }
    }
    add_vertex(-Vec3::UnitY());

    const Index north = 0, south = index_of(mesh.positions.size() - 1);
    auto ring_vertex = [&](std::size_t k, std::size_t j) {
        return index_of(1 + (k - 1) * segments + j % segments);
    };
    for (std::size_t j = 0; j < segments; ++j) {
        mesh.triangles.push_back({north, ring_vertex(1, j), ring_vertex(1, j + 1)});
        for (std::size_t k = 1; k + 1 < rings; ++k) {
            // Seen from outside: a upper-left, b upper-right, c lower-right, d lower-left.
            const Index a = ring_vertex(k, j), b = ring_vertex(k, j + 1);
            const Index c = ring_vertex(k + 1, j + 1), d = ring_vertex(k + 1, j);
            mesh.triangles.push_back({a, d, c});
            mesh.triangles.push_back({a, c, b});
        }
        mesh.triangles.push_back({south, ring_vertex(rings - 1, j + 1), ring_vertex(rings - 1, j)});
    }
    return mesh;
}

}  // namespace shadecheck::scene
