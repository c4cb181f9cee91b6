#include "renderer/render.h"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <chrono>

#include "renderer/raster/rasterizer.h"
#include "renderer/surface_shader.h"
#include "scene/error.h"

namespace shadecheck::renderer {

namespace {

std::vector<std::string> shadow_warnings(const scene::Scene& scene, scene::ShadowMode mode) {
    std::vector<std::string> out;
    if (mode == scene::ShadowMode::none) return out;
    for (std::size_t l = 0; l < scene.lights.size(); ++l)
        if (scene.lights[l].shadows)
            out.push_back(fmt::format(
                "lights[{}]: shadows are requested but not implemented yet; rendered unshadowed "
                "(S = 1)",
                l));
    return out;
}

void shade_pixels(const World& world, const raster::VisibilityBuffer& vb, Render& out) {
    const SurfaceShader shader(world);
    const CameraModel& camera = world.camera();
    tbb::parallel_for(0, out.height, [&](int j) {
        for (int i = 0; i < out.width; ++i) {
            const std::size_t p = std::size_t(j) * std::size_t(out.width) + std::size_t(i);
            const PixelSample s = shader.shade(vb.hits[p], camera.ray(i + 0.5, j + 0.5));
            for (int c = 0; c < 3; ++c) {
                out.rgb[3 * p + std::size_t(c)] = float(s.rgb[c]);
                out.normal[3 * p + std::size_t(c)] = float(s.normal[c]);
            }
            out.depth[p] = s.object_id ? float(s.depth) : kBackgroundDepth;
            out.object_id[p] = float(s.object_id);
        }
    });
}

}  // namespace

Render render(const scene::Scene& scene, const RenderOptions& options) {
    const auto start = std::chrono::steady_clock::now();
    Render out;
    out.method = options.method.value_or(scene.render.method);
    out.shading = options.shading.value_or(scene.render.shading);
    if (out.method != scene::Method::raster)
        throw Error(fmt::format("--method {}: not available yet; this build renders with 'raster'",
                                scene::to_string(out.method)));
    out.warnings = scene.warnings;
    for (auto& w : shadow_warnings(scene, options.shadows.value_or(scene.render.shadows)))
        out.warnings.push_back(std::move(w));

    out.width = scene.image.width;
    out.height = scene.image.height;
    const std::size_t n = std::size_t(out.width) * std::size_t(out.height);
    out.rgb.resize(3 * n);
    out.normal.resize(3 * n);
    out.depth.resize(n);
    out.object_id.resize(n);

    const World world(scene, out.shading);
    out.choices = world.choices();
    const raster::VisibilityBuffer vb = raster::rasterize(world);
    shade_pixels(world, vb, out);
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
}

}  // namespace shadecheck::renderer
