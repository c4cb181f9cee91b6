#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>

#include "compare/reports.h"

namespace shadecheck::compare {

namespace {

std::string number(double v) {
    return std::isinf(v) ? (v > 0 ? "inf" : "-inf") : fmt::format("{:.6g}", v);
}

std::string input_line(const char* which, const ImageInfo& i) {
    return fmt::format("{}: {} ({}, {}, decoded {}; sha256 {})\n", which, i.path, i.format,
                       i.pixel_type, i.transfer, i.sha256.substr(0, 16));
}

std::string mask_lines(const MaskResult& m, const CompareOptions& o) {
    const PixelMetrics& p = m.metrics;
    std::string s = fmt::format("{}: {} pixels compared of {}", m.name, p.pixels, p.mask_pixels);
    if (p.pixels == 0) return s + "\n";
    s += fmt::format("  MAE {}  RMSE {}  PSNR {} dB (peak {:g})\n", number(p.mean_abs),
                     number(p.rmse), number(p.psnr), o.psnr_peak);
    s += fmt::format("  max |B-A| {} at ({}, {}) {}: A {} B {}\n", number(p.max_abs.error),
                     p.max_abs.x, p.max_abs.y, p.max_abs.channel, number(p.max_abs.a),
                     number(p.max_abs.b));
    s += fmt::format("  relative error (floor {:g}): mean {}  max {} at ({}, {}) {}\n",
                     o.relative_floor, number(p.mean_rel), number(p.max_rel.error), p.max_rel.x,
                     p.max_rel.y, p.max_rel.channel);
    if (m.ssim || m.flip_mean)
        s += fmt::format(
            "  SSIM {}  FLIP mean {} p95 {} max {}; weighted median {} quartiles {} {}\n",
            m.ssim ? number(*m.ssim) : "-", m.flip_mean ? number(*m.flip_mean) : "-",
            m.flip_p95 ? number(*m.flip_p95) : "-", m.flip_max ? number(*m.flip_max) : "-",
            m.flip_weighted_median ? number(*m.flip_weighted_median) : "-",
            m.flip_weighted_q1 ? number(*m.flip_weighted_q1) : "-",
            m.flip_weighted_q3 ? number(*m.flip_weighted_q3) : "-");
    s += "  pixels over:";
    for (std::size_t i = 0; i < p.over.size(); ++i) {
        const OverCount& o2 = p.over[i];
        s += fmt::format(" {}{:g}{}: {:.4g}%",
                         i == 0   ? "fail "
                         : i == 1 ? "warn "
                                  : "",
                         o2.threshold, o2.relative > 0 ? fmt::format("&rel>{:g}", o2.relative) : "",
                         o2.percent);
        if (i == 1) s += " |";
    }
    return s + "\n";
}

/// "123 pixels (4.5%) over 0.001 (fail)": idiff's count lines, one per level.
std::string over_line(const MaskResult& m, std::size_t index, const char* level) {
    if (index >= m.metrics.over.size()) return "";
    const OverCount& o = m.metrics.over[index];
    return fmt::format("{} pixels ({:.3g}%) over {:g}{} ({})", o.pixels, o.percent, o.threshold,
                       o.relative > 0 ? fmt::format(" and relative {:g}", o.relative) : "", level);
}

}  // namespace

std::string text_brief(const CompareResult& r) {
    std::string s = fmt::format(
        "Comparing \"{}\" and \"{}\": {}x{}, {}; decoded {} / {}\n", r.a.path, r.b.path, r.width,
        r.height, fmt::format("{}", fmt::join(r.channels, ",")), r.a.transfer, r.b.transfer);
    if (const MaskResult* all = find_mask(r, "all"); all && all->metrics.pixels > 0) {
        const PixelMetrics& p = all->metrics;
        s += fmt::format("  mean error {}, RMS error {}, PSNR {} dB\n", number(p.mean_abs),
                         number(p.rmse), number(p.psnr));
        s += fmt::format("  max error {}", number(p.max_abs.error));
        if (p.max_abs.error != 0)
            s += fmt::format(" @ ({}, {}, {}): A {} vs B {}", p.max_abs.x, p.max_abs.y,
                             p.max_abs.channel, number(p.max_abs.a), number(p.max_abs.b));
        s += "\n";
    }
    for (const auto& [name, gate] : r.gates.masks) {
        const MaskResult* m = find_mask(r, name);
        if (!m || m->metrics.pixels == 0) continue;
        s +=
            fmt::format("  {}: {}, {}\n", name, over_line(*m, 0, "fail"), over_line(*m, 1, "warn"));
    }
    for (const auto& f : r.findings) s += "finding: " + f + "\n";
    for (const auto& w : r.warnings) s += "warning: " + w + "\n";
    for (const auto& c : r.evaluation.checks)
        if (c.outcome != Verdict::pass) s += to_string(c.outcome) + ": " + c.message + "\n";
    return s + to_string(r.evaluation.verdict) + "\n";
}

std::string text_summary(const CompareResult& r) {
    std::string s = input_line("A", r.a) + input_line("B", r.b);
    s += fmt::format("size {}x{}, channels {}; masks from {}\n", r.width, r.height,
                     fmt::format("{}", fmt::join(r.channels, ",")), r.mask_source);
    for (const auto& m : r.masks) s += mask_lines(m, r.options);
    if (r.gain.valid)
        s += fmt::format("gain: B = {:.6g} x A (RMSE after gain {})\n", r.gain.gain,
                         number(r.gain.rmse_after));
    if (r.shift.valid)
        s += fmt::format("shift: dx {:+.3f} px, dy {:+.3f} px (peak {:.2f}, crop {}x{})\n",
                         r.shift.dx, r.shift.dy, r.shift.peak, r.shift.crop_width,
                         r.shift.crop_height);
    for (const auto& f : r.findings) s += "finding: " + f + "\n";
    for (const auto& w : r.warnings) s += "warning: " + w + "\n";
    for (const auto& c : r.evaluation.checks)
        if (c.outcome != Verdict::pass) s += to_string(c.outcome) + ": " + c.message + "\n";
    return s + to_string(r.evaluation.verdict) + "\n";
}

}  // namespace shadecheck::compare
