#include "reference/povray.h"

#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <regex>
#include <thread>

#include "exporters/povray/bounds.h"
#include "exporters/povray/vocabulary.h"
#include "reference/process.h"
#include "reference/scratch_folder.h"
#include "scene/error.h"
#include "util/atomic_write.h"

namespace shadecheck::reference {

namespace fs = std::filesystem;
using exporters::povray::Export;

namespace {

constexpr const char* kMissing =
    "install POV-Ray 3.7 (Debian/Ubuntu: apt-get install povray) or pass --povray PATH";

/// The seconds in POV-Ray's "  Trace Time:  0 hours  0 minutes  1 seconds (1.234 seconds)".
double stat_seconds(const std::string& log, const std::string& label) {
    const std::regex re(label + R"(:[^(\n]*\(([0-9.]+) seconds\))");
    double total = 0;
    for (auto it = std::sregex_iterator(log.begin(), log.end(), re); it != std::sregex_iterator();
         ++it)
        total += std::stod((*it)[1].str());
    return total;
}

/// The CPU-seconds POV-Ray reports under its Trace Time ("using 2 thread(s)
/// with 0.180 CPU-seconds total").
double trace_cpu_seconds(const std::string& log) {
    const std::regex re(R"(Trace Time:[^\n]*\n[^\n]*with ([0-9.]+) CPU-seconds total)");
    double total = 0;
    for (auto it = std::sregex_iterator(log.begin(), log.end(), re); it != std::sregex_iterator();
         ++it)
        total += std::stod((*it)[1].str());
    return total;
}

std::string version_of(const fs::path& exe, const PovrayOptions& options) {
    ScratchFolder sb("povray", options.scratch_parent);
    const ProcessResult r = run_process({{exe.string(), "--version"},
                                         sb.environment(),
                                         sb.work(),
                                         sb.out() / "version.out",
                                         sb.out() / "version.err",
                                         30});
    const std::string text = r.out + "\n" + r.err;
    std::smatch m;
    if (r.exit_code != 0 ||
        !std::regex_search(text, m, std::regex(R"(POV-Ray ([0-9]+\.[0-9]+)([0-9.]*[A-Za-z.]*))")))
        throw Error(
            fmt::format("{}: expected POV-Ray to report its version with --version, got "
                        "exit code {}: {}",
                        exe.string(), r.exit_code, last_lines(text, 3)));
    if (m[1].str() != "3.7")
        throw Error(
            fmt::format("{}: expected POV-Ray 3.7 (the version whose behaviour the exporter "
                        "matches), found {}{}; {}",
                        exe.string(), m[1].str(), m[2].str(), kMissing));
    return m[1].str() + m[2].str();
}

/// POV-Ray 3.7.0.10 does not enforce povray.conf's file I/O restrictions
/// (docs/povray.md, "Security"), so only SDL in the exporter's closed
/// vocabulary is run: no strings, no file directives, no photons.
void check_sdl(const std::string& pov, const std::string& name) {
    if (const auto bad = exporters::povray::foreign_token(pov))
        throw Error(
            fmt::format("POV-Ray scene '{}': {}: expected only the SDL vocabulary the "
                        "exporter writes; refusing to run it (POV-Ray 3.7.0.10 does not "
                        "enforce its file I/O restrictions)",
                        name, *bad));
}

/// k rounded up to 6 significant digits and read back, so that POV-Ray and
/// this code use the very same double.
double exposure_for(double image_max) {
    if (!(image_max > 0)) return 1.0;
    const double k = image_max * (1.0 + std::ldexp(1.0, -9));  // ≥ the true max (half: 2^-11)
    const double unit = std::pow(10.0, std::floor(std::log10(k)) - 5);
    return std::stod(fmt::format("{:.6e}", std::ceil(k / unit) * unit));
}

struct RunSpec {
    int pass = 0;
    double exposure = 1;
    bool probe = false;  ///< half-float OpenEXR (also the `half` precision)
};

}  // namespace

double PovrayResult::seconds() const {
    double s = 0;
    for (const PovrayRun& r : runs) s += r.seconds;
    return s;
}

double PovrayResult::trace_seconds() const {
    double s = 0;
    for (const PovrayRun& r : runs) s += r.trace_seconds;
    return s;
}

double PovrayResult::trace_cpu_seconds() const {
    double s = 0;
    for (const PovrayRun& r : runs) s += r.trace_cpu_seconds;
    return s;
}

PovrayInstall find_povray(const PovrayOptions& options) {
    PovrayInstall install;
    if (!options.povray.empty()) {
        install.executable = fs::absolute(options.povray);
        if (access(install.executable.c_str(), X_OK) != 0 ||
            !fs::is_regular_file(install.executable))
            throw Error(fmt::format("--povray {}: expected an executable file, found none; {}",
                                    options.povray.string(), kMissing));
    } else {
        install.executable = find_on_path("povray");
        if (install.executable.empty())
            throw Error(fmt::format("povray: not found on PATH; {}", kMissing));
    }
    install.version = version_of(install.executable, options);
    return install;
}

namespace {

// POV-Ray 3.7 gives up when its worker thread has not started within its
// own short wait (vfeInitializeTimedOut), which happens on a loaded
// machine: that failure, and only it, is retried.
constexpr const char* kStartupTimeout = "Timed out waiting for worker thread startup";
constexpr int kAttempts = 4;

/// One POV-Ray process (retried as above), its output captured as
/// out/STEM.out and out/STEM.log.
ProcessResult run_povray_process(const ScratchFolder& sb, const std::vector<std::string>& argv,
                                 const std::string& stem, double timeout_seconds,
                                 const std::function<bool()>& progressed) {
    ProcessResult r;
    for (int attempt = 1;; ++attempt) {
        ProcessSpec spec{argv,
                         sb.environment(),
                         sb.work(),
                         sb.out() / (stem + ".out"),
                         sb.out() / (stem + ".log"),
                         timeout_seconds};
        spec.progressed = progressed;
        r = run_process(spec);
        const std::string log = r.err + "\n" + r.out;
        if (r.exit_code == 0 || r.timed_out || attempt == kAttempts ||
            log.find(kStartupTimeout) == std::string::npos)
            return r;
        std::this_thread::sleep_for(std::chrono::milliseconds(100 * attempt));
    }
}

int thread_count(const PovrayOptions& options) {
    return options.threads > 0 ? options.threads
                               : int(std::max(1u, std::thread::hardware_concurrency()));
}

LinearImage run_once(const PovrayInstall& install, const ScratchFolder& sb, const Export& e,
                     const PovrayOptions& options, const RunSpec& spec, PovrayRun& record) {
    const std::string stem = fmt::format("pass{}{}", spec.pass, spec.probe ? "-probe" : "");
    const fs::path image = sb.out() / (stem + (spec.probe ? ".exr" : ".png"));
    const int threads = thread_count(options);
    std::vector<std::string> argv = {install.executable.string(),
                                     "+I" + (sb.in() / "scene.pov").string(),
                                     "+O" + image.string(),
                                     fmt::format("+WT{}", threads),
                                     fmt::format("Declare=SC_Pass={}", spec.pass),
                                     fmt::format("Declare=SC_Exposure={:.6e}", spec.exposure)};
    for (const std::string& s : exporters::povray::render_settings(e, spec.probe ? "E" : "N"))
        argv.push_back(s);
    ProcessResult r = run_povray_process(sb, argv, stem, options.timeout_seconds, {});
    const std::string log = r.err + "\n" + r.out;
    const std::string what =
        fmt::format("POV-Ray {} rendering scene '{}' (pass {}{})", install.version, e.name,
                    spec.pass, spec.probe ? ", exposure probe" : "");
    if (r.timed_out)
        throw Error(fmt::format("{}: timed out after {:g} s and was stopped; last output: {}", what,
                                options.timeout_seconds, last_lines(log, 6)));
    if (r.exit_code != 0 || !fs::exists(image))
        throw Error(fmt::format("{}: failed ({}{}); last output: {}", what,
                                r.signal ? fmt::format("signal {}", r.signal)
                                         : fmt::format("exit code {}", r.exit_code),
                                log.find(kStartupTimeout) == std::string::npos
                                    ? ""
                                    : fmt::format(", {} attempts", kAttempts),
                                last_lines(log, 6)));
    record = {spec.pass,
              spec.probe,
              spec.exposure,
              r.seconds,
              stat_seconds(log, "Parse Time"),
              stat_seconds(log, "Trace Time"),
              trace_cpu_seconds(log)};
    try {
        return read_linear_rgb(image, {e.width, e.height});
    } catch (const Error& ex) {
        throw Error(fmt::format("{}: {}", what, ex.what()));
    }
}

/// The double POV-Ray receives for `x` (Declare=...={:.6e}), so that this
/// code multiplies back by the very same number.
double as_declared(double x) {
    return std::stod(fmt::format("{:.6e}", x));
}

/// Each step of the half-float probe's scale: a maximum the previous probe
/// could not hold (> 65504) lands at ≥ 65504/2^26 ≈ 1e-3, still a normal half
/// (relative error 2^-11). POV-Ray's colours are single floats (≤ 3.4e38 <
/// 2^128), so six steps reach any scene it can render.
constexpr double kProbeStep = 67108864.0;  // 2^26
constexpr int kProbeSteps = 6;

/// A pass rendered as half-float OpenEXR with every light divided by k, the
/// smallest k = 2^(26n) that leaves no value at +inf (a half float holds at
/// most 65504). Returns the image in those scaled units and sets `k`.
/// Throws Error on NaN or negative values.
LinearImage half_render(const PovrayInstall& install, const ScratchFolder& sb, const Export& e,
                        const PovrayOptions& options, int pass, bool probe, PovrayResult& result,
                        double& k) {
    k = 1;
    for (int step = 0;; ++step) {
        PovrayRun rec;
        LinearImage img = run_once(install, sb, e, options, {pass, k, true}, rec);
        rec.probe = probe;
        result.runs.push_back(rec);
        std::size_t overflow = 0;
        LinearImage finite = img;
        for (float& v : finite.rgb)
            if (std::isinf(v) && v > 0) ++overflow, v = 0;
        check_pixels(finite, 0, std::numeric_limits<double>::max(),
                     fmt::format("POV-Ray's half-float image of scene '{}', pass {}, k = {:g}",
                                 e.name, pass, k));
        if (overflow == 0) return img;
        if (step == kProbeSteps)
            throw Error(fmt::format(
                "POV-Ray's half-float image of scene '{}', pass {}: expected finite values once "
                "every light is divided by k = {:g}, found {} value(s) still above 65504",
                e.name, pass, k, overflow));
        k = as_declared(k * kProbeStep);
    }
}

/// One pass at the chosen precision; returns it in scene units and the
/// precision bound it contributes (absolute for png16, relative for half).
LinearImage render_pass(const PovrayInstall& install, const ScratchFolder& sb, const Export& e,
                        const PovrayOptions& options, int pass, PovrayResult& result,
                        double& bound) {
    if (options.precision == Precision::half) {
        double scale = 1;
        LinearImage img = half_render(install, sb, e, options, pass, false, result, scale);
        for (float& v : img.rgb) v = float(double(v) * scale);
        bound = std::ldexp(1.0, -11);
        return img;
    }
    const bool given = options.exposure.has_value();
    double k = 0;
    if (given) {
        if (!(*options.exposure > 0) || !std::isfinite(*options.exposure))
            throw Error(
                fmt::format("--exposure {:g}: expected a positive finite upper bound of "
                            "the image's values",
                            *options.exposure));
        k = as_declared(*options.exposure);
    } else {
        double scale = 1;
        const LinearImage probe = half_render(install, sb, e, options, pass, true, result, scale);
        k = exposure_for(double(probe.max_value()) * scale);
    }
    constexpr int kRetries = 3;
    for (int attempt = 0;; ++attempt) {
        PovrayRun rec;
        LinearImage img = run_once(install, sb, e, options, {pass, k, false}, rec);
        result.runs.push_back(rec);
        // A channel at 65535 may have been clipped at 1: k is below the image's
        // maximum. Re-render with twice k, at most kRetries times, then stop.
        const std::size_t clipped = std::size_t(
            std::count_if(img.rgb.begin(), img.rgb.end(), [](float v) { return v >= 1.0f; }));
        if (clipped > 0 && attempt < kRetries) {
            k = exposure_for(2 * k);
            continue;
        }
        if (clipped > 0 && given)
            throw Error(fmt::format(
                "POV-Ray scene '{}', pass {}: --exposure {:g} clips the 16-bit image, and so "
                "does k = {:g} after {} re-renders at twice the exposure ({} value(s) at 65535, "
                "so the image's maximum is above {:g}); expected an upper bound of every value: "
                "give a larger --exposure, or leave it out to measure the maximum with a "
                "half-float probe",
                e.name, pass, *options.exposure, k, kRetries, clipped, k));
        if (clipped > 0)
            throw Error(fmt::format(
                "POV-Ray scene '{}', pass {}: expected a 16-bit image below 65535 at k = {:g} "
                "(the probe's maximum, doubled {} times), found {} value(s) clipped",
                e.name, pass, k, kRetries, clipped));
        for (float& v : img.rgb) v = float(double(v) * k);
        bound = k * 0.5 / 65535.0;
        return img;
    }
}

exporters::FidelityEntry precision_entry(const PovrayOptions& options, const PovrayResult& r) {
    if (options.precision == Precision::half)
        return {"output.precision", "", exporters::Fidelity::exact,
                "POV-Ray's OpenEXR output is half float: relative error <= 2^-11",
                exporters::Bound{r.precision_bound, exporters::BoundKind::relative}};
    std::string ks;
    for (const PovrayRun& run : r.runs)
        if (!run.probe) ks += (ks.empty() ? "" : ", ") + fmt::format("{:.6g}", run.exposure);
    return {
        "output.precision", "", exporters::Fidelity::exact,
        fmt::format("16-bit linear PNG with every light, Ia, background and I_dc divided by "
                    "k = {} (a half-float probe's maximum x (1+2^-9), or given), multiplied back "
                    "on reading: absolute error <= sum of k/131070",
                    ks),
        exporters::Bound{r.precision_bound, exporters::BoundKind::absolute}};
}

/// The summed image checked, and the table with the precision row.
void finish(const Export& e, const PovrayOptions& options, PovrayResult& result) {
    check_pixels(result.image, 0, std::numeric_limits<float>::max(),
                 fmt::format("POV-Ray's image of scene '{}'", e.name));
    result.precision_relative = options.precision == Precision::half;
    result.fidelity = e.fidelity;
    result.fidelity.add(precision_entry(options, result));
}

}  // namespace

PovrayResult render_povray(const Export& e, const PovrayOptions& options) {
    check_sdl(e.pov, e.name);
    const PovrayInstall install = find_povray(options);
    ScratchFolder sb("povray", options.scratch_parent, options.keep_scratch);
    {
        std::ofstream f(sb.in() / "scene.pov", std::ios::binary);
        f << e.pov;
        if (!f)
            throw Error(
                fmt::format("{}: cannot write the scene", (sb.in() / "scene.pov").string()));
    }
    PovrayResult result;
    result.version = install.version;
    result.image = {e.width, e.height,
                    std::vector<float>(3 * std::size_t(e.width) * std::size_t(e.height))};
    for (const exporters::povray::Pass& pass : e.passes) {
        double bound = 0;
        const LinearImage img = render_pass(install, sb, e, options, pass.index, result, bound);
        for (std::size_t k = 0; k < img.rgb.size(); ++k) result.image.rgb[k] += img.rgb[k];
        result.precision_bound =
            options.precision == Precision::half ? bound : result.precision_bound + bound;
    }
    finish(e, options, result);
    return result;
}

namespace {

/// One frame of a batch: a pass of a scene at an exposure, as half-float
/// OpenEXR (the probe, or the `half` precision) or 16-bit PNG.
struct Frame {
    std::size_t scene = 0;  ///< index into the batch's exports
    int pass = 0;
    double exposure = 1;
    bool exr = false;
};

/// What a frame gave: its image (unscaled) and its run record, or nothing.
struct FrameResult {
    std::optional<LinearImage> image;
    PovrayRun run;
};

/// The file POV-Ray writes for frame `n` (1-based) of an animation of
/// `count` frames with +OSTEM.EXT: the frame number is inserted before the
/// extension, zero-padded to the digits of the last frame
/// (tests/reference/batch_test.cpp pins it).
fs::path frame_file(const fs::path& dir, const std::string& stem, const std::string& ext, int n,
                    int count) {
    const int digits = int(std::to_string(count).size());
    return dir / fmt::format("{}{:0{}d}.{}", stem, n, digits, ext);
}

/// The animation's SDL: frame n declares its pass and exposure, then
/// includes its scene's own (checked) SDL. Only the selected case is parsed.
std::string batch_sdl(const std::vector<Frame>& frames, const std::vector<fs::path>& scene_files) {
    std::string sdl =
        "#version 3.7;\n// shadecheck's batch: frame N is one pass of one scene\n"
        "#switch (frame_number)\n";
    for (std::size_t n = 0; n < frames.size(); ++n)
        sdl += fmt::format(
            "#case ({}) #declare SC_Pass = {}; #declare SC_Exposure = {:.6e}; #include \"{}\" "
            "#break\n",
            n + 1, frames[n].pass, frames[n].exposure, scene_files[frames[n].scene].string());
    return sdl + "#end\n";
}

/// The statistics of each frame in order ("Parse Time", "Trace Time" and the
/// CPU-seconds), when the log holds one set per frame; otherwise zeros.
std::vector<PovrayRun> frame_statistics(const std::string& log, std::size_t count) {
    std::vector<PovrayRun> runs(count);
    const std::vector<std::string> blocks = [&] {
        std::vector<std::string> out;
        const std::string marker = "Parse Time:";
        for (std::size_t at = log.find(marker); at != std::string::npos;) {
            const std::size_t next = log.find(marker, at + 1);
            out.push_back(
                log.substr(at, next == std::string::npos ? std::string::npos : next - at));
            at = next;
        }
        return out;
    }();
    if (blocks.size() != count) return runs;
    for (std::size_t n = 0; n < count; ++n) {
        runs[n].parse_seconds = stat_seconds(blocks[n], "Parse Time");
        runs[n].trace_seconds = stat_seconds(blocks[n], "Trace Time");
        runs[n].trace_cpu_seconds = trace_cpu_seconds(blocks[n]);
    }
    return runs;
}

/// One POV-Ray process rendering `frames` (all of one size and output type)
/// as an animation, +KFI1 +KFF<count>. Each frame has the whole timeout (it
/// starts again as each frame's file appears). A frame whose image is
/// missing or unreadable has none; when the process failed, so has every
/// frame from the last one written on (it may be incomplete).
std::vector<FrameResult> render_frames(const PovrayInstall& install, const ScratchFolder& sb,
                                       const std::vector<const Export*>& exports,
                                       const std::vector<fs::path>& scene_files,
                                       const std::vector<Frame>& frames,
                                       const PovrayOptions& options, const std::string& stem,
                                       PovrayBatchStats* stats, std::mutex& stats_mutex) {
    std::vector<FrameResult> out(frames.size());
    if (frames.empty()) return out;
    const bool exr = frames.front().exr;
    const std::string ext = exr ? "exr" : "png";
    const int count = int(frames.size());
    const fs::path sdl = sb.in() / (stem + ".pov");
    write_text_atomically(sdl, batch_sdl(frames, scene_files));
    std::vector<std::string> argv = {install.executable.string(),
                                     "+I" + sdl.string(),
                                     "+O" + (sb.out() / (stem + "." + ext)).string(),
                                     fmt::format("+WT{}", thread_count(options)),
                                     "+KFI1",
                                     fmt::format("+KFF{}", count)};
    for (const std::string& x :
         exporters::povray::render_settings(*exports[frames.front().scene], exr ? "E" : "N"))
        argv.push_back(x);
    auto progressed = [&, next = 1]() mutable {
        const int before = next;
        while (next <= count && fs::exists(frame_file(sb.out(), stem, ext, next, count))) ++next;
        return next > before;
    };
    const ProcessResult r = run_povray_process(sb, argv, stem, options.timeout_seconds, progressed);
    {
        std::lock_guard lock(stats_mutex);
        if (stats) ++stats->processes, stats->seconds += r.seconds;
    }
    const bool ok = r.exit_code == 0 && !r.timed_out;
    int written = 0;
    while (written < count && fs::exists(frame_file(sb.out(), stem, ext, written + 1, count)))
        ++written;
    const int trusted = ok ? count : std::max(0, written - 1);
    const std::vector<PovrayRun> statistics = frame_statistics(r.err + "\n" + r.out, frames.size());
    for (int n = 0; n < trusted; ++n) {
        const Frame& f = frames[std::size_t(n)];
        const Export& e = *exports[f.scene];
        FrameResult& fr = out[std::size_t(n)];
        fr.run = statistics[std::size_t(n)];
        fr.run.pass = f.pass, fr.run.exposure = f.exposure;
        fr.run.probe = f.exr && options.precision == Precision::png16;
        fr.run.seconds = r.seconds / double(count);
        try {
            fr.image =
                read_linear_rgb(frame_file(sb.out(), stem, ext, n + 1, count), {e.width, e.height});
        } catch (const Error&) {
            fr.image.reset();  // the scene is rendered again on its own, which reports it
        }
    }
    return out;
}

/// Whether a half-float frame can stand for the first step of half_render:
/// no +inf (which would need a further scale), no NaN or negative value.
bool usable_half(const LinearImage& img) {
    return std::all_of(img.rgb.begin(), img.rgb.end(),
                       [](float v) { return std::isfinite(v) && v >= 0; });
}

/// Renders a chunk of same-sized scenes in (at most) two processes: the
/// probes (or, for `half`, the images) of every pass, then the 16-bit
/// images at their exposures. Scenes whose frames all came back clean get
/// the result render_povray gives; the others are left for a render of
/// their own.
void render_chunk(const PovrayInstall& install, const std::vector<const Export*>& exports,
                  const std::vector<std::size_t>& chunk, const PovrayOptions& options,
                  std::vector<PovrayBatchItem>& items, PovrayBatchStats* stats,
                  std::mutex& stats_mutex) {
    ScratchFolder sb("povray", options.scratch_parent, options.keep_scratch);
    std::vector<fs::path> files(exports.size());
    for (std::size_t i : chunk) {
        files[i] = sb.in() / fmt::format("scene{}.pov", i);
        write_text_atomically(files[i], exports[i]->pov);
    }
    const bool png16 = options.precision == Precision::png16;
    std::map<std::pair<std::size_t, int>, std::pair<PovrayRun, double>> first;  // probe run, k
    std::map<std::pair<std::size_t, int>, std::pair<PovrayRun, LinearImage>> final_pass;
    std::map<std::size_t, bool> clean;
    for (std::size_t i : chunk) clean[i] = true;
    // Phase 1: the probes at k = 1 (png16), or the half images.
    std::vector<Frame> frames;
    for (std::size_t i : chunk)
        for (const auto& p : exports[i]->passes) frames.push_back({i, p.index, 1.0, true});
    std::vector<FrameResult> got = render_frames(install, sb, exports, files, frames, options,
                                                 "batch-probe", stats, stats_mutex);
    for (std::size_t n = 0; n < frames.size(); ++n) {
        const Frame& f = frames[n];
        if (!got[n].image || !usable_half(*got[n].image)) {
            clean[f.scene] = false;
            continue;
        }
        if (png16)
            first[{f.scene, f.pass}] = {got[n].run,
                                        exposure_for(double(got[n].image->max_value()))};
        else
            final_pass[{f.scene, f.pass}] = {got[n].run, std::move(*got[n].image)};
    }
    if (png16) {
        frames.clear();
        for (std::size_t i : chunk) {
            if (!clean[i]) continue;
            for (const auto& p : exports[i]->passes) {
                frames.push_back({i, p.index, first.at({i, p.index}).second, false});
            }
        }
        got = render_frames(install, sb, exports, files, frames, options, "batch-final", stats,
                            stats_mutex);
        for (std::size_t n = 0; n < frames.size(); ++n) {
            const Frame& f = frames[n];
            const bool clipped =
                got[n].image && std::any_of(got[n].image->rgb.begin(), got[n].image->rgb.end(),
                                            [](float v) { return v >= 1.0f; });
            if (!got[n].image || clipped) {
                clean[f.scene] = false;  // a re-render at twice k: render_povray does it
                continue;
            }
            final_pass[{f.scene, f.pass}] = {got[n].run, std::move(*got[n].image)};
        }
    }
    for (std::size_t i : chunk) {
        if (!clean[i]) continue;
        const Export& e = *exports[i];
        PovrayResult result;
        result.version = install.version;
        result.image = {e.width, e.height,
                        std::vector<float>(3 * std::size_t(e.width) * std::size_t(e.height))};
        for (const auto& p : e.passes) {
            if (png16) result.runs.push_back(first.at({i, p.index}).first);
            auto& [run, img] = final_pass.at({i, p.index});
            result.runs.push_back(run);
            // As render_pass: scale back by k (png16) or by 1 (half).
            const double k = png16 ? run.exposure : 1.0;
            for (float& v : img.rgb) v = float(double(v) * k);
            for (std::size_t q = 0; q < img.rgb.size(); ++q) result.image.rgb[q] += img.rgb[q];
            result.precision_bound =
                png16 ? result.precision_bound + k * 0.5 / 65535.0 : std::ldexp(1.0, -11);
        }
        try {
            finish(e, options, result);
            items[i].result = std::move(result);
        } catch (const Error&) {
            clean[i] = false;  // its own render reports it
        }
    }
}

}  // namespace

std::vector<PovrayBatchItem> render_povray_each(
    const std::vector<Export>& exports, const PovrayOptions& options, PovrayBatchStats* stats,
    const std::function<void(std::size_t, const PovrayBatchItem&)>& done) {
    std::vector<PovrayBatchItem> items(exports.size());
    if (exports.empty()) return items;
    std::vector<const Export*> all;
    for (const Export& e : exports) all.push_back(&e);
    // Chunks of scenes of one size (an animation has one resolution), at most
    // options.batch_processes of them in flight: POV-Ray's per-frame wait is
    // idle time, which processes side by side overlap.
    std::map<std::pair<int, int>, std::vector<std::size_t>> by_size;
    for (std::size_t i = 0; i < exports.size(); ++i) {
        try {
            check_sdl(exports[i].pov, exports[i].name);
            by_size[{exports[i].width, exports[i].height}].push_back(i);
        } catch (const std::exception& e) {
            items[i].error = e.what();
            if (done) done(i, items[i]);
        }
    }
    std::mutex stats_mutex;
    // One scene on its own, as render_povray renders it (a fallback's time
    // and processes counted as the batch's).
    auto alone = [&](std::size_t i) {
        try {
            items[i].result = render_povray(exports[i], options);
            std::lock_guard lock(stats_mutex);
            if (stats) {
                ++stats->fallbacks;
                stats->processes += int(items[i].result->runs.size());
                stats->seconds += items[i].result->seconds();
            }
        } catch (const std::exception& e) {
            items[i].error = e.what();
        }
    };
    auto finished = [&](std::size_t i) {
        if (done) done(i, items[i]);
    };
    // A given --exposure has its own checks and re-renders: render_povray's.
    if (!options.exposure) {
        try {
            const PovrayInstall install = find_povray(options);
            const int lanes = std::max(1, options.batch_processes);
            std::vector<std::vector<std::size_t>> chunks;
            for (const auto& [size, scenes] : by_size) {
                const std::size_t n =
                    std::max<std::size_t>(1, std::min<std::size_t>(lanes, scenes.size() / 2));
                for (std::size_t c = 0; c < n; ++c) {
                    chunks.emplace_back();
                    for (std::size_t k = c; k < scenes.size(); k += n)
                        chunks.back().push_back(scenes[k]);
                }
            }
            // The longest chunks first, so that the lanes end together.
            std::stable_sort(chunks.begin(), chunks.end(),
                             [](const auto& a, const auto& b) { return a.size() > b.size(); });
            std::atomic<std::size_t> next{0};
            auto lane = [&] {
                for (std::size_t c; (c = next++) < chunks.size();) {
                    const std::vector<std::size_t>& chunk = chunks[c];
                    if (chunk.size() > 1) try {
                            render_chunk(install, all, chunk, options, items, stats, stats_mutex);
                        } catch (const std::exception&) {
                            // each of its scenes is rendered on its own, just below
                        }
                    // Each scene the chunk could not finish cleanly, on its own, in this lane.
                    for (std::size_t i : chunk) {
                        if (!items[i].result && items[i].error.empty()) alone(i);
                        finished(i);
                    }
                }
            };
            std::vector<std::thread> threads;
            for (int t = 0; t < std::min<int>(lanes, int(chunks.size())); ++t)
                threads.emplace_back(lane);
            for (std::thread& t : threads) t.join();
        } catch (const std::exception&) {
            // find_povray failed: each scene's own render says why
        }
    }
    // The rest (a given --exposure, or POV-Ray not found): one render_povray each.
    for (std::size_t i = 0; i < exports.size(); ++i) {
        if (items[i].result || !items[i].error.empty()) continue;
        alone(i);
        finished(i);
    }
    return items;
}

void write_povray_result(const PovrayResult& result, const std::string& scene_name,
                         const fs::path& exr) {
    std::string exposures;
    for (const PovrayRun& r : result.runs)
        if (!r.probe)
            exposures += (exposures.empty() ? "" : " ") + fmt::format("{:.6g}", r.exposure);
    const Metadata meta = {
        {"shadecheck:scene", scene_name},
        {"shadecheck:renderer", "POV-Ray " + result.version},
        {"shadecheck:precision",
         fmt::format("{} {:.3g}", result.precision_relative ? "relative" : "absolute",
                     result.precision_bound)},
        {"shadecheck:exposure", exposures},
        {"shadecheck:seconds", fmt::format("{:.6f}", result.seconds())},
        {"shadecheck:trace_seconds", fmt::format("{:.6f}", result.trace_seconds())}};
    fs::path json = exr;
    json.replace_extension(".fidelity.json");
    const std::string text = exporters::to_json(result.fidelity, scene_name);
    write_text_atomically(json, text);
    write_linear_exr(result.image, exr, meta);
}

std::optional<double> exposure_from_bound(const scene::Scene& scene) {
    const std::optional<double> bound = exporters::povray::radiance_bound(scene);
    if (!bound) return std::nullopt;
    return std::max(*bound, 1e-30) * (1.0 + std::ldexp(1.0, -9));
}

}  // namespace shadecheck::reference
