#pragma once
/// The Z-buffer rasterizer: visible-surface determination by scan conversion.
/// Triangles are clipped in camera space (near plane and a guard band),
/// projected, snapped to 1/256 pixel, and covered at pixel centers with a
/// top-left fill rule (a pixel on an edge shared by two triangles belongs to
/// exactly one). The weights of the original triangle are interpolated
/// perspective-correctly (linearly in 1/z). Analytic spheres are ray-cast
/// impostors over their screen bounds that write their true depth. Rows are
/// processed in bands in parallel; no per-pixel allocation.
#include <functional>
#include <vector>

#include "renderer/surface_shader.h"
#include "renderer/world.h"

namespace shadecheck::renderer::raster {

struct VisibilityBuffer {
    int width = 0, height = 0;
    std::vector<SurfaceHit> hits;  ///< row-major, row 0 at the top (empty when depth only)
    std::vector<double> depth;     ///< view depth of the nearest surface, +∞ where none
};

struct RasterStats {
    std::size_t triangles_in = 0;     ///< triangles given
    std::size_t triangles_set_up = 0; ///< screen triangles after clipping
    std::size_t fragments = 0;        ///< pixel centers covered (before the depth test)
};

/// Called with a finished block of a buffer, pixels [x0, x1) × [y0, y1), on
/// the thread that filled it, so that shading can follow while the block is
/// in cache (and without a second parallel pass over the image).
using BlockDone = std::function<void(const VisibilityBuffer& vb, int x0, int x1, int y0, int y1)>;

/// Rasterizes the world as its scene camera sees it; `done`, when set, is
/// called once for every band of rows once it is final.
VisibilityBuffer rasterize(const World& world, RasterStats* stats = nullptr,
                           const BlockDone& done = {});

/// Rasterizes the world as another camera sees it (for example a light's
/// shadow-map face); the image size is the camera's. With `depth_only` the
/// buffer's `hits` stay empty and only `depth` is kept (8 bytes per pixel
/// instead of 40: what a shadow map needs).
VisibilityBuffer rasterize(const World& world, const CameraModel& camera,
                           RasterStats* stats = nullptr, bool depth_only = false);

}  // namespace shadecheck::renderer::raster
