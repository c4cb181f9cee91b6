#pragma once
/// The Newell teapot: 32 bicubic Bézier patches (the standard 306 control points).
#include "scene/mesh.h"

namespace shadecheck::scene {

/// Object space, Y up: the data's Z-up axes are mapped by (x, y, z) → (x, z, −y).
/// The teapot stands on y = 0 with its axis on Y, the spout toward +x and the
/// handle toward −x: x ∈ [−3, 3.434], y ∈ [0, 3.15], z ∈ [−2, 2].
///
/// Each patch is split into subdivisions × subdivisions quads, two triangles
/// each, counter-clockwise seen from outside. No triangle has zero area: a quad
/// along one of the eight patch edges that collapse to a point (the lid knob's
/// and the bottom's poles) keeps only its other triangle, and at subdivisions
/// = 1 the two spout-tip patches, whose corners lie on one line, give none.
/// Vertices are not welded: each patch has its own (subdivisions+1)² grid, and
/// patches that share a boundary give coinciding positions along it. Normals
/// are the analytic outward patch normals ∂P/∂u × ∂P/∂v, unit length; where
/// that vanishes (the poles) the parameter is nudged 1e-4 into the patch.
TriangleMesh teapot_mesh(int subdivisions);

/// Exactly teapot_mesh(subdivisions).triangle_count(), without tessellating:
/// 64·s² − 8·s for s ≥ 2, and 52 for s = 1.
std::size_t teapot_triangle_count(int subdivisions);

}  // namespace shadecheck::scene
