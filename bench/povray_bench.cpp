// POV-Ray benchmark (not a test): the native renderer (raster, and raytrace
// when this build has it) against POV-Ray 3.7 on the same scenes, resolution
// and thread count. Two clocks each:
//   render - native: Render::seconds (set-up, visibility, shading);
//            POV-Ray: the "Trace Time" of its own statistics;
//   whole  - native: load + render + write the EXR, in this process;
//            POV-Ray: export + every POV-Ray process, start to exit.
// POV-Ray runs with half-float output (one process per pass, no exposure
// probe). Median of --repeat runs. Accuracy: max |native − POV-Ray| over
// interior pixels (no object edge or normal break N·N' < 0.8 in the 3×3
// neighbourhood); it includes POV-Ray's half-float output (2^-11 relative).
//
//   povray_bench [--threads N] [--height H] [--repeat R] [SCENE.json...]
#include <fmt/format.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <thread>

#include "exporters/povray/exporter.h"
#include "reference/povray.h"
#include "renderer/image_io.h"
#include "renderer/render.h"
#include "scene/error.h"
#include "scene/loader.h"

using namespace shadecheck;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

struct Args {
    int threads = int(std::max(1u, std::thread::hardware_concurrency()));
    int height = 0;  ///< 0: each scene's own
    int repeat = 3;
    std::vector<fs::path> scenes;
};

Args parse_args(int argc, char** argv) {
    Args a;
    for (int k = 1; k < argc; ++k) {
        const std::string s = argv[k];
        const auto value = [&] {
            if (k + 1 >= argc) throw Error(fmt::format("{}: expected a value after it", s));
            return std::stoi(argv[++k]);
        };
        if (s == "--threads")
            a.threads = value();
        else if (s == "--height")
            a.height = value();
        else if (s == "--repeat")
            a.repeat = std::max(1, value());
        else
            a.scenes.emplace_back(s);
    }
    if (a.scenes.empty())
        for (const char* n : {"teapot-phong", "shadow-sphere-on-plane", "phong-m11", "classroom"})
            a.scenes.push_back(fs::path(SHADECHECK_SCENES) / (std::string(n) + ".json"));
    return a;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

double since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

struct Timed {
    double render = 0, whole = 0;
};

/// Native: median render and whole (load + render + write) times; the last render.
Timed time_native(const fs::path& file, const Args& a, scene::Method method,
                  renderer::Render& last) {
    std::vector<double> render, whole;
    const fs::path exr = fs::temp_directory_path() / "shadecheck-povray-bench.exr";
    for (int r = 0; r < a.repeat; ++r) {
        const auto t0 = Clock::now();
        scene::Scene s = scene::load_scene(file);
        if (a.height > 0) {
            const double aspect = double(s.image.width) / s.image.height;
            s.image = {int(std::lround(a.height * aspect)), a.height};
        }
        renderer::RenderOptions o;
        o.method = method;
        last = renderer::render(s, o);
        renderer::write_exr(last, s.name, exr);
        whole.push_back(since(t0));
        render.push_back(last.seconds);
    }
    fs::remove(exr);
    return {median(render), median(whole)};
}

Timed time_povray(const scene::Scene& s, const Args& a, reference::LinearImage& last) {
    reference::PovrayOptions o;
    o.threads = a.threads;
    o.precision = reference::Precision::half;
    std::vector<double> render, whole;
    for (int r = 0; r < a.repeat; ++r) {
        const auto t0 = Clock::now();
        const auto e = exporters::povray::export_scene(s);
        const double export_seconds = since(t0);
        const reference::PovrayResult res = reference::render_povray(e, o);
        render.push_back(res.trace_seconds());
        whole.push_back(export_seconds + res.seconds());
        last = res.image;
    }
    return {median(render), median(whole)};
}

double interior_error(const renderer::Render& n, const reference::LinearImage& p) {
    double worst = 0;
    for (int j = 1; j + 1 < n.height; ++j)
        for (int i = 1; i + 1 < n.width; ++i) {
            const std::size_t q = std::size_t(j) * std::size_t(n.width) + std::size_t(i);
            bool edge = false;
            for (int dj = -1; dj <= 1; ++dj)
                for (int di = -1; di <= 1; ++di) {
                    const std::size_t k =
                        std::size_t(j + dj) * std::size_t(n.width) + std::size_t(i + di);
                    const float dot = n.normal[3 * k] * n.normal[3 * q] +
                                      n.normal[3 * k + 1] * n.normal[3 * q + 1] +
                                      n.normal[3 * k + 2] * n.normal[3 * q + 2];
                    edge |= n.object_id[k] != n.object_id[q] ||
                            (n.object_id[k] && n.object_id[q] && dot < 0.8f);
                }
            if (edge) continue;
            for (std::size_t c = 0; c < 3; ++c)
                worst = std::max(worst, double(std::abs(n.rgb[3 * q + c] - p.at(i, j, int(c)))));
        }
    return worst;
}

void bench_scene(const fs::path& file, const Args& a) {
    scene::Scene s = scene::load_scene(file);
    if (a.height > 0) {
        const double aspect = double(s.image.width) / s.image.height;
        s.image = {int(std::lround(a.height * aspect)), a.height};
    }
    reference::LinearImage pov_image;
    const Timed pov = time_povray(s, a, pov_image);
    fmt::print("{:<26} {:>4}x{:<4} {:>2} thr  POV-Ray      render {:8.4f} s  whole {:8.4f} s\n",
               s.name, s.image.width, s.image.height, a.threads, pov.render, pov.whole);
    for (const scene::Method m : {scene::Method::raster, scene::Method::raytrace}) {
        renderer::Render last;
        Timed t;
        try {
            t = time_native(file, a, m, last);
        } catch (const Error& e) {
            fmt::print("{:<26} native {}: not available ({})\n", "", scene::to_string(m), e.what());
            continue;
        }
        fmt::print(
            "{:<26} {:>16}  native {:<8} render {:8.4f} s  whole {:8.4f} s  "
            "POV-Ray/native: render {:7.1f}x  whole {:7.1f}x  max|native-POV-Ray| {:.2e}\n",
            "", "", scene::to_string(m), t.render, t.whole, pov.render / t.render,
            pov.whole / t.whole, interior_error(last, pov_image));
    }
}

}  // namespace

int main(int argc, char** argv) {
    try {
        const Args a = parse_args(argc, argv);
        tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                    std::size_t(a.threads));
        fmt::print(
            "POV-Ray benchmark: median of {} run(s); POV-Ray render = its Trace Time, "
            "whole = export + processes; native whole = load + render + write EXR\n",
            a.repeat);
        for (const fs::path& f : a.scenes) bench_scene(f, a);
    } catch (const std::exception& e) {
        fmt::print(stderr, "povray_bench: error: {}\n", e.what());
        return 1;
    }
    return 0;
}
