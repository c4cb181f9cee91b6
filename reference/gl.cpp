#include "reference/gl.h"

#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <optional>

#include "reference/process.h"
#include "reference/scratch_folder.h"
#include "scene/error.h"
#include "util/atomic_write.h"
#include "util/escape.h"
#include "util/read_file.h"

#ifndef SHADECHECK_GL_WORKER
#define SHADECHECK_GL_WORKER ""
#endif

namespace shadecheck::reference {

namespace fs = std::filesystem;
using exporters::gl::Export;

namespace {

constexpr const char* kMissing =
    "install Mesa's EGL and llvmpipe (Debian/Ubuntu: apt-get install libegl-mesa0 "
    "libgl1-mesa-dri libegl-dev libopengl-dev)";
constexpr const char* kWorkerName = "shadecheck-gl-worker";

bool executable_file(const fs::path& p) {
    std::error_code ec;
    return fs::is_regular_file(p, ec) && access(p.c_str(), X_OK) == 0;
}

/// Mesa's environment for the worker: the scratch folder's, then EGL's
/// surfaceless platform, software rendering with llvmpipe, no shader cache
/// (nothing written into HOME).
std::vector<std::string> worker_environment(const ScratchFolder& sb, const GlOptions& o) {
    std::vector<std::string> env = sb.environment();
    env.insert(env.end(),
               {"EGL_PLATFORM=surfaceless", "LIBGL_ALWAYS_SOFTWARE=1", "GALLIUM_DRIVER=llvmpipe",
                "MESA_SHADER_CACHE_DISABLE=true", "MESA_GLSL_CACHE_DISABLE=true"});
    if (o.threads > 0) env.push_back(fmt::format("LP_NUM_THREADS={}", o.threads));
    return env;
}

ProcessResult run_worker(const fs::path& worker, const ScratchFolder& sb,
                         std::vector<std::string> args, const GlOptions& o,
                         std::function<bool()> progressed = {}) {
    std::vector<std::string> argv = {worker.string()};
    argv.insert(argv.end(), args.begin(), args.end());
    ProcessSpec spec{argv,
                     worker_environment(sb, o),
                     sb.work(),
                     sb.out() / "worker.out",
                     sb.out() / "worker.err",
                     o.timeout_seconds,
                     o.memory_limit_bytes};
    spec.progressed = std::move(progressed);
    return run_process(spec);
}

/// Why a worker process did not end well, or nothing when it exited 0.
std::optional<std::string> worker_failure(const ProcessResult& r, const GlOptions& o,
                                          const std::string& what) {
    const std::string log = r.out + "\n" + r.err;
    if (r.timed_out)
        return fmt::format("{}: timed out after {:g} s and was stopped; last output: {}", what,
                           o.timeout_seconds, escape_control_bytes(last_lines(log, 4)));
    if (r.exit_code != 0)
        return fmt::format("{}: failed ({}); last output: {}; {}", what,
                           r.signal ? fmt::format("signal {}", r.signal)
                                    : fmt::format("exit code {}", r.exit_code),
                           escape_control_bytes(last_lines(log, 4)), kMissing);
    return std::nullopt;
}

/// The worker run that only asks (--version): its failure is an Error.
ProcessResult run_worker_or_throw(const fs::path& worker, const ScratchFolder& sb,
                                  std::vector<std::string> args, const GlOptions& o,
                                  const std::string& what) {
    ProcessResult r = run_worker(worker, sb, std::move(args), o);
    if (const auto why = worker_failure(r, o, what)) throw Error(ErrorKind::renderer, *why);
    return r;
}

/// "4.5 (Compatibility Profile) Mesa 22.3.6" → "Mesa 22.3.6".
std::string mesa_version(const std::string& gl_version) {
    const auto at = gl_version.find("Mesa ");
    return at == std::string::npos ? gl_version : gl_version.substr(at);
}

void require_llvmpipe(const std::string& renderer, const std::string& what) {
    if (renderer.find("llvmpipe") == std::string::npos)
        throw Error(ErrorKind::renderer,
                    fmt::format("{}: expected Mesa's llvmpipe renderer, found '{}'; {}", what,
                                escape_control_bytes(renderer), kMissing));
}

/// Reads the worker's output file and checks that it is what `e` asked for.
struct Output {
    std::string gl_version, renderer;
    std::vector<std::vector<float>> passes;
    std::vector<float> ids, fog;
    double draw_seconds = 0;
};

Output read_output(const fs::path& file, const Export& e, const std::string& what) {
    const std::size_t n = std::size_t(e.width) * std::size_t(e.height);
    const std::size_t passes = std::size_t(e.passes());
    const std::size_t floats = passes * 3 * n + n + (e.depth_cue ? n : 0);
    const std::size_t bytes = 8 + 16 + 512 + 4 * floats + 8;
    std::string data;
    try {
        data = read_regular_file(file, "GL worker's output", bytes, {}, Links::refuse);
    } catch (const Error& ex) {
        throw Error(ErrorKind::renderer, fmt::format("{}: {}", what, ex.what()));
    }
    if (data.size() != bytes || std::memcmp(data.data(), exporters::gl::kOutputMagic, 8) != 0)
        throw Error(ErrorKind::renderer,
                    fmt::format("{}: {}: expected the worker's output of {} bytes, found {} "
                                "bytes{}",
                                what, file.string(), bytes, data.size(),
                                data.size() >= 8 ? "" : " (no header)"));
    std::int32_t header[4];
    std::memcpy(header, data.data() + 8, 16);
    if (header[0] != e.width || header[1] != e.height || header[2] != std::int32_t(passes) ||
        header[3] != (e.depth_cue ? 1 : 0))
        throw Error(ErrorKind::renderer,
                    fmt::format("{}: expected {}x{} with {} pass(es) and fog {}, the worker wrote "
                                "{}x{} with {} and fog {}",
                                what, e.width, e.height, passes, e.depth_cue ? 1 : 0, header[0],
                                header[1], header[2], header[3]));
    Output out;
    out.gl_version = std::string(data.c_str() + 24);
    out.renderer = std::string(data.c_str() + 24 + 256);
    const char* p = data.data() + 24 + 512;
    const auto take = [&](std::size_t count) {
        std::vector<float> v(count);
        std::memcpy(v.data(), p, 4 * count);
        p += 4 * count;
        return v;
    };
    for (std::size_t k = 0; k < passes; ++k) out.passes.push_back(take(3 * n));
    out.ids = take(n);
    if (e.depth_cue) out.fog = take(n);
    std::memcpy(&out.draw_seconds, p, 8);
    return out;
}

/// GL's linear fog factor (GL 4.5 compatibility §16.3) at view depth z:
/// f = (end − z)/(end − start) clamped to [0, 1], start = near, end = far.
double linear_fog(const scene::DepthCue& cue, double z) {
    return std::clamp((cue.far - z) / (cue.far - cue.near), 0.0, 1.0);
}

/// The passes summed in double; the depth cue s·I + (1 − s)·I_dc with s from
/// GL's fog factor f at the depth pass's view depth (s = s_far + (s_near −
/// s_far)·f); the background where no object was drawn.
LinearImage combine(const Export& e, const Output& o) {
    const std::size_t n = std::size_t(e.width) * std::size_t(e.height);
    LinearImage img{e.width, e.height, std::vector<float>(3 * n)};
    for (std::size_t px = 0; px < n; ++px) {
        const bool object = o.ids[px] != 0;
        double s = 1;
        if (e.depth_cue && object)
            s = e.depth_cue->s_far + (e.depth_cue->s_near - e.depth_cue->s_far) *
                                         linear_fog(*e.depth_cue, double(o.fog[px]));
        for (std::size_t c = 0; c < 3; ++c) {
            double I = 0;
            for (const auto& pass : o.passes) I += double(pass[3 * px + c]);
            if (!object)
                I = e.background[int(c)];
            else if (e.depth_cue)
                I = s * I + (1 - s) * e.depth_cue->color[int(c)];
            img.rgb[3 * px + c] = float(I);
        }
    }
    return img;
}

}  // namespace

fs::path locate_gl_worker(const GlOptions& options) {
    if (!options.worker.empty()) {
        const fs::path w = fs::absolute(options.worker);
        if (!executable_file(w))
            throw Error(ErrorKind::renderer,
                        fmt::format("--gl-worker {}: expected an executable file, found none",
                                    options.worker.string()));
        return w;
    }
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    if (!ec && executable_file(self.parent_path() / kWorkerName))
        return self.parent_path() / kWorkerName;
    const fs::path built = SHADECHECK_GL_WORKER;
    if (!built.empty() && executable_file(built)) return built;
    throw Error(ErrorKind::renderer,
                fmt::format("{}: not found beside {} nor at '{}' (build the target {}, or pass "
                            "--gl-worker PATH)",
                            kWorkerName, self.string(), built.string(), kWorkerName));
}

GlInstall find_gl(const GlOptions& options) {
    GlInstall install;
    install.worker = locate_gl_worker(options);
    // A context costs tens of milliseconds: ask each worker once per process.
    static std::mutex mutex;
    static std::map<std::string, std::pair<std::string, std::string>> known;
    {
        std::lock_guard lock(mutex);
        if (auto it = known.find(install.worker.string()); it != known.end()) {
            install.version = it->second.first;
            install.renderer = it->second.second;
            return install;
        }
    }
    ScratchFolder sb("gl", options.scratch_parent);
    const std::string what = fmt::format("GL worker {} --version", install.worker.string());
    const ProcessResult r = run_worker_or_throw(install.worker, sb, {"--version"}, options, what);
    const auto nl = r.out.find('\n');
    const std::string gl_version = r.out.substr(0, nl);
    install.version = mesa_version(gl_version);
    install.renderer = nl == std::string::npos ? "" : r.out.substr(nl + 1);
    while (!install.renderer.empty() && install.renderer.back() == '\n')
        install.renderer.pop_back();
    if (gl_version.find("Compatibility Profile") == std::string::npos)
        throw Error(ErrorKind::renderer,
                    fmt::format("{}: expected a compatibility-profile GL, found '{}'; {}", what,
                                escape_control_bytes(gl_version), kMissing));
    require_llvmpipe(install.renderer, what);
    std::lock_guard lock(mutex);
    known[install.worker.string()] = {install.version, install.renderer};
    return install;
}

namespace {

/// The message prefix for a scene drawn by `worker`.
std::string rendering(const fs::path& worker, const Export& e) {
    return fmt::format("GL worker ({}) rendering scene '{}'", worker.string(),
                       escape_control_bytes(e.name));
}

/// A scene's result from the worker's output file, checked as render_gl
/// promises. Throws Error.
GlResult result_from(const Export& e, const fs::path& out, const std::string& what,
                     double seconds) {
    const Output o = read_output(out, e, what);
    require_llvmpipe(o.renderer, what);
    GlResult result;
    result.version = mesa_version(o.gl_version);
    result.renderer = o.renderer;
    result.fidelity = e.fidelity;
    result.seconds = seconds;
    result.render_seconds = o.draw_seconds;
    result.object_id = o.ids;
    result.fog = o.fog;
    for (const auto& p : o.passes) {
        result.passes.push_back({e.width, e.height, p});
        check_pixels(result.passes.back(), -std::numeric_limits<float>::max(),
                     std::numeric_limits<float>::max(), what + ": a light pass");
    }
    result.image = combine(e, o);
    check_pixels(result.image, -std::numeric_limits<float>::max(),
                 std::numeric_limits<float>::max(), what + ": the combined image");
    return result;
}

void write_input(const fs::path& in, const Export& e) {
    const std::string bytes = e.serialize();
    std::ofstream f(in, std::ios::binary);
    f.write(bytes.data(), std::streamsize(bytes.size()));
    f.close();
    if (!f) throw Error(ErrorKind::io, fmt::format("{}: cannot write", in.string()));
}

}  // namespace

std::vector<GlBatchItem> render_gl_each(
    const std::vector<const Export*>& exports, const GlOptions& options, GlBatchStats* stats,
    const std::function<void(std::size_t, const GlBatchItem&)>& done) {
    std::vector<GlBatchItem> items(exports.size());
    if (exports.empty()) return items;
    fs::path worker;
    try {
        worker = locate_gl_worker(options);
    } catch (const Error& e) {
        for (GlBatchItem& item : items) item.error = e.what(), item.error_kind = e.kind();
        return items;
    }
    std::vector<bool> reported(exports.size());
    auto report = [&](std::size_t i) {
        reported[i] = true;
        if (done) done(i, items[i]);
    };
    // The worker draws the pairs in order and renames each output into place
    // once whole: when the process fails, the scenes before the first without
    // an output are done, that one is the cause, and the rest go to a new
    // process.
    for (std::size_t first = 0; first < exports.size();) {
        try {
            ScratchFolder sb("gl", options.scratch_parent, options.keep_scratch);
            const std::size_t count = exports.size() - first;
            std::vector<fs::path> outs;
            std::vector<std::string> args;
            if (options.default_clamping) args.push_back("--default-clamping");
            for (std::size_t k = 0; k < count; ++k) {
                const fs::path in = sb.in() / fmt::format("scene{}.scgl", k);
                write_input(in, *exports[first + k]);
                outs.push_back(sb.out() / fmt::format("passes{}.bin", k));
                args.insert(args.end(), {in.string(), outs.back().string()});
            }
            // Each scene is read and reported as soon as its output is in
            // place, its time the wall time since the scene before it ended.
            auto last = std::chrono::steady_clock::now();
            std::size_t next = 0;
            auto take = [&](std::size_t k, double seconds) {
                GlBatchItem& item = items[first + k];
                try {
                    item.result = result_from(*exports[first + k], outs[k],
                                              rendering(worker, *exports[first + k]), seconds);
                } catch (const Error& e) {
                    item.error = e.what(), item.error_kind = e.kind();
                } catch (const std::exception& e) {
                    item.error = e.what();
                }
                report(first + k);
            };
            auto progressed = [&] {
                const std::size_t before = next;
                while (next < count && fs::exists(outs[next])) {
                    const auto now = std::chrono::steady_clock::now();
                    take(next++, std::chrono::duration<double>(now - last).count());
                    last = now;
                }
                return next > before;
            };
            const ProcessResult r = run_worker(worker, sb, args, options, progressed);
            if (stats) ++stats->processes, stats->seconds += r.seconds;
            std::size_t whole = next;  // the scenes with their output
            while (whole < count && fs::exists(outs[whole])) ++whole;
            const std::string culprit =
                rendering(worker, *exports[first + std::min(whole, count - 1)]);
            const auto failure = worker_failure(r, options, culprit);
            for (; next < whole; ++next) {
                const auto now = std::chrono::steady_clock::now();
                take(next, std::chrono::duration<double>(now - last).count());
                last = now;
            }
            // A whole output is the scene's even when the worker failed after it.
            if (whole == count) break;
            if (failure) {
                items[first + whole].error = *failure;
                report(first + whole);
            } else {  // exit 0 without the output: read_output says what is missing
                take(whole, r.seconds);
            }
            first += whole + 1;
        } catch (const std::exception& e) {  // the process could not be started at all
            const auto* error = dynamic_cast<const Error*>(&e);
            for (std::size_t k = first; k < exports.size(); ++k)
                if (!reported[k]) {
                    items[k].error = e.what();
                    if (error) items[k].error_kind = error->kind();
                }
            break;
        }
    }
    for (std::size_t i = 0; i < items.size(); ++i)
        if (!reported[i]) report(i);
    return items;
}

GlResult render_gl(const Export& e, const GlOptions& options) {
    GlBatchItem item = std::move(render_gl_each({&e}, options).front());
    if (!item.result) throw Error(item.error_kind, item.error);
    return std::move(*item.result);
}

void write_gl_result(const GlResult& r, const std::string& scene_name, const fs::path& exr) {
    const Metadata meta = {{"shadecheck:scene", scene_name},
                           {"shadecheck:renderer", "OpenGL " + r.version + " " + r.renderer},
                           {"shadecheck:seconds", fmt::format("{:.6f}", r.seconds)},
                           {"shadecheck:render_seconds", fmt::format("{:.6f}", r.render_seconds)}};
    fs::path json = exr;
    json.replace_extension(".fidelity.json");
    write_text_atomically(json, exporters::to_json(r.fidelity, scene_name));
    write_linear_exr(r.image, r.object_id, exr, meta);
}

}  // namespace shadecheck::reference
