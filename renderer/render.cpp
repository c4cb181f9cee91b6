#include "renderer/render.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <memory>
#include <optional>

#include "renderer/deadline.h"
#include "renderer/parallel.h"
#include "renderer/raster/rasterizer.h"
#include "renderer/raytrace/bvh.h"
#include "renderer/raytrace/ray_shadows.h"
#include "renderer/raytrace/raytracer.h"
#include "renderer/surface_shader.h"
#include "scene/error.h"

namespace shadecheck::renderer {

namespace {

bool any_shadowed_light(const scene::Scene& scene) {
    for (const auto& l : scene.lights)
        if (l.shadows) return true;
    return false;
}

/// Shades pixels [x0, x1) × [y0, y1) of `vb` into `out`: background
/// pixels directly, Phong mesh pixels in batches (SurfaceShader::shade_batch,
/// the same values), the rest one at a time.
void shade_block(const SurfaceShader& shader, const raster::VisibilityBuffer& vb, int x0, int x1,
                 int y0, int y1, Render& out, const Deadline& deadline) {
    deadline.check();
    // Raw pointers: stores through them cannot move the planes' own pointers,
    // so they stay in registers.
    float* const rgb = out.rgb.data();
    float* const normal = out.normal.data();
    float* const depth = out.depth.data();
    float* const object_id = out.object_id.data();
    const auto write = [&](std::size_t p, const PixelSample& s) {
        for (std::size_t c = 0; c < 3; ++c) {
            rgb[3 * p + c] = float(s.rgb[int(c)]);
            normal[3 * p + c] = float(s.normal[int(c)]);
        }
        depth[p] = s.object_id ? float(s.depth) : kBackgroundDepth;
        object_id[p] = float(s.object_id);
    };
    constexpr int kBatch = SurfaceShader::kBatch;
    const SurfaceHit* batch[kBatch];
    std::size_t pixel[kBatch];
    PixelSample samples[kBatch];
    int queued = 0, batch_mesh = -1;
    const auto flush = [&] {
        shader.shade_batch(batch_mesh, batch, queued, samples);
        for (int k = 0; k < queued; ++k) write(pixel[k], samples[k]);
        queued = 0;
    };
    const Color& background = shader.background();
    const float bg[3] = {float(background[0]), float(background[1]), float(background[2])};
    for (int j = y0; j < y1; ++j) {
        const SurfaceHit* const row = &vb.hits[vb.index(0, j)];
        const double* const row_depth = &vb.depth[vb.index(0, j)];
        constexpr double kNone = std::numeric_limits<double>::infinity();  // no hit there
        const std::size_t row_start = std::size_t(j) * std::size_t(out.width);
        for (int i = x0; i < x1;) {
            if (row_depth[i] == kNone) {
                // A run of background pixels: what shade() returns for a miss,
                // written plane by plane without a call.
                int end = i + 1;
                while (end < x1 && row_depth[end] == kNone) ++end;
                const std::size_t p0 = row_start + std::size_t(i),
                                  p1 = row_start + std::size_t(end);
                for (std::size_t p = p0; p < p1; ++p)
                    for (std::size_t c = 0; c < 3; ++c) rgb[3 * p + c] = bg[c];
                std::fill(normal + 3 * p0, normal + 3 * p1, 0.0f);
                std::fill(depth + p0, depth + p1, kBackgroundDepth);
                std::fill(object_id + p0, object_id + p1, 0.0f);
                i = end;
                continue;
            }
            const std::size_t p = row_start + std::size_t(i);
            const SurfaceHit& hit = row[i];
            if (const int m = shader.batch_mesh(hit.primitive); m >= 0) {
                if (m != batch_mesh && queued) flush();
                batch_mesh = m;
                batch[queued] = &hit;
                pixel[queued++] = p;
                if (queued == kBatch) flush();
            } else {
                write(p, shader.shade(hit, i, j));
            }
            ++i;
        }
    }
    if (queued) flush();
}

/// Whether shading needs the whole visibility buffer first: flat and Gouraud
/// terms are precomputed for what it hits.
bool terms_need_visibility(const World& world) {
    for (const MeshInstance& m : world.meshes())
        if (m.shading == scene::Shading::flat || m.shading == scene::Shading::gouraud) return true;
    return false;
}

}  // namespace

Render render(const scene::Scene& scene, const RenderOptions& options) {
    const auto start = std::chrono::steady_clock::now();
    if (options.time_limit && !(*options.time_limit > 0))
        throw Error(fmt::format("--time-limit: expected a positive number of seconds, found {:g}",
                                *options.time_limit));
    const Deadline deadline(start, options.time_limit);
    Render out;
    out.method = options.method.value_or(scene.render.method);
    out.shading = options.shading.value_or(scene.render.shading);
    out.shadows = options.shadows.value_or(scene.render.shadows);
    if (out.method == scene::Method::raytrace && out.shadows == scene::ShadowMode::map)
        throw Error(
            "--shadows map: shadow maps are a rasterizer technique; with --method "
            "raytrace use --shadows ray or none");
    out.warnings = scene.warnings;

    out.width = scene.image.width;
    out.height = scene.image.height;
    const std::size_t n = std::size_t(out.width) * std::size_t(out.height);
    out.rgb.resize(3 * n);
    out.normal.resize(3 * n);
    out.depth.resize(n);
    out.object_id.resize(n);

    const World world(scene, out.shading, options.gouraud_interpolation);
    deadline.check();
    out.choices = world.choices();
    out.warnings.insert(out.warnings.end(), world.warnings().begin(), world.warnings().end());
    const bool shadowed = out.shadows != scene::ShadowMode::none && any_shadowed_light(scene);
    // The BVH serves the ray tracer and shadow rays from either method.
    std::optional<raytrace::Bvh> bvh;
    if (out.method == scene::Method::raytrace ||
        (shadowed && out.shadows == scene::ShadowMode::ray))
        bvh.emplace(world);
    std::unique_ptr<ShadowOracle> shadows;
    if (shadowed && out.shadows == scene::ShadowMode::ray)
        shadows =
            std::make_unique<raytrace::RayShadows>(world, *bvh, options.shadow_rays_past_lights);
    if (shadowed && out.shadows == scene::ShadowMode::map)
        shadows = std::make_unique<raster::ShadowMaps>(world, options.shadow_map);
    deadline.check();
    if (terms_need_visibility(world)) {
        const raster::VisibilityBuffer vb = out.method == scene::Method::raytrace
                                                ? raytrace::trace_primary(world, *bvh)
                                                : raster::rasterize(world);
        deadline.check();
        const SurfaceShader shader(world, shadows.get(), vb.hits);
        const int rows = std::max(1, kPixelGrain / std::max(1, out.width));
        parallel_chunks(0, (out.height + rows - 1) / rows, 1, [&](int b) {
            shade_block(shader, vb, 0, out.width, b * rows, std::min(out.height, (b + 1) * rows),
                        out, deadline);
        });
    } else {
        // Each block is shaded as soon as it is visible, on the same thread.
        const SurfaceShader shader(world, shadows.get());
        const auto shade = [&](const raster::VisibilityBuffer& vb, int x0, int x1, int y0, int y1) {
            shade_block(shader, vb, x0, x1, y0, y1, out, deadline);
        };
        if (out.method == scene::Method::raytrace)
            raytrace::trace_streamed(world, *bvh, shade);
        else
            raster::rasterize_streamed(world, shade);
    }
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
}

}  // namespace shadecheck::renderer
