#pragma once
/// Primary visibility by ray casting: one ray per pixel center through the
/// scene camera, nearest hit from the BVH. The result is the rasterizer's
/// VisibilityBuffer, so that both methods feed the same SurfaceShader.
#include "renderer/raster/rasterizer.h"
#include "renderer/raytrace/bvh.h"
#include "renderer/world.h"

namespace shadecheck::renderer::raytrace {

/// For each pixel (i, j) (row 0 at the top) casts CameraModel::ray(i + ½, j + ½)
/// and keeps the nearest hit whose view-axis depth exceeds camera.near()
/// (t_min = near / (d·forward), the rasterizer's near plane), so that both
/// methods see the same surfaces. `hits` holds (primitive, b1, b2, t) as
/// Bvh::closest_hit fills it, kNoPrimitive where the ray escapes; `depth` is
/// the view-axis depth t·(d·forward) of the hit, +∞ where none.
/// Parallel over 16×16 pixel tiles; no allocation per pixel. `bvh` must have
/// been built from `world`.
raster::VisibilityBuffer trace_primary(const World& world, const Bvh& bvh);

/// The same visibility streamed: bands of 16 rows (traced tile by tile) in
/// parallel, `done` called once per band with a buffer holding only it.
void trace_streamed(const World& world, const Bvh& bvh, const raster::BlockDone& done);

}  // namespace shadecheck::renderer::raytrace
