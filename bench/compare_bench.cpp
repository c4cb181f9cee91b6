// Comparison speed: a 2048x2048 EXR pair through every metric (pixel
// statistics over every mask, SSIM, FLIP, gain, shift). Target: under 1 s on
// 2 cores. Prints the load and compare times separately; the best of 3 runs.
#include <OpenImageIO/imageio.h>
#include <fmt/format.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "compare/compare.h"

namespace cmp = shadecheck::compare;
namespace fs = std::filesystem;

namespace {

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

/// CPU seconds of this process (all threads, user + system).
double cpu() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
           1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

/// A render-like pair: shaded discs with an objectId AOV; B is 0.3 px right and 2% brighter.
void write_pair(const fs::path& a, const fs::path& b, int n) {
    for (const auto& [file, dx, gain] : {std::tuple{a, 0.0, 1.0f}, std::tuple{b, 0.3, 1.02f}}) {
        std::vector<float> px(std::size_t(n) * std::size_t(n) * 4);
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                float* p = &px[(std::size_t(y) * std::size_t(n) + std::size_t(x)) * 4];
                const double xs = x - dx, u = xs / n - 0.5, v = double(y) / n - 0.5,
                             r = std::hypot(u, v);
                const bool in = r < 0.35;
                const double shade = in ? 0.2 + 0.8 * std::sqrt(1 - (r / 0.35) * (r / 0.35)) : 0.05;
                for (int c = 0; c < 3; ++c)
                    p[c] = gain * float(shade * (0.6 + 0.4 * std::sin(0.02 * xs + c)) *
                                        (1 + 0.1 * std::cos(0.05 * y)));
                p[3] = in ? 1.0f : 0.0f;
            }
        auto out = OIIO::ImageOutput::create(file.string());
        OIIO::ImageSpec spec(n, n, 4, OIIO::TypeDesc::FLOAT);
        spec.channelnames = {"R", "G", "B", "objectId"};
        out->open(file.string(), spec);
        out->write_image(OIIO::TypeDesc::FLOAT, px.data());
        out->close();
    }
}

}  // namespace

int main() {
    const int n = 2048;
    const fs::path dir =
        fs::temp_directory_path() / fmt::format("shadecheck-compare-bench-{}", ::getpid());
    fs::create_directories(dir);
    write_pair(dir / "a.exr", dir / "b.exr", n);
    double best_load = 1e30, best_compare = 1e30, best_cpu = 1e30;
    cmp::CompareResult r;
    for (int run = 0; run < 3; ++run) {
        const double t0 = now();
        const cmp::Image a = cmp::load_image(dir / "a.exr"), b = cmp::load_image(dir / "b.exr");
        const double t1 = now();
        const double c1 = cpu();
        r = cmp::compare_images(a, b);
        const double t2 = now();
        fmt::print("  run {}: compare {:.3f} s wall, {:.3f} s CPU\n", run, t2 - t1, cpu() - c1);
        best_cpu = std::min(best_cpu, cpu() - c1);
        best_load = std::min(best_load, t1 - t0);
        best_compare = std::min(best_compare, t2 - t1);
    }
    fs::remove_all(dir);
    fmt::print("compare_bench: {}x{} EXR pair, {} hardware threads\n", n, n,
               std::thread::hardware_concurrency());
    fmt::print("  load both (OIIO, decode, SHA-256): {:.3f} s\n", best_load);
    fmt::print(
        "  compare, every metric over {} masks (stats, SSIM, FLIP, gain, shift): {:.3f} s  (target "
        "< 1 s)\n",
        r.masks.size(), best_compare);
    double load[3] = {-1, -1, -1};
    ::getloadavg(load, 3);
    fmt::print(
        "  compare CPU time (all threads): {:.3f} s; load average at exit {:.2f} {:.2f} {:.2f} (1, "
        "5, 15 min)\n",
        best_cpu, load[0], load[1], load[2]);
    fmt::print(
        "  check: gain {:.4f} (expect 1.02), shift dx {:+.3f} px (expect +0.3), FLIP mean {:.4f}\n",
        r.gain.gain, r.shift.dx, r.masks.front().flip_mean.value_or(-1));
    return 0;
}
