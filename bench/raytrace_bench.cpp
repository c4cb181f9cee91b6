// Ray-tracing benchmark (not a test): BVH build time, primary and shadow rays
// per second on the teapot (standing on a two-triangle floor, one point light)
// at 512×512, and time per ray against triangle count (the teapot tessellated
// ever finer: same picture, more triangles) to show near-logarithmic growth.
// Shadow rays: one any_hit per primary hit toward the light. Best of 3 runs.
// nodes4: the BVH's 4-wide nodes; depth: of the binary tree they collapse.
//
// Then the same rays through Embree 3 (Debian's libembree-dev, a benchmark-
// only dependency: nothing of shadecheck links it), side by side on the
// 102k-triangle teapot (s=40) and the 1M-triangle one (s=126): both tracers
// run in the same harness (rows in parallel with TBB, the camera's rays,
// single rays: closest_hit against rtcIntersect1, any_hit against
// rtcOccluded1), on 1 thread and on every core, and the ratio is printed
// beside the goal (within 2x of Embree, issue 19).
#include <embree3/rtcore.h>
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
#include <limits>
#include <string>

#include "renderer/camera.h"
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
               "triangles", "build s", "nodes4", "depth", "primary", "Mrays/s", "hit %", "shadow",
               "Mrays/s");
    for (int sub : {40, 126}) {
        const Measure m = measure(sub, 512);
        fmt::print(
            "{:<10} {:>10} {:>9.3f} {:>9} {:>6} {:>10} {:>10.2f} {:>8.1f} {:>10} {:>10.2f}\n",
            fmt::format("s={}", sub), m.triangles, m.bvh.build_seconds, m.bvh.wide_nodes,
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
               "teapot", "triangles", "log2 N", "build s", "nodes4", "depth", "primary wall",
               "primary cpu", "shadow wall", "shadow cpu", "cpu/log2 N");
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    for (int sub : {4, 13, 40, 126, 250}) {
        const Measure m = measure(sub, 512);
        const double lg = std::log2(double(m.triangles));
        const double rays = double(m.primary_rays), shadows = double(m.shadow_rays);
        fmt::print(
            "{:<10} {:>10} {:>7.1f} {:>8.3f} {:>9} {:>6} {:>13.1f} {:>13.1f} {:>13.1f} {:>13.1f} "
            "{:>11.2f}\n",
            fmt::format("s={}", sub), m.triangles, lg, m.bvh.build_seconds, m.bvh.wide_nodes,
            m.bvh.max_depth, 1e9 * m.primary.wall / rays, 1e9 * m.primary.cpu / rays,
            1e9 * m.shadow.wall / shadows, 1e9 * m.shadow.cpu / shadows,
            1e9 * m.primary.cpu / rays / lg);
    }
}

// ------------------------------------------------------------- Embree

/// One Embree triangle geometry per mesh of `world`, in world space (float
/// vertices: what Embree takes). geom_first[geomID] is the mesh's first
/// World primitive, so that hits can be compared with ours.
struct EmbreeScene {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::vector<std::uint32_t> geom_first;
    double build_seconds = 0;

    explicit EmbreeScene(const renderer::World& world) {
        device = rtcNewDevice(nullptr);
        const auto t0 = std::chrono::steady_clock::now();
        scene = rtcNewScene(device);
        for (const renderer::MeshInstance& m : world.meshes()) {
            RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
            auto* v = static_cast<float*>(
                rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                        3 * sizeof(float), m.mesh.positions.size()));
            for (std::size_t k = 0; k < m.mesh.positions.size(); ++k)
                for (int c = 0; c < 3; ++c)
                    v[3 * k + std::size_t(c)] = float(m.mesh.positions[k][c]);
            auto* ix = static_cast<unsigned*>(
                rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                        3 * sizeof(unsigned), m.mesh.triangles.size()));
            for (std::size_t t = 0; t < m.mesh.triangles.size(); ++t)
                for (int c = 0; c < 3; ++c)
                    ix[3 * t + std::size_t(c)] = m.mesh.triangles[t][std::size_t(c)];
            rtcCommitGeometry(g);
            const unsigned id = rtcAttachGeometry(scene, g);
            rtcReleaseGeometry(g);
            if (geom_first.size() <= id) geom_first.resize(id + 1);
            geom_first[id] = m.first_primitive;
        }
        rtcCommitScene(scene);
        build_seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    ~EmbreeScene() {
        rtcReleaseScene(scene);
        rtcReleaseDevice(device);
    }
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;

    /// The World primitive Embree hits along `ray` in (t_min, ∞), or kNoPrimitive.
    std::uint32_t closest(const renderer::Ray& ray, double t_min, double& t) const {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        RTCRayHit rh{};
        rh.ray.org_x = float(ray.o.x()), rh.ray.org_y = float(ray.o.y());
        rh.ray.org_z = float(ray.o.z());
        rh.ray.dir_x = float(ray.d.x()), rh.ray.dir_y = float(ray.d.y());
        rh.ray.dir_z = float(ray.d.z());
        rh.ray.tnear = float(t_min);
        rh.ray.tfar = std::numeric_limits<float>::infinity();
        rh.ray.mask = ~0u;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(scene, &ctx, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return renderer::kNoPrimitive;
        t = rh.ray.tfar;
        return geom_first[rh.hit.geomID] + rh.hit.primID;
    }
    bool occluded(const Vec3& o, const Vec3& d, double t_min, double t_max) const {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        RTCRay r{};
        r.org_x = float(o.x()), r.org_y = float(o.y()), r.org_z = float(o.z());
        r.dir_x = float(d.x()), r.dir_y = float(d.y()), r.dir_z = float(d.z());
        r.tnear = float(t_min);
        r.tfar = float(t_max);
        r.mask = ~0u;
        rtcOccluded1(scene, &ctx, &r);
        return r.tfar < 0;  // Embree sets tfar to -inf when occluded
    }
};

/// Primary rays of every pixel, rows in parallel, through `closest(ray,
/// t_min)` (which returns the primitive hit); fills prim per pixel.
template <class Closest>
void trace_all(const renderer::World& world, std::vector<std::uint32_t>& prim,
               std::vector<double>& t, const Closest& closest) {
    const renderer::CameraModel& cam = world.camera();
    const int W = cam.width(), H = cam.height();
    prim.assign(std::size_t(W) * std::size_t(H), renderer::kNoPrimitive);
    t.assign(prim.size(), 0.0);
    tbb::parallel_for(0, H, [&](int j) {
        for (int i = 0; i < W; ++i) {
            const renderer::Ray ray = cam.ray(i + 0.5, j + 0.5);
            const double t_min = cam.near() / ray.d.dot(cam.forward());
            const std::size_t p = std::size_t(j) * std::size_t(W) + std::size_t(i);
            prim[p] = closest(ray, t_min, t[p]);
        }
    });
}

/// Shadow rays toward the light from each hit of `prim`/`t`, rows in
/// parallel; returns how many were occluded.
template <class Occluded>
std::size_t shadow_all(const renderer::World& world, const std::vector<std::uint32_t>& prim,
                       const std::vector<double>& t, const Occluded& occluded) {
    const renderer::CameraModel& cam = world.camera();
    const int W = cam.width(), H = cam.height();
    std::atomic<std::size_t> blocked{0};
    tbb::parallel_for(0, H, [&](int j) {
        std::size_t b = 0;
        for (int i = 0; i < W; ++i) {
            const std::size_t p = std::size_t(j) * std::size_t(W) + std::size_t(i);
            if (prim[p] == renderer::kNoPrimitive) continue;
            const renderer::Ray ray = cam.ray(i + 0.5, j + 0.5);
            const Vec3 P = ray.o + t[p] * ray.d;
            const Vec3 to_light = kLight - P;
            const double d = to_light.norm();
            b += occluded(P, Vec3(to_light / d), d, prim[p]);
        }
        blocked += b;
    });
    return blocked;
}

struct Side {
    double primary_mrays = 0, shadow_mrays = 0;
    std::size_t hits = 0, occluded = 0;
};

void embree_table() {
    fmt::print(
        "\nshadecheck against Embree 3.13 at 512x512, the same single rays in the same harness "
        "(primary: closest hit; shadow: any hit toward the light from each primary hit).\n"
        "Mrays per CPU-second (the work; steady on a shared machine), best of 3; ratio = Embree / "
        "shadecheck (goal <= 2); wall-clock ratios after them\n");
    fmt::print(
        "{:<8} {:>9} {:>7} {:>8} {:>8} {:>9} {:>9} {:>9} {:>9} {:>7} {:>7} {:>7} {:>7} {:>7}\n",
        "teapot", "triangles", "threads", "build s", "Embree", "primary", "Embree", "shadow",
        "Embree", "ratio P", "ratio S", "wall P", "wall S", "same %");
    for (int sub : {40, 126}) {
        const scene::Scene s = teapot_scene(sub, 512);
        const renderer::World world(s, scene::Shading::phong);
        const Bvh bvh(world);
        const EmbreeScene embree(world);
        for (int threads : {1, int(tbb::info::default_concurrency())}) {
            const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                            std::size_t(threads));
            std::vector<std::uint32_t> ours_prim, their_prim;
            std::vector<double> ours_t, their_t;
            const auto ours_closest = [&](const renderer::Ray& r, double t_min, double& t) {
                const auto h = bvh.closest_hit(r, t_min, std::numeric_limits<double>::infinity());
                if (!h) return renderer::kNoPrimitive;
                t = h->t;
                return h->primitive;
            };
            const auto their_closest = [&](const renderer::Ray& r, double t_min, double& t) {
                return embree.closest(r, t_min, t);
            };
            const Seconds p_ours =
                best_of_3([&] { trace_all(world, ours_prim, ours_t, ours_closest); });
            const Seconds p_theirs =
                best_of_3([&] { trace_all(world, their_prim, their_t, their_closest); });
            std::size_t same = 0, hits = 0;
            for (std::size_t p = 0; p < ours_prim.size(); ++p) {
                same += ours_prim[p] == their_prim[p];
                hits += ours_prim[p] != renderer::kNoPrimitive;
            }
            // Both from our hits, so that both cast the same shadow rays. Ours
            // skips the primitive it leaves; Embree, with no such test, starts
            // at 1e-4·d, the usual offset against self-hits in float.
            std::size_t ours_blocked = 0, their_blocked = 0;
            const Seconds s_ours = best_of_3([&] {
                ours_blocked =
                    shadow_all(world, ours_prim, ours_t,
                               [&](const Vec3& P, const Vec3& L, double d, std::uint32_t from) {
                                   return bvh.any_hit({P, L}, 1e-9 * d, d, from);
                               });
            });
            const Seconds s_theirs = best_of_3([&] {
                their_blocked =
                    shadow_all(world, ours_prim, ours_t,
                               [&](const Vec3& P, const Vec3& L, double d, std::uint32_t) {
                                   return embree.occluded(P, L, 1e-4 * d, d);
                               });
            });
            const double rays = double(ours_prim.size()), shadows = double(hits);
            const double po = rays / p_ours.cpu / 1e6, pt = rays / p_theirs.cpu / 1e6;
            const double so = shadows / s_ours.cpu / 1e6, st = shadows / s_theirs.cpu / 1e6;
            fmt::print(
                "{:<8} {:>9} {:>7} {:>8.3f} {:>8.3f} {:>9.2f} {:>9.2f} {:>9.2f} {:>9.2f} {:>7.2f} "
                "{:>7.2f} {:>7.2f} {:>7.2f} {:>7.2f}\n",
                fmt::format("s={}", sub), world.triangle_count(), threads,
                bvh.stats().build_seconds, embree.build_seconds, po, pt, so, st, pt / po, st / so,
                p_ours.wall / p_theirs.wall, s_ours.wall / s_theirs.wall,
                100.0 * double(same) / rays);
            if (ours_blocked != their_blocked)
                fmt::print(
                    "         occluded: ours {}, Embree {} (float offsets differ at grazing "
                    "light)\n",
                    ours_blocked, their_blocked);
        }
    }
}

}  // namespace

int main(int argc, char** argv) {
    // --embree: only the comparison with Embree (the tables above take minutes).
    const bool embree_only = argc > 1 && std::string(argv[1]) == "--embree";
    if (!embree_only) {
        throughput_table(tbb::info::default_concurrency());
        scaling_table();
    }
    embree_table();
    return 0;
}
