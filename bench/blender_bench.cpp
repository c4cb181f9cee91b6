// Blender benchmark (not a test): Blender 3.4 Cycles beside the native
// renderer (raster and raytrace) and POV-Ray 3.7, per built-in scene, in one
// run, at the same resolution and thread count. Two clocks each:
//   render - native: Render::seconds; POV-Ray: its "Trace Time";
//            Blender: the driver's own time inside bpy.ops.render.render,
//            all terms (ambient + one per light);
//   whole  - native: load + render + write the EXR in this process;
//            POV-Ray: export + every POV-Ray process; Blender: export + the
//            one Blender process (start-up, scene build, renders, EXR writes).
// Accuracy: max |native raytrace − Blender| over interior pixels (no object
// edge or normal break N·N' < 0.8 in the 3×3 neighbourhood).
//
//   blender_bench [--threads N] [--height H] [--no-povray] [SCENE.json...]
//   (default: every scene in scenes/)
#include <fmt/format.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <thread>

#include "bench_util.h"
#include "exporters/blender/exporter.h"
#include "exporters/povray/exporter.h"
#include "reference/blender.h"
#include "reference/povray.h"
#include "renderer/image_io.h"
#include "renderer/render.h"
#include "scene/error.h"
#include "scene/loader.h"
#include "tests/support/interior.h"

using namespace shadecheck;
namespace fs = std::filesystem;
using bench::Clock;
using bench::since;

namespace {

struct Args {
    int threads = int(std::max(1u, std::thread::hardware_concurrency()));
    int height = 0;  ///< 0: each scene's own
    bool povray = true;
    std::vector<fs::path> scenes;
};

Args parse_args(int argc, char** argv) {
    Args a;
    for (int k = 1; k < argc; ++k) {
        const std::string s = argv[k];
        const auto value = [&] { return bench::int_option(argc, argv, k); };
        if (s == "--threads")
            a.threads = value();
        else if (s == "--height")
            a.height = value();
        else if (s == "--no-povray")
            a.povray = false;
        else
            a.scenes.emplace_back(s);
    }
    if (a.scenes.empty()) {
        for (const auto& entry : fs::directory_iterator(SHADECHECK_SCENES))
            if (entry.path().extension() == ".json") a.scenes.push_back(entry.path());
        std::sort(a.scenes.begin(), a.scenes.end());
    }
    return a;
}

struct Timed {
    double render = 0, whole = 0;
};

scene::Scene load(const fs::path& file, int height) {
    return bench::load_at_height(file, height);
}

Timed time_native(const fs::path& file, const Args& a, scene::Method method,
                  renderer::Render& last) {
    const fs::path exr = fs::temp_directory_path() / "shadecheck-blender-bench.exr";
    const auto t0 = Clock::now();
    const scene::Scene s = load(file, a.height);
    renderer::RenderOptions o;
    o.method = method;
    last = renderer::render(s, o);
    renderer::write_exr(last, s.name, exr);
    const Timed t{last.seconds, since(t0)};
    fs::remove(exr);
    return t;
}

double interior_error(const renderer::Render& n, const reference::LinearImage& p) {
    double worst = 0;
    const auto same = [&](std::size_t q, std::size_t k) {
        return n.object_id[k] == n.object_id[q] && !renderer::normals_crease(n, q, k);
    };
    for (int j = 1; j + 1 < n.height; ++j)
        for (int i = 1; i + 1 < n.width; ++i) {
            const std::size_t q = std::size_t(j) * std::size_t(n.width) + std::size_t(i);
            if (!test::neighbourhood_agrees(n.width, n.height, i, j, same)) continue;
            for (std::size_t c = 0; c < 3; ++c)
                worst = std::max(worst, double(std::abs(n.rgb[3 * q + c] - p.at(i, j, int(c)))));
        }
    return worst;
}

void bench_scene(const fs::path& file, const Args& a) {
    const scene::Scene s = load(file, a.height);
    renderer::Render raster, raytrace;
    const Timed nr = time_native(file, a, scene::Method::raster, raster);
    const Timed nt = time_native(file, a, scene::Method::raytrace, raytrace);
    Timed pov{-1, -1};
    if (a.povray) {
        reference::PovrayOptions o;
        o.threads = a.threads;
        o.precision = reference::Precision::half;
        const auto t0 = Clock::now();
        const auto e = exporters::povray::export_scene(s);
        const double ex = since(t0);
        const auto r = reference::render_povray(e, o);
        pov = {r.trace_seconds(), ex + r.seconds()};
    }
    reference::BlenderOptions o;
    o.threads = a.threads;
    const auto t0 = Clock::now();
    const auto e = exporters::blender::export_scene(s);
    const double ex = since(t0);
    const auto b = reference::render_blender(e, o);
    const Timed bl{b.render_seconds, ex + b.seconds};
    fmt::print(
        "{:<34} {:>4}x{:<4} {:>7} | raster {:7.4f} {:7.4f} | raytrace {:7.4f} {:7.4f} | "
        "POV-Ray {:7.3f} {:7.3f} | Blender {:7.3f} {:7.3f} ({} terms) | {:.2e}\n",
        s.name, s.image.width, s.image.height, e.triangles, nr.render, nr.whole, nt.render,
        nt.whole, pov.render, pov.whole, bl.render, bl.whole, b.terms.size(),
        interior_error(raytrace, b.image));
    std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
    try {
        const Args a = parse_args(argc, argv);
        tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                    std::size_t(a.threads));
        fmt::print(
            "Blender benchmark, {} thread(s); seconds as render / whole (see the file's header); "
            "last column max |native raytrace - Blender| on interior pixels\n"
            "{:<34} {:>9} {:>7} | {:>14} | {:>16} | {:>15} | {:>15}\n",
            a.threads, "scene", "size", "Bl.tris", "raster", "raytrace", "POV-Ray", "Blender");
        for (const fs::path& f : a.scenes) bench_scene(f, a);
    } catch (const std::exception& e) {
        fmt::print(stderr, "blender_bench: error: {}\n", e.what());
        return 1;
    }
    return 0;
}
