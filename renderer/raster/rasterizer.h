#pragma once
/// The Z-buffer rasterizer: visible-surface determination by scan conversion.
/// Triangles are clipped in camera space (near plane and a guard band),
/// projected, snapped to 1/16384 pixel, and covered at pixel centers with a
/// top-left fill rule (a pixel on an edge shared by two triangles belongs to
/// exactly one). The weights of the original triangle are interpolated
/// perspective-correctly (linearly in 1/z). Analytic spheres are ray-cast
/// impostors over their screen bounds that write their true depth. Rows are
/// processed in bands in parallel; no per-pixel allocation.
#include <functional>
#include <limits>
#include <vector>

#include "renderer/surface_hit.h"
#include "renderer/world.h"

namespace shadecheck::renderer::raster {

/// Rows [row0, row0 + height) of an image `width` pixels wide: the whole
/// image (row0 = 0), or one band of rows when visibility is streamed. A
/// pixel has a hit exactly where its depth is finite.
struct VisibilityBuffer {
    int width = 0, height = 0;
    int row0 = 0;                  ///< image row of the buffer's first row
    std::vector<SurfaceHit> hits;  ///< row-major, top row first (empty when depth only)
    std::vector<double> depth;     ///< view depth of the nearest surface, +∞ where none

    /// Holds rows [row0, row0 + rows) of a `width`-wide image, cleared: no
    /// surface, depth +∞ (`hits` left empty when `depth_only`).
    void clear(int width_, int row0_, int rows, bool depth_only = false) {
        const std::size_t pixels = set_rows(width_, row0_, rows);
        if (!depth_only) hits.assign(pixels, SurfaceHit{});
    }

    /// As clear(), but `hits` keeps what it holds (it is only grown): for a
    /// reader that takes a pixel's hit only where its depth is finite, as
    /// shade_block does. Refilling a band then writes 8 bytes a pixel, not 40.
    void clear_depth(int width_, int row0_, int rows) {
        const std::size_t pixels = set_rows(width_, row0_, rows);
        if (hits.size() < pixels) hits.resize(pixels);
    }

    /// The element of image pixel (i, j), j in [row0, row0 + height).
    std::size_t index(int i, int j) const {
        return std::size_t(j - row0) * std::size_t(width) + std::size_t(i);
    }

  private:
    /// Sets the rows held and fills `depth` with +∞; returns the pixel count.
    std::size_t set_rows(int width_, int row0_, int rows) {
        width = width_;
        height = rows;
        row0 = row0_;
        const std::size_t pixels = std::size_t(width) * std::size_t(rows);
        depth.assign(pixels, std::numeric_limits<double>::infinity());
        return pixels;
    }
};

struct RasterStats {
    std::size_t triangles_in = 0;      ///< triangles given
    std::size_t triangles_set_up = 0;  ///< screen triangles after clipping
    std::size_t fragments = 0;         ///< pixel centers covered (before the depth test)
};

/// Called with a finished block, pixels [x0, x1) × [y0, y1), of a buffer
/// that holds at least those rows, on the thread that filled it, so that
/// shading can follow while the block is in cache (and without a second
/// parallel pass over the image).
using BlockDone = std::function<void(const VisibilityBuffer& vb, int x0, int x1, int y0, int y1)>;

/// Rasterizes the world as its scene camera sees it, the whole image.
VisibilityBuffer rasterize(const World& world, RasterStats* stats = nullptr);

/// The same visibility streamed: `done` is called once for every band of
/// rows, with a buffer that holds only that band (the whole image is never
/// held, so a render touches a band's worth of memory per thread).
void rasterize_streamed(const World& world, const BlockDone& done, RasterStats* stats = nullptr);

/// The same for another camera (a light's shadow-map face), streamed band by
/// band as above; with `depth_only` each band's `hits` stay empty.
void rasterize_streamed(const World& world, const CameraModel& camera, const BlockDone& done,
                        RasterStats* stats = nullptr, bool depth_only = false);

/// Rasterizes the world as another camera sees it (for example a light's
/// shadow-map face); the image size is the camera's. With `depth_only` the
/// buffer's `hits` stay empty and only `depth` is kept (8 bytes per pixel
/// instead of 40: what a shadow map needs).
VisibilityBuffer rasterize(const World& world, const CameraModel& camera,
                           RasterStats* stats = nullptr, bool depth_only = false);

}  // namespace shadecheck::renderer::raster
