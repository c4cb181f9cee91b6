#include "reference/povray.h"

#include <unistd.h>

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <regex>
#include <thread>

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

LinearImage run_once(const PovrayInstall& install, const ScratchFolder& sb, const Export& e,
                     const PovrayOptions& options, const RunSpec& spec, PovrayRun& record) {
    const std::string stem = fmt::format("pass{}{}", spec.pass, spec.probe ? "-probe" : "");
    const fs::path image = sb.out() / (stem + (spec.probe ? ".exr" : ".png"));
    const int threads = options.threads > 0
                            ? options.threads
                            : int(std::max(1u, std::thread::hardware_concurrency()));
    std::vector<std::string> argv = {install.executable.string(),
                                     "+I" + (sb.in() / "scene.pov").string(),
                                     "+O" + image.string(),
                                     fmt::format("+WT{}", threads),
                                     fmt::format("Declare=SC_Pass={}", spec.pass),
                                     fmt::format("Declare=SC_Exposure={:.6e}", spec.exposure)};
    for (const std::string& s : exporters::povray::render_settings(e, spec.probe ? "E" : "N"))
        argv.push_back(s);
    // POV-Ray 3.7 gives up when its worker thread has not started within its
    // own short wait (vfeInitializeTimedOut), which happens on a loaded
    // machine: that failure, and only it, is retried.
    constexpr const char* kStartupTimeout = "Timed out waiting for worker thread startup";
    constexpr int kAttempts = 4;
    ProcessResult r;
    std::string log;
    for (int attempt = 1;; ++attempt) {
        r = run_process({argv, sb.environment(), sb.work(), sb.out() / (stem + ".out"),
                         sb.out() / (stem + ".log"), options.timeout_seconds});
        log = r.err + "\n" + r.out;
        if (r.exit_code == 0 || r.timed_out || attempt == kAttempts ||
            log.find(kStartupTimeout) == std::string::npos)
            break;
        std::this_thread::sleep_for(std::chrono::milliseconds(100 * attempt));
    }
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
    check_pixels(result.image, 0, std::numeric_limits<float>::max(),
                 fmt::format("POV-Ray's image of scene '{}'", e.name));
    result.precision_relative = options.precision == Precision::half;
    result.fidelity = e.fidelity;
    result.fidelity.add(precision_entry(options, result));
    return result;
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

}  // namespace shadecheck::reference
