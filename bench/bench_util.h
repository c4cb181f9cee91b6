#pragma once
/// What the scene benchmarks (povray_bench, blender_bench) share: clocks,
/// the median, the load average, integer options and scenes loaded at
/// another height.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "scene/error.h"
#include "scene/loader.h"

namespace shadecheck::bench {

using Clock = std::chrono::steady_clock;

/// Wall seconds since `t`.
inline double since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

/// CPU seconds of the whole process (every thread) so far.
inline double cpu_now() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

/// The upper median (v must not be empty).
inline double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

/// "1-min 5-min 15-min" from /proc/loadavg, or "unknown".
inline std::string load_average() {
    std::ifstream f("/proc/loadavg");
    std::string one, five, fifteen;
    f >> one >> five >> fifteen;
    return one.empty() ? "unknown" : fmt::format("{} {} {}", one, five, fifteen);
}

/// The integer after option argv[k] (advancing k), or an Error naming the option.
inline int int_option(int argc, char** argv, int& k) {
    const std::string option = argv[k];
    if (k + 1 >= argc) throw Error(fmt::format("{}: expected a value after it", option));
    try {
        return std::stoi(argv[++k]);
    } catch (const std::exception&) {
        throw Error(fmt::format("{} {}: expected an integer", option, argv[k]));
    }
}

/// The scene in `file`; with `height` > 0, resized to that height at its own aspect ratio.
inline scene::Scene load_at_height(const std::filesystem::path& file, int height) {
    scene::Scene s = scene::load_scene(file);
    if (height > 0) {
        const double aspect = double(s.image.width) / s.image.height;
        s.image = {int(std::lround(height * aspect)), height};
    }
    return s;
}

}  // namespace shadecheck::bench
