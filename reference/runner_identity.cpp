#include "reference/runner_identity.h"

#include <fmt/format.h>

#include "exporters/blender/exporter.h"
#include "exporters/gl/wire.h"

namespace shadecheck::reference {

std::string povray_runner_identity(const PovrayOptions& options) {
    // The flags run_once (reference/povray.cpp) gives besides the export's own
    // render settings, which the exported content already holds.
    return fmt::format(
        "povray-runner/{}\nprecision={}\nexposure={}\n"
        "flags=+I<scene> +O<image> +WT<threads> Declare=SC_Pass=<pass> "
        "Declare=SC_Exposure=<k, 6 significant digits>\n"
        "probe=half-float OpenEXR, lights divided by 2^26 per step until finite\n",
        kRunnerVersion, options.precision == Precision::half ? "half" : "png16",
        options.exposure ? fmt::format("{:.17g}", *options.exposure) : "probe");
}

const std::vector<std::string>& blender_fixed_flags() {
    static const std::vector<std::string> flags = {
        "-b", "--factory-startup", "--disable-autoexec", "-noaudio", "--python-exit-code", "1"};
    return flags;
}

std::string blender_runner_identity(const std::string& driver_text) {
    std::string flags;
    for (const std::string& f : blender_fixed_flags()) flags += (flags.empty() ? "" : " ") + f;
    return fmt::format(
        "blender-runner/{}\nflags={} -P driver.py -- --threads <n> OUTDIR DATA.json\n"
        "driver ({} bytes):\n{}",
        kRunnerVersion, flags, driver_text.size(), driver_text);
}

std::string gl_runner_identity() {
    // The worker is built from this source tree; its draw passes and this
    // side's combination (sum in double, fog factor, background) are what
    // kGlRunnerVersion versions.
    return fmt::format(
        "gl-runner/{}\nworker=shadecheck-gl-worker (EGL surfaceless, GL 4.5 compatibility, "
        "GL_RGBA32F, glClampColor off, reversed depth, passes of {} lights, id and fog passes)",
        kGlRunnerVersion, exporters::gl::kLightsPerPass);
}

std::string runner_identity(const std::string& renderer) {
    if (renderer == "povray") return povray_runner_identity();
    if (renderer == "blender") return blender_runner_identity(exporters::blender::driver_source());
    if (renderer == "gl") return gl_runner_identity();
    return "";
}

}  // namespace shadecheck::reference
