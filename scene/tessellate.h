#pragma once
/// Triangle meshes for the scene's shapes, in object space.
#include "scene/mesh.h"
#include "scene/scene.h"

namespace shadecheck::scene {

/// The unit edge direction of a plane square: world X projected onto the
/// plane, or world Z when the normal is parallel to X (docs/scene-format.md).
Vec3 plane_u_axis(const Vec3& normal);

/// Two triangles, counter-clockwise about `normal`, no vertex normals (faceted).
TriangleMesh plane_mesh(const Plane& plane);

/// Twelve triangles with outward winding, no vertex normals (faceted).
TriangleMesh box_mesh(const Box& box);

/// A UV sphere: `rings` bands from pole (+Y) to pole (−Y), `segments` around Y;
/// vertex normals point from the center; outward winding; no degenerate
/// triangles at the poles (one triangle per pole segment).
TriangleMesh uv_sphere_mesh(const TessellatedSphere& sphere);

}  // namespace shadecheck::scene
