// Raster benchmark (not a test): the teapot at ≥ 100k triangles, 512×512,
// three lights, flat / Gouraud / Phong; then how time grows with triangles
// and with pixels. Prints triangles/s and pixels/s. Best of 3 runs each.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>

#include "renderer/raster/rasterizer.h"
#include "renderer/render.h"
#include "scene/teapot.h"

using namespace shadecheck;

namespace {

scene::Scene teapot_scene(int subdivisions, int size) {
    scene::Scene s;
    s.name = "bench-teapot";
    s.image = {size, size};
    s.camera.position = Vec3(0, 3, 8);
    s.camera.look_at = Vec3(0, 1.4, 0);
    s.camera.fov_y_deg = 40;
    s.ambient = Color::Constant(0.1);
    scene::Material m;
    m.ka = 0.2, m.kd = 0.6, m.ks = 0.4, m.m = 30;
    s.materials.push_back(m);
    for (const Vec3& p : {Vec3(5, 6, 8), Vec3(-6, 3, 4), Vec3(0, 8, -5)}) {
        scene::Light l;
        l.position = p;
        l.intensity = Color::Constant(0.5);
        l.shadows = false;
        s.lights.push_back(l);
    }
    scene::Object o;
    o.shape = scene::Teapot{subdivisions};
    o.mesh = scene::teapot_mesh(subdivisions);
    s.objects.push_back(std::move(o));
    s.render.shadows = scene::ShadowMode::none;
    return s;
}

struct Timing {
    double total = 1e300, visibility = 1e300;
};

Timing time_render(const scene::Scene& s, scene::Shading shading) {
    Timing best;
    renderer::RenderOptions o;
    o.shading = shading;
    for (int run = 0; run < 3; ++run) {
        best.total = std::min(best.total, renderer::render(s, o).seconds);
        const renderer::World world(s, shading);
        const auto t0 = std::chrono::steady_clock::now();
        renderer::raster::rasterize(world);
        best.visibility =
            std::min(best.visibility,
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    return best;
}

void row(const char* label, const scene::Scene& s, scene::Shading shading) {
    const double tris = double(s.objects[0].mesh.triangle_count());
    const double pixels = double(s.image.width) * s.image.height;
    const Timing t = time_render(s, shading);
    fmt::print("{:<24} {:>9.0f} {:>9} {:>8} {:>10.2f} {:>12.2f} {:>10.2f} {:>10.2f}\n", label, tris,
               fmt::format("{}x{}", s.image.width, s.image.height), scene::to_string(shading),
               1e3 * t.total, 1e3 * t.visibility, tris / t.visibility / 1e6,
               pixels / t.total / 1e6);
}

}  // namespace

int main() {
    fmt::print("{:<24} {:>9} {:>9} {:>8} {:>10} {:>12} {:>10} {:>10}\n", "case", "triangles",
               "pixels", "shading", "total ms", "raster ms", "Mtri/s", "Mpix/s");
    const scene::Scene base = teapot_scene(40, 512);
    for (auto shading : {scene::Shading::flat, scene::Shading::gouraud, scene::Shading::phong})
        row("teapot s=40", base, shading);
    for (int sub : {10, 20, 40, 80, 160})
        row(fmt::format("triangles s={}", sub).c_str(), teapot_scene(sub, 512),
            scene::Shading::phong);
    for (int size : {256, 512, 1024, 2048})
        row(fmt::format("pixels {}", size).c_str(), teapot_scene(40, size), scene::Shading::phong);
    return 0;
}
