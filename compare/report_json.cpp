#include <nlohmann/json.hpp>

#include <cmath>

#include "compare/colour.h"
#include "compare/png_writer.h"
#include "compare/reports.h"
#include "compare/ssim.h"
#include "util/atomic_write.h"

namespace shadecheck::compare {

namespace {

using nlohmann::json;

json number(double v) {
    if (std::isnan(v)) return "nan";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    return v;
}

json optional_number(const std::optional<double>& v) {
    return v ? number(*v) : json(nullptr);
}

json input(const ImageInfo& i) {
    return {{"path", i.path},
            {"sha256", i.sha256},
            {"format", i.format},
            {"colorspace", i.colorspace},
            {"transfer", i.transfer},
            {"pixel_type", i.pixel_type},
            {"display_referred", i.display_referred},
            {"file_channels", i.file_channels}};
}

json worst(const WorstValue& w) {
    return {{"error", number(w.error)}, {"x", w.x},         {"y", w.y},
            {"channel", w.channel},     {"a", number(w.a)}, {"b", number(w.b)}};
}

json mask(const MaskResult& m) {
    const PixelMetrics& p = m.metrics;
    json over = json::array();
    for (const auto& o : p.over)
        over.push_back({{"threshold", number(o.threshold)},
                        {"relative", number(o.relative)},
                        {"pixels", o.pixels},
                        {"percent", o.percent}});
    return {{"name", m.name},
            {"description", m.description},
            {"mask_pixels", p.mask_pixels},
            {"pixels", p.pixels},
            {"nonfinite_a", p.nonfinite_a},
            {"nonfinite_b", p.nonfinite_b},
            {"nan_a", p.nan_a},
            {"nan_b", p.nan_b},
            {"mae", number(p.mean_abs)},
            {"mean_signed", number(p.mean_signed)},
            {"rmse", number(p.rmse)},
            {"psnr_db", number(p.psnr)},
            {"max_abs", worst(p.max_abs)},
            {"mean_relative", number(p.mean_rel)},
            {"max_relative", worst(p.max_rel)},
            {"over", over},
            {"ssim", optional_number(m.ssim)},
            {"flip",
             {{"mean", optional_number(m.flip_mean)},
              {"p95", optional_number(m.flip_p95)},
              {"weighted_median", optional_number(m.flip_weighted_median)},
              {"weighted_q1", optional_number(m.flip_weighted_q1)},
              {"weighted_q3", optional_number(m.flip_weighted_q3)},
              {"max", optional_number(m.flip_max)}}}};
}

json gate(const Gate& g) {
    return {{"fail", number(g.fail)},
            {"warn", number(g.warn)},
            {"fail_percent", number(g.fail_percent)},
            {"warn_percent", number(g.warn_percent)},
            {"hard_fail", number(g.hard_fail)},
            {"hard_warn", number(g.hard_warn)},
            {"fail_relative", number(g.fail_relative)},
            {"warn_relative", number(g.warn_relative)},
            {"fail_flip", number(g.fail_flip)},
            {"warn_flip", number(g.warn_flip)},
            {"allow_failures", g.allow_failures}};
}

json options(const CompareResult& r) {
    const CompareOptions& o = r.options;
    return {{"relative_floor", o.relative_floor},
            {"psnr_peak", o.psnr_peak},
            {"ignore_edges", o.ignore_edges},
            {"user_mask", bool(o.user_mask)},
            {"mask_source", r.mask_source},
            {"ssim",
             {{"enabled", o.ssim},
              {"on", "sRGB-encoded luminance of the FLIP display image"},
              {"window", "11x11 Gaussian, sigma 1.5"},
              {"k1", SsimConstants::k1},
              {"k2", SsimConstants::k2},
              {"dynamic_range", 1.0}}},
            {"flip",
             {{"enabled", o.flip},
              {"ppd", o.ppd},
              {"exposure_ev", o.flip_exposure},
              {"hdr_flip", r.hdr_flip ? json{{"start_ev", r.hdr_flip->start},
                                             {"stop_ev", r.hdr_flip->stop},
                                             {"exposures", r.hdr_flip->count},
                                             {"note", r.hdr_flip->note}}
                                      : json(nullptr)},
              {"input", r.flip_input}}}};
}

json checks(const Evaluation& ev) {
    json out = json::array();
    for (const auto& c : ev.checks)
        out.push_back({{"mask", c.mask},
                       {"test", c.test},
                       {"outcome", to_string(c.outcome)},
                       {"value", number(c.value)},
                       {"limit", number(c.limit)},
                       {"message", c.message}});
    return out;
}

}  // namespace

std::string to_json(const CompareResult& r) {
    json masks = json::array(), gates = json::object();
    for (const auto& m : r.masks) masks.push_back(mask(m));
    for (const auto& [name, g] : r.gates.masks) gates[name] = gate(g);
    const json doc = {
        {"schema", "shadecheck-compare/1"},
        {"verdict", to_string(r.evaluation.verdict)},
        {"exit_code", int(r.evaluation.verdict)},
        {"seconds", r.seconds},
        {"inputs", {{"a", input(r.a)}, {"b", input(r.b)}}},
        {"width", r.width},
        {"height", r.height},
        {"channels", r.channels},
        {"options", options(r)},
        {"masks", masks},
        {"diagnostics",
         {{"gain",
           {{"valid", r.gain.valid},
            {"gain", number(r.gain.gain)},
            {"rmse_after", number(r.gain.rmse_after)}}},
          {"shift",
           {{"valid", r.shift.valid},
            {"dx", number(r.shift.dx)},
            {"dy", number(r.shift.dy)},
            {"peak", number(r.shift.peak)},
            {"crop", {r.shift.crop_width, r.shift.crop_height}}}}}},
        {"findings", r.findings},
        {"warnings", r.warnings},
        {"gates", {{"masks", gates}, {"allow_nonfinite", r.gates.allow_nonfinite}}},
        {"checks", checks(r.evaluation)},
    };
    return doc.dump(2) + "\n";
}

void write_json(const std::filesystem::path& file, const CompareResult& r) {
    write_text_atomically(file, to_json(r));
}

}  // namespace shadecheck::compare
