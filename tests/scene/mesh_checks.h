#pragma once
/// Geometric properties of triangle meshes shared by the scene primitive tests.
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "scene/mesh.h"

namespace shadecheck::scene::test {

inline Vec3 corner(const TriangleMesh& mesh, std::size_t t, int k) {
    return mesh.positions[mesh.triangles[t][static_cast<std::size_t>(k)]];
}

/// (b − a) × (c − a): twice the area, along the counter-clockwise normal.
inline Vec3 area_vector(const TriangleMesh& mesh, std::size_t t) {
    const Vec3 a = corner(mesh, t, 0);
    return (corner(mesh, t, 1) - a).cross(corner(mesh, t, 2) - a);
}

inline double surface_area(const TriangleMesh& mesh) {
    double area = 0;
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) area += area_vector(mesh, t).norm() / 2;
    return area;
}

/// Σ a·(b × c)/6: the enclosed volume of a closed mesh, positive when it winds outward.
inline double signed_volume(const TriangleMesh& mesh) {
    double volume = 0;
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
        volume += corner(mesh, t, 0).dot(corner(mesh, t, 1).cross(corner(mesh, t, 2))) / 6;
    return volume;
}

/// For each vertex, the first vertex at the same position within `tolerance`
/// (itself if none): welds an unwelded mesh so that its edges can be matched.
inline std::vector<std::uint32_t> weld(const TriangleMesh& mesh, double tolerance) {
    std::vector<std::uint32_t> representative(mesh.positions.size());
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
        representative[i] = static_cast<std::uint32_t>(i);
        for (std::size_t j = 0; j < i; ++j)
            if (representative[j] == j &&
                (mesh.positions[i] - mesh.positions[j]).norm() <= tolerance) {
                representative[i] = static_cast<std::uint32_t>(j);
                break;
            }
    }
    return representative;
}

/// How often each directed edge (from, to) occurs, vertex indices mapped through `vertex_id`.
inline std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed_edges(
    const TriangleMesh& mesh, const std::vector<std::uint32_t>& vertex_id) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
    for (const auto& tri : mesh.triangles)
        for (int k = 0; k < 3; ++k)
            ++edges[{vertex_id[tri[static_cast<std::size_t>(k)]],
                     vertex_id[tri[static_cast<std::size_t>((k + 1) % 3)]]}];
    return edges;
}

inline std::vector<std::uint32_t> identity_ids(const TriangleMesh& mesh) {
    std::vector<std::uint32_t> ids(mesh.positions.size());
    for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<std::uint32_t>(i);
    return ids;
}

/// Counts of edges by how they are shared, after mapping vertices through `vertex_id`.
struct EdgeCensus {
    int paired = 0;    ///< used once in each direction: shared by two consistently wound triangles
    int boundary = 0;  ///< used once, in one direction only
    int inconsistent = 0;  ///< anything else (same direction twice, or more than two uses)
};

inline EdgeCensus edge_census(const TriangleMesh& mesh,
                              const std::vector<std::uint32_t>& vertex_id) {
    const auto edges = directed_edges(mesh, vertex_id);
    EdgeCensus census;
    for (const auto& [edge, count] : edges) {
        const auto reverse = edges.find({edge.second, edge.first});
        const int back = reverse == edges.end() ? 0 : reverse->second;
        if (edge.first == edge.second)
            ++census.inconsistent;  // a collapsed edge
        else if (count == 1 && back == 1)
            ++census.paired;  // counted from both ends
        else if (count == 1 && back == 0)
            ++census.boundary;
        else
            ++census.inconsistent;
    }
    census.paired /= 2;
    return census;
}

}  // namespace shadecheck::scene::test
