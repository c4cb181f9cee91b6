// POV-Ray benchmark (not a test): the native renderer (raster and raytrace)
// against POV-Ray 3.7 on the same scenes, resolution and thread count, in one
// run. Clocks, each the median of --repeat runs:
//   render - native: Render::seconds (set-up, visibility, shading: all of
//            renderer::render, output buffers included), wall, and the
//            process CPU time it took, after one untimed warm-up render
//            (whose time is printed as `first`);
//            POV-Ray: the "Trace Time" of its own statistics (wall) and the
//            CPU-seconds it reports beside it; its parse time is left out.
//   whole  - native: load + render + write the EXR, in this process (no
//            process start-up); and `process`: a `shadecheck render SCENE
//            -o OUT.exr --method M -q` process, start to exit (it uses every
//            hardware thread: the same count only with --threads = nproc;
//            not measured with --height, as the command renders the file,
//            nor with --native-only);
//            POV-Ray: export + every POV-Ray process, start to exit.
// POV-Ray writes exposure-scaled 16-bit PNG with the exposure given (1.05 ×
// the closed form's maximum), so each pass is one process and its output
// error is ≤ k/131070. Native links the allocator the shadecheck command
// ships with (util/allocator.cpp).
//
// Accuracy: each image against the scene's closed form (bench/closed_form.h),
// the max absolute error over pixels whose 3×3 neighbourhood holds no edge,
// crease or shadow boundary of the closed form; and max|native − POV-Ray| on
// the same pixels. Then the issue #4 goals: raster ≥ 20× POV-Ray's render on
// teapot-phong, raytrace ≥ 3× on shadow-sphere-on-plane, each at an error no
// larger than POV-Ray's.
//
//   povray_bench [--threads N] [--height H] [--repeat R] [--native-only]
//                [--method raster|raytrace] [SCENE.json...]
#include <fmt/format.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "bench_util.h"
#include "closed_form.h"
#include "exporters/povray/exporter.h"
#include "reference/povray.h"
#include "renderer/image_io.h"
#include "renderer/render.h"
#include "scene/error.h"
#include "scene/loader.h"

using namespace shadecheck;
namespace fs = std::filesystem;
using bench::Clock;
using bench::cpu_now;
using bench::load_average;
using bench::median;
using bench::since;

namespace {

struct Args {
    int threads = int(std::max(1u, std::thread::hardware_concurrency()));
    int height = 0;  ///< 0: each scene's own
    int repeat = 3;
    bool povray = true;  ///< --native-only: skip POV-Ray and the closed form (for profiling)
    std::vector<scene::Method> methods = {scene::Method::raster, scene::Method::raytrace};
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
        else if (s == "--repeat")
            a.repeat = std::max(1, value());
        else if (s == "--native-only")
            a.povray = false;
        else if (s == "--method" && k + 1 < argc) {
            const auto m = scene::method_from_string(argv[++k]);
            if (!m) throw Error(fmt::format("--method {}: expected raster or raytrace", argv[k]));
            a.methods = {*m};
        } else
            a.scenes.emplace_back(s);
    }
    if (a.scenes.empty())
        for (const char* n : {"teapot-phong", "shadow-sphere-on-plane", "phong-m11", "classroom"})
            a.scenes.push_back(fs::path(SHADECHECK_SCENES) / (std::string(n) + ".json"));
    return a;
}

scene::Scene load(const fs::path& file, const Args& a) {
    return bench::load_at_height(file, a.height);
}

struct Timed {
    double render = 0, render_cpu = 0, whole = 0;
    double process = 0;  ///< native: the shadecheck command, start to exit
    double first = 0;    ///< native: the untimed warm-up render, the process's first of the scene
    double error = -1;   ///< against the closed form; −1: not measured
};

/// Native: median render (wall, CPU) and whole (load + render + write) times; the last render.
Timed time_native(const fs::path& file, const Args& a, scene::Method method,
                  renderer::Render& last) {
    double first = 0;
    std::vector<double> render, cpu, whole;
    const fs::path exr = fs::temp_directory_path() / "shadecheck-povray-bench.exr";
    // One untimed render first: the repeats measure the renderer in steady
    // state, not the process's first touch of its buffers and code (reported
    // apart as `first`; POV-Ray's Trace Time follows its own parse, which has
    // warmed its process).
    {
        renderer::RenderOptions o;
        o.method = method;
        first = renderer::render(load(file, a), o).seconds;
    }
    for (int r = 0; r < a.repeat; ++r) {
        const auto t0 = Clock::now();
        const scene::Scene s = load(file, a);
        renderer::RenderOptions o;
        o.method = method;
        const double c0 = cpu_now();
        last = renderer::render(s, o);
        cpu.push_back(cpu_now() - c0);
        renderer::write_exr(last, s.name, exr);
        whole.push_back(since(t0));
        render.push_back(last.seconds);
    }
    std::vector<double> process;
    for (int r = 0; r < a.repeat && a.height == 0 && a.povray; ++r) {
        const std::string cmd =
            fmt::format("'{}' render '{}' -o '{}' --method {} -q", SHADECHECK_BINARY, file.string(),
                        exr.string(), scene::to_string(method));
        const auto t0 = Clock::now();
        if (std::system(cmd.c_str()) != 0) throw Error(fmt::format("{}: failed", cmd));
        process.push_back(since(t0));
    }
    fs::remove(exr);
    return {median(render), median(cpu), median(whole), process.empty() ? 0.0 : median(process),
            first};
}

Timed time_povray(const scene::Scene& s, const Args& a, double exposure,
                  reference::LinearImage& last) {
    reference::PovrayOptions o;
    o.threads = a.threads;
    o.precision = reference::Precision::png16;
    o.exposure = exposure;
    std::vector<double> render, cpu, whole;
    for (int r = 0; r < a.repeat; ++r) {
        const auto t0 = Clock::now();
        const auto e = exporters::povray::export_scene(s);
        const double export_seconds = since(t0);
        const reference::PovrayResult res = reference::render_povray(e, o);
        render.push_back(res.trace_seconds());
        cpu.push_back(res.trace_cpu_seconds());
        whole.push_back(export_seconds + res.seconds());
        last = res.image;
    }
    return {median(render), median(cpu), median(whole)};
}

/// max |a − b| over the closed form's interior pixels.
double interior_difference(const bench::ClosedForm& cf, const float* a, const float* b) {
    double worst = 0;
    for (std::size_t p = 0; p < cf.interior.size(); ++p)
        if (cf.interior[p])
            for (std::size_t c = 0; c < 3; ++c)
                worst = std::max(worst, double(std::abs(a[3 * p + c] - b[3 * p + c])));
    return worst;
}

std::string error_text(double e) {
    return e < 0 ? std::string("n/a") : fmt::format("{:.2e}", e);
}

/// One issue #4 goal: `method` at least `factor` × faster than POV-Ray on `scene`.
struct Goal {
    const char* scene;
    scene::Method method;
    double factor;
};
constexpr Goal kGoals[] = {{"teapot-phong", scene::Method::raster, 20},
                           {"shadow-sphere-on-plane", scene::Method::raytrace, 3}};

struct Outcome {
    std::string scene;
    scene::Method method;
    Timed native, pov;
};

void bench_scene(const fs::path& file, const Args& a, std::vector<Outcome>& outcomes) {
    const scene::Scene s = load(file, a);
    bench::ClosedForm cf;
    if (a.povray) {
        cf = bench::closed_form(s);
    } else {  // profiling: no reference
        cf.exact = false;
        cf.rgb.assign(3, 0.0f);
    }
    const double cf_max = *std::max_element(cf.rgb.begin(), cf.rgb.end());
    std::size_t interior = 0;
    for (auto v : cf.interior) interior += v;
    reference::LinearImage pov_image;
    Timed pov;
    if (a.povray) {
        pov = time_povray(s, a, 1.05 * std::max(cf_max, 1e-6), pov_image);
        if (cf.exact) pov.error = bench::max_interior_error(cf, pov_image.rgb.data());
    }
    fmt::print("{:<24} {:>4}x{:<4} {} thr  closed form: {} ({} interior pixels)\n", s.name,
               s.image.width, s.image.height, a.threads,
               cf.exact ? "exact" : "none (flat or Gouraud meshes)", interior);
    fmt::print(
        "{:<24} POV-Ray   render {:8.4f} s (cpu {:8.4f})  whole {:8.4f} s  "
        "err {}\n",
        "", pov.render, pov.render_cpu, pov.whole, error_text(pov.error));
    for (const scene::Method m : a.methods) {
        renderer::Render last;
        Timed t = time_native(file, a, m, last);
        if (cf.exact) t.error = bench::max_interior_error(cf, last.rgb.data());
        fmt::print(
            "{:<24} {:<9} render {:8.4f} s (cpu {:8.4f}, first {:.4f})  whole {:8.4f} s  process "
            "{:7.4f} s  err {}",
            "", scene::to_string(m), t.render, t.render_cpu, t.first, t.whole, t.process,
            error_text(t.error));
        if (a.povray)
            fmt::print(
                "  POV-Ray/native: render {:6.1f}x (cpu {:6.1f}x) whole {:6.1f}x "
                "(process {:5.1f}x)  max|native-POV-Ray| {:.2e}",
                pov.render / t.render, pov.render_cpu / t.render_cpu, pov.whole / t.whole,
                t.process > 0 ? pov.whole / t.process : 0.0,
                interior_difference(cf, last.rgb.data(), pov_image.rgb.data()));
        fmt::print("\n");
        outcomes.push_back({s.name, m, t, pov});
    }
}

void print_goals(const std::vector<Outcome>& outcomes) {
    fmt::print("issue #4 goals (render = POV-Ray Trace Time / native render, wall):\n");
    for (const Goal& g : kGoals)
        for (const Outcome& o : outcomes) {
            if (o.scene != g.scene || o.method != g.method) continue;
            const double render = o.pov.render / o.native.render;
            const bool fast = render >= g.factor;
            const bool accurate =
                o.native.error >= 0 && o.pov.error >= 0 && o.native.error <= o.pov.error;
            const char* verdict = fast && accurate ? "MET"
                                  : fast           ? "NOT MET (error)"
                                  : accurate       ? "NOT MET (speed)"
                                                   : "NOT MET (speed and error)";
            fmt::print(
                "  {} {} >= {:g}x: render {:.1f}x (cpu {:.1f}x), whole {:.1f}x (process {:.1f}x); "
                "error {} vs POV-Ray {}: {}\n",
                g.scene, scene::to_string(g.method), g.factor, render,
                o.pov.render_cpu / o.native.render_cpu, o.pov.whole / o.native.whole,
                o.native.process > 0 ? o.pov.whole / o.native.process : 0.0,
                error_text(o.native.error), error_text(o.pov.error), verdict);
        }
}

}  // namespace

int main(int argc, char** argv) {
    try {
        const Args a = parse_args(argc, argv);
        tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                    std::size_t(a.threads));
        fmt::print("POV-Ray benchmark: median of {} run(s); load average {}\n", a.repeat,
                   load_average());
        std::vector<Outcome> outcomes;
        for (const fs::path& f : a.scenes) bench_scene(f, a, outcomes);
        if (a.povray) print_goals(outcomes);
        fmt::print("load average {}\n", load_average());
    } catch (const std::exception& e) {
        fmt::print(stderr, "povray_bench: error: {}\n", e.what());
        return 1;
    }
    return 0;
}
