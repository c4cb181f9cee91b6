// The validate report: index.html (summary, chart, one section per scene with
// its N-way matrix of renderers and pairwise error maps, the per-term images),
// atlas.html (the failure atlas). Static files, no server, no network. Each
// page records its health in the DOM for headless tests, as compare's report
// does: data-images-loaded="k/n", data-errors="n", <pre id="errors">.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <ctime>
#include <map>
#include <string_view>

#include "compare/png_writer.h"
#include "compare/reports.h"
#include "util/atomic_write.h"
#include "validate/coverage.h"
#include "validate/records.h"
#include "validate/report_writers.h"
#include "validate/run_context.h"
#include "validate/web/web_assets.h"

namespace shadecheck::validate {

namespace fs = std::filesystem;

namespace {

// Every value this page shows goes through html_escape (util/escape.h); the
// two kinds of value that are not text have their own encoders, whose output
// html_escape leaves unchanged:

/// An element id (and its "#" link) from a name that may hold any byte (a scene
/// file's stem): [A-Za-z0-9.-] kept, every other byte as _XX (hex), so that
/// distinct names give distinct ids and no id carries markup.
std::string anchor_id(const std::string& prefix, const std::string& name) {
    std::string id = prefix;
    for (const unsigned char ch : name)
        if (std::isalnum(ch) || ch == '.' || ch == '-')
            id += char(ch);
        else
            id += fmt::format("_{:02x}", ch);
    return id;
}

/// A relative file path as a URL: each byte outside [A-Za-z0-9._~/-]
/// percent-encoded, so that a name holding '#', '?' or '%' still names its file.
std::string url(const std::string& rel) {
    std::string u;
    for (const unsigned char ch : rel)
        if (std::isalnum(ch) || std::string_view("._~/-").find(char(ch)) != std::string_view::npos)
            u += char(ch);
        else
            u += fmt::format("%{:02X}", ch);
    return u;
}

std::string head(const std::string& title) {
    return fmt::format(
        "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<script>{}</script>\n"
        "<title>{}</title><style>{}</style></head>\n<body>\n",
        compare::html_health_script(), html_escape(title), web::report_style());
}

std::string tail() {
    return "<pre id=\"errors\"></pre>\n</body></html>\n";
}

std::string num(const Json& v) {
    if (v.is_number()) return fmt::format("{:.3g}", v.get<double>());
    if (v.is_string()) return html_escape(v.get<std::string>());
    return "–";
}

std::string verdict_span(const std::string& v) {
    return fmt::format("<span class=\"{}\">{}</span>", html_escape(v),
                       html_escape(v.empty() ? "–" : v));
}
std::string verdict_span(Verdict v) {
    return verdict_span(to_string(v));
}

const Json* find_mask(const ComparisonRecord& cmp, const std::string& name) {
    if (!cmp.metrics.is_object() || !cmp.metrics.contains("masks")) return nullptr;
    for (const Json& m : cmp.metrics["masks"])
        if (m.value("name", "") == name) return &m;
    return nullptr;
}

std::string metric(const Json* mask, const std::string& path) {
    if (!mask) return "–";
    const Json* j = mask;
    std::size_t start = 0;
    while (start <= path.size()) {
        const auto dot = path.find('.', start);
        const std::string key =
            path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
        if (!j->is_object() || !j->contains(key)) return "–";
        j = &(*j)[key];
        if (dot == std::string::npos) break;
        start = dot + 1;
    }
    return num(*j);
}

std::string renderers_block(const Results& results) {
    std::string s = "<p>Renderers: ";
    std::string banners;
    for (const RendererRecord& r : results.renderers) {
        if (r.status == RendererStatus::available)
            s += fmt::format("<b>{}</b> {} · ", html_escape(r.name),
                             html_escape(r.version.value_or("")));
        else if (r.status == RendererStatus::missing)
            banners += fmt::format(
                "<div class=\"banner\">MISSING <b>{}</b>: {} — it was asked for, so every "
                "comparison with it is an ERROR (--allow-missing skips it).</div>\n",
                html_escape(r.name), html_escape(r.reason.value_or("")));
        else
            banners += fmt::format(
                "<div class=\"banner\">SKIPPED <b>{}</b>: {} — no comparison against it "
                "passed; every scene shows it as skipped.</div>\n",
                html_escape(r.name), html_escape(r.reason.value_or("")));
    }
    return s + "</p>\n" + banners;
}

/// The order of the comparisons table: what needs a look first.
int order(Verdict v) {
    switch (v) {
        case Verdict::error:
            return 0;
        case Verdict::failure:
            return 1;
        case Verdict::warning:
            return 2;
        case Verdict::skipped:
            return 3;
        case Verdict::pass:
            return 4;
        case Verdict::info:
            return 5;
    }
    return 6;
}

std::string summary_rows(const Results& results) {
    std::string s = "<table id=\"scenes\"><tr><th>scene</th>";
    for (const RendererRecord& r : results.renderers) s += "<th>" + html_escape(r.name) + "</th>";
    s += "<th>verdict</th><th>reason</th></tr>\n";
    std::vector<const ItemRecord*> scenes;
    for (const ItemRecord& scene : results.scenes) scenes.push_back(&scene);
    std::stable_sort(scenes.begin(), scenes.end(), [](const ItemRecord* x, const ItemRecord* y) {
        return order(x->verdict) < order(y->verdict);
    });
    for (const ItemRecord* scene : scenes) {
        s += fmt::format("<tr data-verdict=\"{}\"><td><a href=\"#{}\">{}</a></td>",
                         to_string(scene->verdict), anchor_id("scene-", scene->name),
                         html_escape(scene->name));
        for (const RendererRecord& r : results.renderers) {
            // native: the first method comparison that did not pass, else PASS.
            std::optional<Verdict> v;
            for (const ComparisonRecord& c : scene->comparisons)
                if ((r.name == "native" && c.id.rfind("native.raytrace--native", 0) == 0 &&
                     (!v || *v == Verdict::pass)) ||
                    c.id == "native.raytrace--" + r.name)
                    v = c.verdict;
                else if (c.id == "native.raytrace--" + r.name + ".objectId" &&
                         (!v || *v == Verdict::pass || *v == Verdict::warning))
                    v = c.verdict;  // a user's renderer: its object ids too
            s += "<td>" + (v ? verdict_span(*v) : verdict_span(std::string())) + "</td>";
        }
        s += fmt::format("<td>{}</td><td><small>{}</small></td></tr>\n",
                         verdict_span(scene->verdict), html_escape(scene->reason));
    }
    return s + "</table>\n";
}

std::string render_cell(const RenderRecord& r) {
    std::string s = fmt::format("<b>{}</b>", html_escape(r.id));
    if (r.image)
        s += fmt::format("<br><img class=\"r\" src=\"{}\" alt=\"{}\">", url(*r.image),
                         html_escape(r.id));
    if (r.seconds) s += fmt::format("<br><small>{:.3f} s", *r.seconds);
    if (r.cache) s += " · cache " + html_escape(*r.cache);
    if (r.seconds) s += "</small>";
    if (r.status != RenderStatus::ok)
        s += fmt::format(
            "<br>{} <small>{}</small>",
            verdict_span(r.status == RenderStatus::error ? Verdict::error : Verdict::skipped),
            html_escape(r.reason.value_or("")));
    return s;
}

/// The comparison's gate map, linked to compare's own page of the pair.
std::string gate_thumbnail(const ComparisonRecord& c, const char* cls) {
    if (!c.maps || !c.maps->gate) return "";
    const std::string img =
        fmt::format("<img class=\"{}\" src=\"{}\" alt=\"gate map\">", cls, url(*c.maps->gate));
    if (!c.maps->viewer) return img;
    return fmt::format(
        "<a class=\"viewer\" href=\"{}\" title=\"compare's page: A/B flip, zoom\">{}</a>",
        url(*c.maps->viewer), img);
}

/// Rows and columns: native raytrace and each reference; the diagonal shows
/// the render, the upper triangle the pair's verdict and gate map, linked to
/// compare's page of the pair.
std::string matrix(const ItemRecord& scene) {
    std::vector<const RenderRecord*> axes;
    for (const RenderRecord& r : scene.renders)
        if (r.id == "native.raytrace" || r.renderer != "native") axes.push_back(&r);
    std::string s = "<table class=\"matrix\"><tr><th></th>";
    for (const RenderRecord* a : axes) s += "<th>" + html_escape(a->id) + "</th>";
    s += "</tr>\n";
    // native.raytrace-as-phong stands in for native.raytrace where a reference has no Gouraud
    auto same = [](std::string x, const std::string& y) {
        if (x.rfind("native.raytrace", 0) == 0) x = "native.raytrace";
        return x == y;
    };
    for (std::size_t i = 0; i < axes.size(); ++i) {
        s += "<tr><th>" + html_escape(axes[i]->id) + "</th>";
        for (std::size_t j = 0; j < axes.size(); ++j) {
            if (i == j) {
                s += "<td>" + render_cell(*axes[i]) + "</td>";
                continue;
            }
            if (j < i) {
                s += "<td></td>";
                continue;
            }
            const std::string& a = axes[i]->id;
            const std::string& b = axes[j]->id;
            const ComparisonRecord* found = nullptr;
            for (const ComparisonRecord& c : scene.comparisons)
                if ((same(c.a, a) && same(c.b, b)) || (same(c.a, b) && same(c.b, a))) found = &c;
            if (!found) {
                s += "<td>–</td>";
                continue;
            }
            s += fmt::format("<td class=\"pair\">{}<br>{}</td>", verdict_span(found->verdict),
                             gate_thumbnail(*found, "m"));
        }
        s += "</tr>\n";
    }
    return s + "</table>\n";
}

/// A comparison's gates, one line per region: its thresholds, its pixels over
/// them, its worst error; then the edge band. And the pixels over their own
/// region's thresholds (band included), of all compared.
std::pair<std::string, std::string> gates_cells(const ComparisonRecord& c) {
    if (!c.gates.is_object()) return {"", "–"};
    std::size_t n = 0, bad = 0;
    for (const Json& g : c.gates["regions"]) {
        n += g.value("pixels", std::size_t(0)) + g.value("band_pixels", std::size_t(0));
        bad += g.value("over", std::size_t(0)) + g.value("band_over", std::size_t(0));
    }
    const std::string over =
        n > 0 ? fmt::format("{} of {} ({:.3g}%)", bad, n, 100.0 * double(bad) / double(n)) : "–";
    std::string tol;
    for (const Json& g : c.gates["regions"]) {
        if (g.value("pixels", 0) == 0 && g.value("band_pixels", 0) == 0) continue;
        tol += fmt::format("<li>{}: gate {} abs / {} rel; {} of {} pixels over; max {}</li>",
                           html_escape(g.value("name", "")), num(g["abs"]), num(g["rel"]),
                           g.value("over", 0), g.value("pixels", 0), num(g["max_abs"]));
    }
    const Json& band = c.gates["band"];
    tol += fmt::format("<li>edge band: {} of {} over (cap {}%)</li>", band.value("over", 0),
                       band.value("pixels", 0), num(band["cap_percent"]));
    return {fmt::format("<ul>{}</ul><small>gates: {}</small>", tol,
                        html_escape(c.gates.value("source", ""))),
            over};
}

/// The scale of every gate map.
std::string gate_legend() {
    return "<div class=\"legend\">gate map: each pixel's |B−A| over its own region's gate, "
           "<span>0</span><span class=\"ramp\"></span><span>1 = the gate</span> · "
           "<span class=\"over\"></span> over the gate (outlined in cyan) · "
           "<span class=\"grey\"></span> not compared</div>\n";
}

/// A word for the shell: single-quoted unless it is plainly safe.
std::string shell_word(const std::string& w) {
    if (!w.empty() && w.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                          "0123456789._-/,=") == std::string::npos)
        return w;
    std::string q = "'";
    for (const char ch : w) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
    return q + "'";
}

/// A regular expression that matches exactly `name` (validate's -k).
std::string exact_pattern(const std::string& name) {
    std::string p = "^";
    for (const char ch : name) {
        if (std::string_view("\\^$.|?*+()[]{}").find(ch) != std::string_view::npos) p += '\\';
        p += ch;
    }
    return p + "$";
}

/// The renderer a render id belongs to ("native.raster" → native).
std::string renderer_of(const std::string& id) {
    const auto dot = id.find('.');
    const std::string r = id.substr(0, dot);
    return r == "closed-form" ? "native" : r;
}

std::string reproduce(const ItemRecord& scene, const ComparisonRecord& c) {
    std::string renderers = "native", subject;
    for (const std::string& r : {renderer_of(c.a), renderer_of(c.b)}) {
        if (r == "native" || renderers.find(r) != std::string::npos) continue;
        if (r == "povray" || r == "blender" || r == "gl")
            renderers += "," + r;
        else  // a user's renderer: its own flag, with the command of the run
            subject = fmt::format(" --renderer {}='COMMAND' (COMMAND as in the run)", r);
    }
    std::string s = fmt::format("shadecheck validate -k {} --renderers {}{} --keep-exr --out {}",
                                shell_word(exact_pattern(scene.name)), renderers, subject,
                                shell_word("repro-" + scene.name));
    if (c.maps && c.maps->a_exr && c.maps->b_exr)
        s += fmt::format("\nshadecheck compare {} {}", shell_word(*c.maps->a_exr),
                         shell_word(*c.maps->b_exr));
    return fmt::format(
        "<p>Reproduce with (the first line in the folder of the suite; for a scene of your own, "
        "put its file after <code>validate</code>; the second re-measures the kept images "
        "from this folder):</p><pre class=\"cmd\">{}</pre>\n",
        html_escape(s));
}

/// A failing subject renderer's diagnosis (diagnose.h): the fit's terms and
/// share, the cause, and each catalogue entry considered with its share.
std::string diagnosis_block(const ComparisonRecord& c) {
    const Json& d = c.diagnosis;
    if (!d.is_object()) return "";
    std::string line = d.value("summary", "");
    if (line.rfind("diagnosis: ", 0) == 0) line.erase(0, 11);
    std::string s =
        fmt::format("<div class=\"diagnosis\"><p><b>Diagnosis</b>: {}</p>", html_escape(line));
    if (d.contains("hypotheses") && d["hypotheses"].is_array() && !d["hypotheses"].empty()) {
        s += "<table><tr><th>mistake</th><th>what it is</th><th>the residual's shape</th>"
             "<th>share of the error explained</th></tr>";
        for (const Json& h : d["hypotheses"])
            s += fmt::format(
                "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td "
                "class=\"n\">{:.1f}%</td></tr>",
                html_escape(h.value("id", "")), html_escape(h.value("title", "")),
                html_escape(h.value("shape", "")), 100 * std::max(0.0, h.value("share", 0.0)));
        s += "</table>";
    }
    return s + "</div>\n";
}

std::string comparison_details(const ItemRecord& scene, const ComparisonRecord& c,
                               const std::string& regions) {
    std::string s = diagnosis_block(c) + regions;
    if (c.maps) {
        // At their own size: the gate map is drawn at least 256 pixels wide, and
        // compare's maps carry their scale bar, legible only unscaled.
        s += gate_legend() + "<p>" + gate_thumbnail(c, "nat");
        for (const auto& [file, alt] :
             {std::pair{&c.maps->abs, "|B−A|"}, std::pair{&c.maps->signed_map, "B−A"}})
            s += fmt::format(" <img class=\"nat\" src=\"{}\" alt=\"{}\">", url(*file), alt);
        if (c.maps->flip)
            s += fmt::format(" <img class=\"nat\" src=\"{}\" alt=\"FLIP\">", url(*c.maps->flip));
        s += fmt::format(
            "</p><p><small>then compare's maps: |B−A| and B−A scaled to this pair's largest "
            "error ({}), FLIP 0 to 1</small></p>",
            c.map_scale ? fmt::format("{:.3g}", *c.map_scale) : "–");
        std::string links;
        if (c.maps->viewer)
            links += fmt::format("<a href=\"{}\">compare's page of the pair (A/B flip, zoom)</a>",
                                 url(*c.maps->viewer));
        for (const auto* exr : {&c.maps->a_exr, &c.maps->b_exr})
            if (*exr)
                links += fmt::format(" · <a href=\"{}\">{}</a>", url(**exr), html_escape(**exr));
        s += "<p>" + links + "</p>\n";
    }
    if (is_problem(c.verdict) || c.verdict == Verdict::warning) s += reproduce(scene, c);
    return s;
}

/// Every comparison of the run, worst first, one compact row each with the
/// full reason and the details below it.
std::string comparisons_table(const Results& results) {
    std::vector<std::pair<const ItemRecord*, const ComparisonRecord*>> rows;
    for (const ItemRecord& scene : results.scenes)
        for (const ComparisonRecord& c : scene.comparisons) rows.emplace_back(&scene, &c);
    std::stable_sort(rows.begin(), rows.end(), [](const auto& x, const auto& y) {
        return order(x.second->verdict) < order(y.second->verdict);
    });
    std::map<Verdict, int> counts;
    for (const auto& [scene, c] : rows) ++counts[c->verdict];
    std::string s =
        "<h2 id=\"all-comparisons\">Comparisons, worst first</h2>\n<p id=\"filter\">show ";
    for (const Verdict v : {Verdict::error, Verdict::failure, Verdict::warning, Verdict::skipped,
                            Verdict::pass, Verdict::info})
        s += fmt::format("<label><input type=\"checkbox\" value=\"{0}\" checked> {1} ({2})</label>",
                         to_string(v), verdict_span(v), counts[v]);
    s += "<button id=\"only-problems\">only failures and errors</button></p>\n" + gate_legend();
    s += "<table id=\"comparisons\"><tr><th>scene</th><th>comparison (A vs B)</th><th>verdict</th>"
         "<th>interior max |B−A|</th><th>all max |B−A|</th><th>pixels over their gate</th>"
         "<th>PSNR dB</th><th>SSIM</th><th>FLIP mean</th><th>gate map</th></tr>\n";
    for (const auto& [scene, c] : rows) {
        const Json* all = find_mask(*c, "all");
        const Json* interior = find_mask(*c, "interior");
        const auto [regions, over] = gates_cells(*c);
        const std::string v = to_string(c->verdict);
        s += fmt::format(
            "<tr class=\"cmp\" data-verdict=\"{}\"><td><a href=\"#{}\">{}</a></td><td>{}</td>"
            "<td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td>"
            "<td class=\"n\">{}</td><td class=\"n\">{}</td><td "
            "class=\"n\">{}</td><td>{}</td></tr>\n",
            v, anchor_id("scene-", scene->name), html_escape(scene->name), html_escape(c->id),
            verdict_span(c->verdict), metric(interior, "max_abs.error"),
            metric(all, "max_abs.error"), over, metric(all, "psnr_db"), metric(all, "ssim"),
            metric(all, "flip.mean"), gate_thumbnail(*c, "t"));
        s += fmt::format(
            "<tr class=\"more\" data-verdict=\"{}\"><td colspan=\"10\"><details{}>"
            "<summary class=\"reason\">{}</summary>{}</details></td></tr>\n",
            v, is_problem(c->verdict) ? " open" : "", html_escape(c->reason),
            comparison_details(*scene, *c, regions));
    }
    return s + "</table>\n";
}

std::string terms_block(const ItemRecord& scene) {
    std::string s;
    for (const RenderRecord& r : scene.renders)
        for (const RenderTerm& t : r.terms.value_or(std::vector<RenderTerm>{}))
            s += fmt::format(
                "<figure style=\"display:inline-block\"><img class=\"r\" src=\"{}\" alt=\"{}\">"
                "<figcaption>{} {}</figcaption></figure>",
                url(t.image), html_escape(t.name), html_escape(r.id), html_escape(t.name));
    return s.empty() ? "" : "<h4>Per-term images (linear, summed to the render)</h4>\n" + s + "\n";
}

/// A scene's renders: folded away unless the scene needs a look.
/// Unix seconds as "YYYY-MM-DD HH:MM:SS" in UTC.
std::string utc_time(std::int64_t unix_seconds) {
    const std::time_t t = std::time_t(unix_seconds);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char text[32];
    std::strftime(text, sizeof text, "%Y-%m-%d %H:%M:%S", &tm);
    return text;
}

std::string scene_section(const ItemRecord& scene) {
    std::string s = fmt::format(
        "<section id=\"{}\"><details class=\"scene\"{}><summary>{} {}</summary>\n<p><small>{} · "
        "{}x{} · validates: {}</small></p>\n",
        anchor_id("scene-", scene.name), is_problem(scene.verdict) ? " open" : "",
        html_escape(scene.name), verdict_span(scene.verdict), html_escape(scene.reason),
        scene.width.value_or(0), scene.height.value_or(0),
        html_escape(Json(scene.validates.value_or(std::vector<std::string>{})).dump()));
    if (scene.reused_from)
        s += fmt::format(
            "<p class=\"reused\"><small>Reused from the item store: this record was made by a "
            "run at {} UTC with the same inputs, options and executable.</small></p>\n",
            utc_time(*scene.reused_from));
    if (scene.renders.empty()) return s + "</details></section>\n";
    s += "<h4>Renderers (diagonal) and each pair's verdict and gate map (upper triangle; a map "
         "opens compare's page of the pair)</h4>\n" +
         matrix(scene);
    s += "<h4>Native methods</h4><p>";
    for (const RenderRecord& r : scene.renders)
        if (r.renderer == "native")
            s += "<span style=\"display:inline-block;margin-right:1em\">" + render_cell(r) +
                 "</span>";
    s += "</p>\n" + terms_block(scene);
    return s + "</details></section>\n";
}

std::string charts_block(const Results& results) {
    if (results.charts.empty()) return "";
    std::string s = "<section id=\"charts\"><h2>Speed against accuracy</h2>\n";
    for (const ItemRecord& chart : results.charts) {
        const std::string& name = chart.name;
        const Json& c = chart.document;
        s += fmt::format("<h3>{} {}</h3><p><small>{}</small></p>\n", html_escape(name),
                         verdict_span(chart.verdict), html_escape(chart.reason));
        if (c.contains("svg"))
            s += fmt::format(
                "<img src=\"{}\" alt=\"{} chart\" style=\"max-width:100%\"><br><a "
                "href=\"{}\">{}</a>\n",
                url(c["svg"].get<std::string>()), html_escape(name), url(c.value("csv", "")),
                html_escape(c.value("csv", "")));
    }
    return s + "</section>\n";
}

/// The chart studies and atlas regimes, as rows.
std::string studies_block(const Results& results) {
    if (results.charts.empty() && results.atlas.empty()) return "";
    std::string s =
        "<table id=\"studies\"><tr><th>study</th><th>verdict</th><th>measured</th></tr>\n";
    for (const auto& [part, items] :
         {std::pair{"chart", &results.charts}, std::pair{"atlas", &results.atlas}})
        for (const ItemRecord& item : *items)
            s += fmt::format(
                "<tr data-verdict=\"{}\"><td>{} <a href=\"{}\">{}</a></td><td>{}</td>"
                "<td><small>{}</small></td></tr>\n",
                to_string(item.verdict), part,
                std::string(part) == "chart" ? "#charts"
                                             : "atlas.html#" + anchor_id("atlas-", item.name),
                html_escape(item.name), verdict_span(item.verdict), html_escape(item.reason));
    return s + "</table>\n";
}

void write_index(const Results& results, const fs::path& out) {
    std::string s = head("shadecheck validate");
    const Verdict verdict = exit_code(results) == 0 ? Verdict::pass : Verdict::failure;
    s += fmt::format("<h1>shadecheck validate: {}</h1>\n", verdict_span(verdict));
    s += renderers_block(results);
    if (results.run.reused && *results.run.reused > 0)
        s += fmt::format(
            "<p class=\"reused\">Reused {} item(s) from the item store: their inputs, options "
            "and executable are byte for byte those of a stored run, so their records (times "
            "included) are that run's; each reused scene says when it ran. "
            "<code>--no-reuse</code> runs them again.</p>\n",
            *results.run.reused);
    // Only links whose targets this run wrote: no atlas page without regimes, no charts anchor
    // without charts.
    s += "<p><a href=\"#all-comparisons\">comparisons</a> · ";
    if (!results.atlas.empty()) s += "<a href=\"atlas.html\">failure atlas</a> · ";
    if (!results.charts.empty()) s += "<a href=\"#charts\">speed against accuracy</a> · ";
    s += "<a href=\"results.json\">results.json</a> · <a href=\"junit.xml\">junit.xml</a> · "
         "<a href=\"summary.txt\">summary.txt</a> · <a href=\"coverage.md\">coverage of the "
         "model</a></p>\n";
    s += summary_rows(results) + studies_block(results) + comparisons_table(results);
    s += "<h2>Scenes</h2>\n";
    for (const ItemRecord& scene : results.scenes) s += scene_section(scene);
    s += charts_block(results);
    s += fmt::format("<script>{}</script>\n", web::report_script());
    write_text_atomically(out / "index.html", s + tail());
}

void write_atlas_page(const Results& results, const fs::path& out) {
    std::string s = head("shadecheck validate: failure atlas");
    s += "<h1>Failure atlas</h1>\n<p>Each regime drives a method into the place where theory says "
         "it "
         "fails, and checks that the failure is the expected one (and never a crash or a NaN). "
         "<a href=\"index.html\">back to the report</a></p>\n";
    for (const ItemRecord& regime : results.atlas) {
        const Json& a = regime.document;
        s += fmt::format(
            "<section id=\"{}\"><h2>{} {}</h2>\n<p>{}</p>\n<p><b>Expected:</b> {}<br>"
            "<b>Measured:</b> {}</p>\n",
            anchor_id("atlas-", regime.name), html_escape(a.value("title", regime.name)),
            verdict_span(regime.verdict), html_escape(a.value("why", "")),
            html_escape(a.value("expected", "")), html_escape(regime.reason));
        for (const Json& img : a.value("images", Json::array()))
            s += fmt::format(
                "<figure style=\"display:inline-block\"><img class=\"r\" src=\"{}\" alt=\"{}\">"
                "<figcaption>{}</figcaption></figure>\n",
                url(img.value("file", "")), html_escape(img.value("label", "")),
                html_escape(img.value("label", "")));
        s += "</section>\n";
    }
    write_text_atomically(out / "atlas.html", s + tail());
}

}  // namespace

void write_html_pages(const Results& results, const fs::path& out) {
    write_index(results, out);
    // A run without regimes writes no atlas page, and leaves no earlier one behind.
    if (results.atlas.empty())
        fs::remove(out / "atlas.html");
    else
        write_atlas_page(results, out);
}

}  // namespace shadecheck::validate
