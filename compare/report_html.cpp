// The HTML report: one folder, no server, no network. The page records its
// own health in the DOM for headless tests: <html data-images-loaded="k/n">
// once every image has loaded, data-errors="n" and <pre id="errors"> for
// script errors, failed images and console.error/console.warn calls.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <filesystem>

#include "compare/error_maps.h"
#include "compare/reports.h"
#include "compare/web/web_assets.h"
#include "util/atomic_write.h"
#include "util/error.h"

namespace shadecheck::compare {

namespace {

std::string esc(const std::string& s) {
    return html_escape(s);
}

std::string num(double v) {
    return std::isinf(v) ? "∞" : fmt::format("{:.4g}", v);
}
std::string opt(const std::optional<double>& v) {
    return v ? num(*v) : "–";
}

std::string metrics_table(const CompareResult& r) {
    std::string s =
        "<table id=\"metrics\"><tr><th class=l>mask</th><th>pixels</th><th>MAE</th><th>RMSE</th>"
        "<th>PSNR dB</th><th class=l>max |B−A| (x, y, channel: A → B)</th><th>mean rel</th>"
        "<th>max rel</th><th>% over fail</th><th>SSIM</th><th>FLIP mean</th><th>FLIP "
        "p95</th></tr>\n";
    for (const auto& m : r.masks) {
        const PixelMetrics& p = m.metrics;
        s += fmt::format(
            "<tr><td class=l title=\"{}\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
            "<td class=l>{} ({}, {}, {}: {} → {})</td><td>{}</td><td>{}</td><td>{}</td>"
            "<td>{}</td><td>{}</td><td>{}</td></tr>\n",
            esc(m.description), esc(m.name), p.pixels, num(p.mean_abs), num(p.rmse), num(p.psnr),
            num(p.max_abs.error), p.max_abs.x, p.max_abs.y, esc(p.max_abs.channel),
            num(p.max_abs.a), num(p.max_abs.b), num(p.mean_rel), num(p.max_rel.error),
            p.over.empty() ? "–" : num(p.over[0].percent), opt(m.ssim), opt(m.flip_mean),
            opt(m.flip_p95));
    }
    return s + "</table>\n";
}

std::string checks_table(const CompareResult& r) {
    std::string s =
        "<table id=\"checks\"><tr><th class=l>outcome</th><th class=l>check</th></tr>\n";
    for (const auto& c : r.evaluation.checks)
        s += fmt::format("<tr class=\"{}\"><td class=l>{}</td><td class=l>{}</td></tr>\n",
                         c.outcome == Verdict::fail   ? "fail"
                         : c.outcome == Verdict::warn ? "warn"
                                                      : "",
                         to_string(c.outcome), esc(c.message));
    return s + "</table>\n";
}

std::string list(const char* title, const std::vector<std::string>& items) {
    if (items.empty()) return "";
    std::string s = fmt::format("<h3>{}</h3><ul>", title);
    for (const auto& i : items) s += "<li>" + esc(i) + "</li>";
    return s + "</ul>\n";
}

std::string figure(const std::string& id, const std::string& caption, const std::string& img,
                   int extra) {
    return fmt::format(
        "<figure><figcaption>{}</figcaption><div class=\"view\" id=\"{}\" data-extra=\"{}\">"
        "{}</div></figure>\n",
        caption, id, extra, img);
}

std::string page(const CompareResult& r, double scale) {
    const std::string verdict = to_string(r.evaluation.verdict);
    std::string s = fmt::format(
        "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<script>{}</script>\n"
        "<title>shadecheck compare: {}</title><style>{}</style></head>\n"
        "<body data-width=\"{}\" data-height=\"{}\">\n<h1><span class=\"{}\">{}</span> — B against "
        "A</h1>\n"
        "<p>A: <code>{}</code> ({}, {})<br>B: <code>{}</code> ({}, {})<br>{}x{}, channels {}; "
        "masks: {}</p>\n",
        html_health_script(), verdict, web::report_style(), r.width, r.height, verdict, verdict,
        esc(r.a.path), esc(r.a.format), esc(r.a.transfer), esc(r.b.path), esc(r.b.format),
        esc(r.b.transfer), r.width, r.height, esc(fmt::format("{}", fmt::join(r.channels, ","))),
        esc(r.mask_source));
    s += list("Findings", r.findings) + list("Warnings", r.warnings);
    s += "<p id=\"controls\">zoom <button id=\"zoom-out\">−</button><button "
         "id=\"zoom-in\">+</button>"
         "<button id=\"zoom-reset\">fit</button><button id=\"zoom-pixel\">1:1</button> <span "
         "id=\"zoom-level\"></span>"
         " · wheel zooms, drag pans (all views together) · error map <select id=\"map-select\">"
         "<option value=\"abs.png\">|B−A| (magma)</option><option value=\"signed.png\">B−A (blue "
         "darker, red brighter)</option>";
    if (!r.flip.v.empty()) s += "<option value=\"flip.png\">FLIP</option>";
    s += "</select> · <label><input type=\"checkbox\" id=\"hover\" checked> hover flips "
         "A/B</label></p>\n<div class=\"views\">\n";
    s += figure("view-a", "A (preview: clamp to [0,1], sRGB)", "<img src=\"a.png\" alt=\"A\">", 0);
    s += figure("view-b", "B (preview: clamp to [0,1], sRGB)", "<img src=\"b.png\" alt=\"B\">", 0);
    s += figure("view-flip", "flip: showing <b id=\"flip-label\">A</b> (click to toggle)",
                "<img id=\"flip-img\" src=\"a.png\" alt=\"A or B\">", 0);
    s += figure(
        "view-map",
        fmt::format(
            "error map, full scale {:.3g} (FLIP: 0–1); grey = outside region, green = NaN/Inf",
            scale),
        "<img id=\"map-img\" src=\"abs.png\" alt=\"error map\">", 28);
    s += "</div>\n<h3>Metrics</h3>" + metrics_table(r) + "<h3>Checks</h3>" + checks_table(r);
    s += fmt::format("<p>FLIP input: {}. PPD {:g}. <a href=\"result.json\">result.json</a></p>\n",
                     esc(r.flip_input), r.options.ppd);
    s += fmt::format("<pre id=\"errors\"></pre>\n<script>{}</script>\n</body></html>\n",
                     web::viewer_script());
    return s;
}

}  // namespace

void write_html(const std::filesystem::path& dir, const CompareResult& r, const Image& a,
                const Image& b, double scale) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec)
        throw Error(ErrorKind::io,
                    fmt::format("{}: cannot create folder: {}", dir.string(), ec.message()));
    write_png(dir / "a.png", preview(a));
    write_png(dir / "b.png", preview(b));
    write_error_maps(r, dir, scale);
    write_json(dir / "result.json", r);
    write_text_atomically(dir / "index.html", page(r, scale));
}

const char* html_health_script() {
    return web::health_script();
}

}  // namespace shadecheck::compare
