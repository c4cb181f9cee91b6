// Ray-tracing benchmark (not a test): BVH build time, primary and shadow rays
// per second on the teapot (standing on a two-triangle floor, one point light)
// at 512×512, and time per ray against triangle count (the teapot tessellated
// ever finer: same picture, more triangles) to show near-logarithmic growth.
// Shadow rays: one any_hit per primary hit toward the light. Best of 3 runs.
#include <fmt/format.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <functional>

#include "renderer/raytrace/bvh.h"
#include "renderer/raytrace/raytracer.h"
#include "renderer/world.h"
#include "scene/teapot.h"
#include "scene/tessellate.h"

using namespace shadecheck;
using renderer::raytrace::Bvh;

namespace {

const Vec3 kLight(5, 6, 8);

scene::Scene teapot_scene(int subdivisions, int size) {
    scene::Scene s;
    s.name = "bench-teapot";
    s.image = {size, size};
    s.camera.position = Vec3(0, 3, 8);
    s.camera.look_at = Vec3(0, 1.4, 0);
    s.camera.fov_y_deg = 40;
    scene::Material m;
    m.ka = 0.2, m.kd = 0.6, m.ks = 0.4, m.m = 30;
    s.materials.push_back(m);
    scene::Light l;
    l.position = kLight;
    s.lights.push_back(l);
    scene::Object teapot;
    teapot.shape = scene::Teapot{subdivisions};
    teapot.mesh = scene::teapot_mesh(subdivisions);
    s.objects.push_back(std::move(teapot));
    scene::Object floor;
    const scene::Plane plane{Vec3::Zero(), Vec3::UnitY(), 14};
    floor.shape = plane;
    floor.mesh = scene::plane_mesh(plane);
    s.objects.push_back(std::move(floor));
    return s;
}

/// Wall-clock and process CPU seconds, each the best of 3 runs. On a shared
/// machine CPU time is the steadier measure of the work done (1 thread).
struct Seconds {
    double wall = 1e300, cpu = 1e300;
};

Seconds best_of_3(const std::function<void()>& f) {
    Seconds best;
    for (int run = 0; run < 3; ++run) {
        const auto t0 = std::chrono::steady_clock::now();
        const std::clock_t c0 = std::clock();
        f();
        const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
        const auto wall = std::chrono::steady_clock::now() - t0;
        best.wall = std::min(best.wall, std::chrono::duration<double>(wall).count());
        best.cpu = std::min(best.cpu, cpu);
    }
    return best;
}

/// Shadow rays toward the light from every primary hit; returns how many were cast.
std::size_t cast_shadow_rays(const renderer::World& world, const Bvh& bvh,
                             const renderer::raster::VisibilityBuffer& vb,
                             std::atomic<std::size_t>& occluded) {
    std::atomic<std::size_t> cast{0};
    tbb::parallel_for(0, vb.height, [&](int j) {
        std::size_t n = 0, blocked = 0;
        for (int i = 0; i < vb.width; ++i) {
            const renderer::SurfaceHit& h =
                vb.hits[std::size_t(j) * std::size_t(vb.width) + std::size_t(i)];
            if (h.primitive == renderer::kNoPrimitive) continue;
            const renderer::Ray primary = world.camera().ray(i + 0.5, j + 0.5);
            const Vec3 P = primary.o + h.t * primary.d;
            const Vec3 to_light = kLight - P;
            const double d = to_light.norm();
            ++n;
            blocked += bvh.any_hit({P, to_light / d}, 1e-9 * d, d, h.primitive);
        }
        cast += n;
        occluded += blocked;
    });
    return cast;
}

struct Measure {
    std::size_t triangles = 0, primary_rays = 0, shadow_rays = 0, occluded = 0;
    renderer::raytrace::BvhStats bvh;
    Seconds primary, shadow;
};

Measure measure(int subdivisions, int size) {
    const scene::Scene s = teapot_scene(subdivisions, size);
    const renderer::World world(s, scene::Shading::phong);
    Measure m;
    m.triangles = world.triangle_count();
    double build = 1e300;
    for (int run = 0; run < 2; ++run) build = std::min(build, Bvh(world).stats().build_seconds);
    const Bvh bvh(world);
    m.bvh = bvh.stats();
    m.bvh.build_seconds = std::min(build, m.bvh.build_seconds);
    renderer::raster::VisibilityBuffer vb;
    m.primary = best_of_3([&] { vb = renderer::raytrace::trace_primary(world, bvh); });
    m.primary_rays = vb.hits.size();
    std::atomic<std::size_t> occluded{0};
    m.shadow = best_of_3([&] {
        occluded = 0;
        m.shadow_rays = cast_shadow_rays(world, bvh, vb, occluded);
    });
    m.occluded = occluded;
    return m;
}

void throughput_table(int threads) {
    fmt::print("Throughput at 512x512, {} threads (teapot + 2-triangle floor, one point light)\n",
               threads);
    fmt::print("{:<10} {:>10} {:>9} {:>9} {:>6} {:>10} {:>10} {:>8} {:>10} {:>10}\n", "teapot",
               "triangles", "build s", "nodes", "depth", "primary", "Mrays/s", "hit %", "shadow",
               "Mrays/s");
    for (int sub : {40, 126}) {
        const Measure m = measure(sub, 512);
        fmt::print(
            "{:<10} {:>10} {:>9.3f} {:>9} {:>6} {:>10} {:>10.2f} {:>8.1f} {:>10} {:>10.2f}\n",
            fmt::format("s={}", sub), m.triangles, m.bvh.build_seconds, m.bvh.nodes,
            m.bvh.max_depth, m.primary_rays, m.primary_rays / m.primary.wall / 1e6,
            100.0 * m.shadow_rays / m.primary_rays, m.shadow_rays,
            m.shadow_rays / m.shadow.wall / 1e6);
    }
}

void scaling_table() {
    fmt::print(
        "\nTime per ray against triangle count, 1 thread, 512x512 (same picture, finer "
        "tessellation); ns per ray, wall clock and CPU\n");
    fmt::print("{:<10} {:>10} {:>7} {:>8} {:>9} {:>6} {:>13} {:>13} {:>13} {:>13} {:>11}\n",
               "teapot", "triangles", "log2 N", "build s", "nodes", "depth", "primary wall",
               "primary cpu", "shadow wall", "shadow cpu", "cpu/log2 N");
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    for (int sub : {4, 13, 40, 126, 250}) {
        const Measure m = measure(sub, 512);
        const double lg = std::log2(double(m.triangles));
        const double rays = double(m.primary_rays), shadows = double(m.shadow_rays);
        fmt::print(
            "{:<10} {:>10} {:>7.1f} {:>8.3f} {:>9} {:>6} {:>13.1f} {:>13.1f} {:>13.1f} {:>13.1f} "
            "{:>11.2f}\n",
            fmt::format("s={}", sub), m.triangles, lg, m.bvh.build_seconds, m.bvh.nodes,
            m.bvh.max_depth, 1e9 * m.primary.wall / rays, 1e9 * m.primary.cpu / rays,
            1e9 * m.shadow.wall / shadows, 1e9 * m.shadow.cpu / shadows,
            1e9 * m.primary.cpu / rays / lg);
    }
}

}  // namespace

int main() {
    throughput_table(tbb::info::default_concurrency());
    scaling_table();
    return 0;
}
