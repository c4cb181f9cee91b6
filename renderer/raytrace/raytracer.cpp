#include "renderer/raytrace/raytracer.h"

#include "renderer/parallel.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace shadecheck::renderer::raytrace {

namespace {

constexpr int kTile = 16;

/// Screen-space Gouraud (World::screen_weights): replaces the hit's weights
/// by those of the pixel centre (x, y) in the triangle's projected vertices.
void to_screen_weights(const World& world, double x, double y, SurfaceHit& hit) {
    const PrimitiveRef ref = world.resolve(hit.primitive);
    if (!ref.mesh || !world.screen_weights(*ref.mesh, ref.triangle)) return;
    const CameraModel& camera = world.camera();
    const auto& tri = ref.mesh->mesh.triangles[ref.triangle];
    Vec2 r[3];
    double z[3];
    for (int k = 0; k < 3; ++k) {
        const Vec3 pc = camera.camera_from_world(ref.mesh->mesh.positions[tri[k]]);
        r[k] = camera.raster_from_camera(pc);
        z[k] = pc.z();
    }
    const auto cross = [](double ax, double ay, double bx, double by) { return ax * by - ay * bx; };
    const double e1x = r[1].x() - r[0].x(), e1y = r[1].y() - r[0].y();
    const double e2x = r[2].x() - r[0].x(), e2y = r[2].y() - r[0].y();
    const double px = x - r[0].x(), py = y - r[0].y();
    const double den = cross(e1x, e1y, e2x, e2y);
    if (den == 0 || !std::isfinite(den)) {
        // Seen edge-on: no screen triangle. λ'_k = λ_k·z_k / Σ_j λ_j·z_j,
        // which the shader maps back to the hit's own λ.
        const double q0 = (1 - hit.b1 - hit.b2) * z[0], q1 = hit.b1 * z[1], q2 = hit.b2 * z[2];
        hit.b1 = q1 / (q0 + q1 + q2);
        hit.b2 = q2 / (q0 + q1 + q2);
        return;
    }
    hit.b1 = cross(px, py, e2x, e2y) / den;
    hit.b2 = cross(e1x, e1y, px, py) / den;
}

/// Casts the primary rays of one tile, pixels [x0, x1) × [y0, y1), into
/// `vb` (which holds those rows, cleared).
void trace_tile(const World& world, const Bvh& bvh, int x0, int x1, int y0, int y1,
                raster::VisibilityBuffer& vb) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const CameraModel& camera = world.camera();
    const bool screen = world.gouraud_interpolation() == GouraudInterpolation::screen;
    for (int j = y0; j < y1; ++j) {
        for (int i = x0; i < x1; ++i) {
            const Ray ray = camera.ray(i + 0.5, j + 0.5);
            const double cos_axis = ray.d.dot(camera.forward());
            const std::size_t p = vb.index(i, j);
            // The rasterizer's near plane: view depth t·cos_axis > near.
            if (const auto hit = bvh.closest_hit(ray, camera.near() / cos_axis, kInf)) {
                vb.hits[p] = *hit;
                vb.depth[p] = hit->t * cos_axis;
                if (screen) to_screen_weights(world, i + 0.5, j + 0.5, vb.hits[p]);
            }
        }
    }
}

}  // namespace

raster::VisibilityBuffer trace_primary(const World& world, const Bvh& bvh) {
    const CameraModel& camera = world.camera();
    raster::VisibilityBuffer vb;
    vb.clear(camera.width(), 0, camera.height());
    const int tiles_x = (vb.width + kTile - 1) / kTile;
    const int tiles_y = (vb.height + kTile - 1) / kTile;
    parallel_chunks(0, tiles_x * tiles_y, kPixelGrain / (kTile * kTile), [&](int tile) {
        const int x0 = (tile % tiles_x) * kTile, y0 = (tile / tiles_x) * kTile;
        const int x1 = std::min(x0 + kTile, vb.width), y1 = std::min(y0 + kTile, vb.height);
        trace_tile(world, bvh, x0, x1, y0, y1, vb);
    });
    return vb;
}

void trace_streamed(const World& world, const Bvh& bvh, const raster::BlockDone& done) {
    const CameraModel& camera = world.camera();
    const int W = camera.width(), H = camera.height();
    parallel_chunks(0, (H + kTile - 1) / kTile, 1, [&](int band) {
        const int y0 = band * kTile, y1 = std::min(y0 + kTile, H);
        raster::VisibilityBuffer vb;
        vb.clear(W, y0, y1 - y0);
        for (int x0 = 0; x0 < W; x0 += kTile)
            trace_tile(world, bvh, x0, std::min(x0 + kTile, W), y0, y1, vb);
        done(vb, 0, W, y0, y1);
    });
}

}  // namespace shadecheck::renderer::raytrace
