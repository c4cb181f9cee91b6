#include "scene/teapot.h"

#include <cassert>
#include <cstdint>

#include "scene/teapot_data.h"

namespace shadecheck::scene {

namespace {

/// The 4×4 control net of one patch in Y-up object space, [4·r + c] as in teapot_data.
using ControlNet = std::array<Vec3, 16>;

/// The data is Z-up; (x, y, z) → (x, z, −y) is a proper rotation, so it keeps
/// ∂P/∂u × ∂P/∂v pointing outward.
Vec3 y_up(const teapot_data::ControlPoint& p) {
    return {p[0], p[2], -p[1]};
}

ControlNet control_net(std::size_t patch) {
    ControlNet net;
    for (std::size_t k = 0; k < 16; ++k)
        net[k] = y_up(teapot_data::control_points[teapot_data::patches[patch][k]]);
    return net;
}

/// Which patch edges collapse to a single point (all four control points the same).
struct CollapsedEdges {
    bool v0 = false, v1 = false, u0 = false, u1 = false;
    int count() const { return int(v0) + int(v1) + int(u0) + int(u1); }
};

CollapsedEdges collapsed_edges(std::size_t patch) {
    const auto& idx = teapot_data::patches[patch];
    auto same = [&](int k0, int stride) {
        return idx[k0] == idx[k0 + stride] && idx[k0] == idx[k0 + 2 * stride] &&
               idx[k0] == idx[k0 + 3 * stride];
    };
    return {same(0, 1), same(12, 1), same(0, 4), same(3, 4)};
}

/// Which triangles of the lone quad at subdivisions = 1, (a, b, c) and (a, c, d)
/// on the patch corners, have no area: those touching a collapsed edge, and
/// both at the spout tip, whose four corners lie on one line.
std::array<bool, 2> single_quad_flat(std::size_t patch) {
    const ControlNet net = control_net(patch);
    const Vec3 a = net[0], b = net[3], c = net[15], d = net[12];
    auto flat = [](const Vec3& p, const Vec3& q, const Vec3& r) {
        const double scale = (q - p).norm() + (r - p).norm() + (r - q).norm();
        return (q - p).cross(r - p).norm() <= 1e-12 * scale * scale;
    };
    return {flat(a, b, c), flat(a, c, d)};
}

/// Cubic Bernstein polynomials B_i(t) and their derivatives.
void bernstein(double t, double b[4], double db[4]) {
    const double s = 1 - t;
    b[0] = s * s * s;
    b[1] = 3 * t * s * s;
    b[2] = 3 * t * t * s;
    b[3] = t * t * t;
    db[0] = -3 * s * s;
    db[1] = 3 * s * s - 6 * t * s;
    db[2] = 6 * t * s - 3 * t * t;
    db[3] = 3 * t * t;
}

struct PatchPoint {
    Vec3 position = Vec3::Zero();
    Vec3 dp_du = Vec3::Zero();
    Vec3 dp_dv = Vec3::Zero();
};

PatchPoint evaluate(const ControlNet& net, double u, double v) {
    double bu[4], dbu[4], bv[4], dbv[4];
    bernstein(u, bu, dbu);
    bernstein(v, bv, dbv);
    PatchPoint p;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) {
            const Vec3& b = net[static_cast<std::size_t>(4 * r + c)];
            p.position += bv[r] * bu[c] * b;
            p.dp_du += bv[r] * dbu[c] * b;
            p.dp_dv += dbv[r] * bu[c] * b;
        }
    return p;
}

/// Unit outward normal ∂P/∂u × ∂P/∂v. Where that vanishes (a collapsed edge),
/// the normal at a parameter nudged 1e-4 toward the patch interior is used.
Vec3 patch_normal(const ControlNet& net, double u, double v) {
    constexpr double vanishing = 1e-10, nudge = 1e-4;
    const PatchPoint p = evaluate(net, u, v);
    Vec3 n = p.dp_du.cross(p.dp_dv);
    if (n.norm() < vanishing) {
        const PatchPoint q =
            evaluate(net, u < 0.5 ? u + nudge : u - nudge, v < 0.5 ? v + nudge : v - nudge);
        n = q.dp_du.cross(q.dp_dv);
    }
    assert(n.norm() >= vanishing);
    return n.normalized();
}

/// Appends one patch as an (s+1)×(s+1) vertex grid and its quads, skipping the
/// zero-area triangle of each quad that touches a collapsed edge (at s = 1,
/// every zero-area triangle of the lone quad).
void append_patch(TriangleMesh& mesh, std::size_t patch, int subdivisions) {
    const ControlNet net = control_net(patch);
    const CollapsedEdges collapsed = collapsed_edges(patch);
    const std::array<bool, 2> flat = single_quad_flat(patch);
    const auto s = static_cast<std::uint32_t>(subdivisions);
    const auto base = static_cast<std::uint32_t>(mesh.positions.size());
    for (std::uint32_t j = 0; j <= s; ++j)
        for (std::uint32_t i = 0; i <= s; ++i) {
            const double u = double(i) / double(s), v = double(j) / double(s);
            mesh.positions.push_back(evaluate(net, u, v).position);
            mesh.normals.push_back(patch_normal(net, u, v));
        }
    auto vertex = [&](std::uint32_t i, std::uint32_t j) { return base + j * (s + 1) + i; };
    for (std::uint32_t j = 0; j < s; ++j)
        for (std::uint32_t i = 0; i < s; ++i) {
            // (a, b, c, d) = (u, v), (u+, v), (u+, v+), (u, v+):
            // counter-clockwise about ∂P/∂u × ∂P/∂v.
            const std::uint32_t a = vertex(i, j), b = vertex(i + 1, j);
            const std::uint32_t c = vertex(i + 1, j + 1), d = vertex(i, j + 1);
            const bool abc_flat =
                s == 1 ? flat[0] : (collapsed.v0 && j == 0) || (collapsed.u1 && i + 1 == s);
            const bool acd_flat =
                s == 1 ? flat[1] : (collapsed.v1 && j + 1 == s) || (collapsed.u0 && i == 0);
            if (!abc_flat) mesh.triangles.push_back({a, b, c});
            if (!acd_flat) mesh.triangles.push_back({a, c, d});
        }
}

}  // namespace

TriangleMesh teapot_mesh(int subdivisions) {
    assert(subdivisions >= 1);
    TriangleMesh mesh;
    const auto s = static_cast<std::size_t>(subdivisions);
    mesh.positions.reserve(teapot_data::patch_count * (s + 1) * (s + 1));
    mesh.normals.reserve(mesh.positions.capacity());
    mesh.triangles.reserve(teapot_triangle_count(subdivisions));
    for (std::size_t patch = 0; patch < teapot_data::patch_count; ++patch)
        append_patch(mesh, patch, subdivisions);
    return mesh;
}

std::size_t teapot_triangle_count(int subdivisions) {
    const auto s = static_cast<std::size_t>(subdivisions);
    std::size_t dropped = 0;
    for (std::size_t patch = 0; patch < teapot_data::patch_count; ++patch) {
        if (s == 1) {
            const std::array<bool, 2> flat = single_quad_flat(patch);
            dropped += std::size_t(flat[0]) + std::size_t(flat[1]);
        } else {
            // One triangle per quad along each collapsed edge.
            dropped += static_cast<std::size_t>(collapsed_edges(patch).count()) * s;
        }
    }
    return teapot_data::patch_count * 2 * s * s - dropped;
}

}  // namespace shadecheck::scene
