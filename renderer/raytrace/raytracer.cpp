#include "renderer/raytrace/raytracer.h"

#include "renderer/parallel.h"

#include <algorithm>
#include <limits>

namespace shadecheck::renderer::raytrace {

namespace {

constexpr int kTile = 16;

/// Casts the primary rays of one tile, pixels [x0, x1) × [y0, y1).
void trace_tile(const CameraModel& camera, const Bvh& bvh, int x0, int x1, int y0, int y1,
                raster::VisibilityBuffer& vb) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    for (int j = y0; j < y1; ++j) {
        for (int i = x0; i < x1; ++i) {
            const Ray ray = camera.ray(i + 0.5, j + 0.5);
            const double cos_axis = ray.d.dot(camera.forward());
            const std::size_t p = std::size_t(j) * std::size_t(vb.width) + std::size_t(i);
            // The rasterizer's near plane: view depth t·cos_axis > near.
            if (const auto hit = bvh.closest_hit(ray, camera.near() / cos_axis, kInf)) {
                vb.hits[p] = *hit;
                vb.depth[p] = hit->t * cos_axis;
            }
        }
    }
}

}  // namespace

raster::VisibilityBuffer trace_primary(const World& world, const Bvh& bvh,
                                       const raster::BlockDone& done) {
    const CameraModel& camera = world.camera();
    raster::VisibilityBuffer vb;
    vb.width = camera.width();
    vb.height = camera.height();
    vb.hits.assign(std::size_t(vb.width) * std::size_t(vb.height), SurfaceHit{});
    vb.depth.assign(vb.hits.size(), std::numeric_limits<double>::infinity());

    const int tiles_x = (vb.width + kTile - 1) / kTile;
    const int tiles_y = (vb.height + kTile - 1) / kTile;
    parallel_chunks(0, tiles_x * tiles_y, kPixelGrain / (kTile * kTile), [&](int tile) {
        const int x0 = (tile % tiles_x) * kTile, y0 = (tile / tiles_x) * kTile;
        const int x1 = std::min(x0 + kTile, vb.width), y1 = std::min(y0 + kTile, vb.height);
        trace_tile(camera, bvh, x0, x1, y0, y1, vb);
        if (done) done(vb, x0, x1, y0, y1);
    });
    return vb;
}

}  // namespace shadecheck::renderer::raytrace
