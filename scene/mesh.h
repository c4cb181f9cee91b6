#pragma once
/// Indexed triangle meshes, the form every non-analytic shape takes.
#include <array>
#include <cstdint>
#include <vector>

#include "scene/math.h"

namespace shadecheck::scene {

/// An indexed triangle mesh. Triangles are counter-clockwise seen from the
/// side their geometric normal points to. `normals`, when not empty, has one
/// unit shading normal per position (used by Gouraud and Phong shading);
/// empty means faceted (every shading mode uses face normals).
/// `material_ids`, when not empty, gives a material index per triangle
/// (OBJ/MTL); empty, or −1 for a triangle, means the owning object's material.
struct TriangleMesh {
    std::vector<Vec3> positions;
    std::vector<Vec3> normals;
    std::vector<std::array<std::uint32_t, 3>> triangles;
    std::vector<int> material_ids;

    std::size_t triangle_count() const { return triangles.size(); }
    bool has_vertex_normals() const { return !normals.empty(); }
};

/// Applies world_from_object to positions and the inverse transpose to normals
/// (renormalised). Mirroring transforms keep triangles front-facing by
/// reversing their winding.
TriangleMesh transformed(const TriangleMesh& mesh, const Affine& world_from_object);

}  // namespace shadecheck::scene
