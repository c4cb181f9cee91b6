#pragma once
/// The Newell teapot: 32 bicubic Bézier patches (the standard 306 control points).
#include "scene/mesh.h"

namespace shadecheck::scene {

/// Each patch is split into subdivisions × subdivisions quads (two triangles
/// each); normals are the analytic patch normals (∂P/∂u × ∂P/∂v, with a
/// neighbouring parameter used where that vanishes at the lid and bottom
/// poles). The data's Z-up axes are mapped to Y-up: (x, y, z) → (x, z, −y);
/// the teapot stands on y = 0, about 3.15 units tall and 6.4 wide.
TriangleMesh teapot_mesh(int subdivisions);

/// 32 · subdivisions² · 2.
std::size_t teapot_triangle_count(int subdivisions);

}  // namespace shadecheck::scene
