#pragma once
/// How a mesh object's shading mode maps onto a POV-Ray mesh2
/// (docs/povray.md, "The mapping, fact by fact": mesh2). POV-Ray shades every pixel: with
/// `normal_vectors` it interpolates them barycentrically and renormalises
/// (Phong shading); without, it uses the face normal. It has no Gouraud, and
/// the native flat mode evaluates the equation once per face, at its centroid.
#include <vector>

#include "exporters/fidelity.h"
#include "scene/scene.h"

namespace shadecheck::exporters::povray {

struct MeshShading {
    bool write_normals = false;  ///< mesh2 normal_vectors (Phong)
    FidelityEntry entry;
};

/// The mode a mesh object is rendered with natively: its own `shading`,
/// else the override, else the scene's render.shading.
scene::Shading requested_shading(const scene::Scene& scene, const scene::Object& object,
                                 std::optional<scene::Shading> override_shading);

/// `world` is the object's mesh in world space; `index` its place in
/// Scene::objects.
MeshShading map_mesh_shading(const scene::Scene& scene, int index, const scene::TriangleMesh& world,
                             scene::Shading mode);

/// An upper bound on |POV-Ray − native| over a flat-shaded mesh: the
/// equation evaluated anywhere on a face against its value at the centroid,
/// from how far L, V and f_att can turn or change across the face's
/// bounding ball (0 with directional lights and an orthographic camera).
double flat_shading_bound(const scene::Scene& scene, int index, const scene::TriangleMesh& world);

/// Triangles whose three vertex normals are equal (POV-Ray then uses the
/// face normal) but not equal to the face normal.
std::size_t equal_normal_triangles(const scene::TriangleMesh& world);

}  // namespace shadecheck::exporters::povray
