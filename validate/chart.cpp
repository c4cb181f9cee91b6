// Speed against accuracy (DESIGN.md principle 3): for the tessellated sphere
// and the teapot, the error against the analytic (sphere) or finest (teapot)
// answer against render time, for flat / Gouraud / Phong × tessellation
// levels × raster / raytrace, with POV-Ray and Blender as points, and the
// Pareto front marked. SVG (log–log) in the report, CSV beside it.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "util/atomic_write.h"
#include "compare/png_writer.h"
#include "scene/loader.h"
#include "scene/teapot.h"
#include "scene/tessellate.h"
#include "validate/context.h"

namespace shadecheck::validate {

namespace fs = std::filesystem;

namespace {

struct Study {
    std::string scene_file;  ///< the built-in scene it starts from
    std::vector<int> levels;
    std::string level_name, answer;
};

Study study(const std::string& name) {
    if (name == "tessellated-sphere")
        return {"tessellated-sphere-phong.json", {6, 12, 24, 48, 96}, "segments",
                "the analytic sphere, ray traced (exact per pixel)"};
    return {"teapot-phong.json", {2, 4, 8, 16, 32}, "subdivisions", "the teapot at 64 subdivisions, ray traced, Phong"};
}

/// The scene with its mesh at a tessellation level (0: the answer).
scene::Scene at_level(const scene::Scene& base, const std::string& name, int level) {
    scene::Scene s = base;
    scene::Object& o = s.objects.at(0);
    if (name == "tessellated-sphere") {
        auto ts = std::get<scene::TessellatedSphere>(o.shape);
        if (level == 0) {
            o.shape = scene::Sphere{ts.center, ts.radius};
            o.mesh = {};
        } else {
            ts.segments = level, ts.rings = std::max(2, level / 2);
            o.shape = ts;
            o.mesh = scene::uv_sphere_mesh(ts);
        }
    } else {
        const int n = level == 0 ? 64 : level;
        o.shape = scene::Teapot{n};
        o.mesh = scene::teapot_mesh(n);
    }
    return s;
}

double rmse(std::span<const float> a, std::span<const float> b) {
    double sum = 0;
    for (std::size_t k = 0; k < a.size(); ++k) sum += double(a[k] - b[k]) * double(a[k] - b[k]);
    return std::sqrt(sum / double(std::max<std::size_t>(1, a.size())));
}

double max_abs(std::span<const float> a, std::span<const float> b) {
    double m = 0;
    for (std::size_t k = 0; k < a.size(); ++k) m = std::max(m, std::abs(double(a[k]) - double(b[k])));
    return m;
}

/// Best of a few runs: render times of small images are noisy.
renderer::Render timed(const scene::Scene& s, const renderer::RenderOptions& o) {
    renderer::Render best = renderer::render(s, o);
    for (int k = 0; k < 2 && best.seconds < 0.2; ++k) {
        renderer::Render r = renderer::render(s, o);
        if (r.seconds < best.seconds) best = std::move(r);
    }
    return best;
}

void mark_pareto(Json& points) {
    for (Json& p : points) {
        bool dominated = false;
        for (const Json& q : points)
            if (&q != &p && q["seconds"].get<double>() <= p["seconds"].get<double>() &&
                q["error_rmse"].get<double>() <= p["error_rmse"].get<double>() &&
                (q["seconds"].get<double>() < p["seconds"].get<double>() ||
                 q["error_rmse"].get<double>() < p["error_rmse"].get<double>()))
                dominated = true;
        p["pareto"] = !dominated;
    }
}

}  // namespace

Json run_chart(Context& c, const std::string& name) {
    const Study st = study(name);
    scene::Scene base = scene::load_scene(c.options.scenes_dir / st.scene_file);
    shrink(base, c.options.max_height);
    Json rec = {{"name", name}, {"answer", st.answer}, {"base_scene", base.name},
                {"width", base.image.width}, {"height", base.image.height}};
    renderer::RenderOptions ro;
    ro.method = scene::Method::raytrace;
    const renderer::Render answer = renderer::render(at_level(base, name, 0), ro);
    Json points = Json::array();
    bool finite = true;
    std::map<std::string, std::vector<double>> phong_errors;
    for (const std::string method : {"raster", "raytrace"})
        for (const scene::Shading shading : {scene::Shading::flat, scene::Shading::gouraud, scene::Shading::phong})
            for (int level : st.levels) {
                c.progress(fmt::format("chart {}: {} {} {}", name, method, scene::to_string(shading), level));
                scene::Scene s = at_level(base, name, level);
                s.objects[0].shading = shading;
                ro.method = *scene::method_from_string(method);
                const renderer::Render r = timed(s, ro);
                const double e = rmse(r.rgb, answer.rgb);
                finite &= std::isfinite(e);
                if (shading == scene::Shading::phong) phong_errors[method].push_back(e);
                points.push_back({{"renderer", "native"}, {"method", method},
                                  {"shading", scene::to_string(shading)}, {"level", level},
                                  {"triangles", s.objects[0].mesh.triangle_count()},
                                  {"seconds", r.seconds}, {"error_rmse", e},
                                  {"error_max", max_abs(r.rgb, answer.rgb)}});
            }
    // The references render the built-in scene itself (its own tessellation; cached with the suite).
    for (ReferenceState& ref : c.references) {
        ReferenceOutcome o = reference_render(c, ref, base);
        if (!o.render) {
            points.push_back({{"renderer", ref.ref->name()}, {"status", o.status}, {"reason", o.reason}});
            continue;
        }
        const auto& img = o.render->image.rgb;
        if (img.size() != answer.rgb.size()) continue;
        points.push_back({{"renderer", ref.ref->name()}, {"method", "reference"}, {"shading", "phong"},
                          {"level", base.objects[0].mesh.triangle_count()}, {"triangles", base.objects[0].mesh.triangle_count()},
                          {"seconds", o.render->render_seconds > 0 ? o.render->render_seconds : o.render->seconds},
                          {"process_seconds", o.render->seconds},
                          {"error_rmse", rmse(img, answer.rgb)}, {"error_max", max_abs(img, answer.rgb)}});
    }
    Json measured = Json::array();
    for (const Json& p : points)
        if (p.contains("seconds")) measured.push_back(p);
    mark_pareto(measured);
    rec["points"] = measured;
    rec["reference_status"] = Json::array();
    for (const Json& p : points)
        if (!p.contains("seconds")) rec["reference_status"].push_back(p);
    // Expectation (theory): Phong's error falls as the tessellation is refined, for both methods.
    bool converges = finite;
    std::string why;
    for (const auto& [method, errs] : phong_errors) {
        converges &= errs.back() < errs.front();
        why += fmt::format("{} phong: {:.3g} at {} {} -> {:.3g} at {}; ", method, errs.front(), st.levels.front(),
                           st.level_name, errs.back(), st.levels.back());
    }
    rec["verdict"] = converges ? "PASS" : "FAILURE";
    rec["reason"] = why + (converges ? "error falls with tessellation as expected" : "error does not fall with tessellation");
    rec["svg"] = "chart-" + name + ".svg";
    rec["csv"] = "chart-" + name + ".csv";
    return rec;
}

namespace {

std::string csv(const Json& study) {
    std::string s = "study,renderer,method,shading,level,triangles,seconds,error_rmse,error_max,pareto\n";
    for (const Json& p : study.value("points", Json::array()))
        s += fmt::format("{},{},{},{},{},{},{:.6g},{:.6g},{:.6g},{}\n", study.value("name", ""),
                         p.value("renderer", ""), p.value("method", ""), p.value("shading", ""),
                         p.value("level", 0), p.value("triangles", 0), p.value("seconds", 0.0),
                         p.value("error_rmse", 0.0), p.value("error_max", 0.0), p.value("pareto", false) ? 1 : 0);
    return s;
}

std::string colour(const Json& p) {
    const std::string r = p.value("renderer", ""), sh = p.value("shading", "");
    if (r == "povray") return "#000000";
    if (r == "blender") return "#e07b00";
    return sh == "flat" ? "#1f77b4" : sh == "gouraud" ? "#2ca02c" : "#d62728";
}

std::string svg(const Json& study) {
    const double W = 720, H = 480, L = 80, R = 200, T = 40, B = 60;
    const Json pts = study.value("points", Json::array());
    double x0 = 1e300, x1 = 0, y0 = 1e300, y1 = 0;
    for (const Json& p : pts) {
        const double x = std::max(1e-6, p["seconds"].get<double>()), y = std::max(1e-8, p["error_rmse"].get<double>());
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
    if (pts.empty()) x0 = 1e-3, x1 = 1, y0 = 1e-4, y1 = 1;
    const double lx0 = std::floor(std::log10(x0)), lx1 = std::max(lx0 + 1, std::ceil(std::log10(x1)));
    const double ly0 = std::floor(std::log10(y0)), ly1 = std::max(ly0 + 1, std::ceil(std::log10(y1)));
    auto X = [&](double x) { return L + (std::log10(std::max(1e-6, x)) - lx0) / (lx1 - lx0) * (W - L - R); };
    auto Y = [&](double y) { return H - B - (std::log10(std::max(1e-8, y)) - ly0) / (ly1 - ly0) * (H - T - B); };
    std::string s = fmt::format("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" "
                                "viewBox=\"0 0 {} {}\" font-family=\"sans-serif\" font-size=\"11\">\n"
                                "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n", W, H, W, H);
    s += fmt::format("<text x=\"{}\" y=\"20\" font-size=\"14\">{}: RMSE against {} vs render time</text>\n", L,
                     html_escape(study.value("name", "")), html_escape(study.value("answer", "")));
    for (double e = lx0; e <= lx1; ++e)
        s += fmt::format("<line x1=\"{0:.1f}\" x2=\"{0:.1f}\" y1=\"{1}\" y2=\"{2}\" stroke=\"#ddd\"/>"
                         "<text x=\"{0:.1f}\" y=\"{3}\" text-anchor=\"middle\">1e{4:g}</text>\n",
                         X(std::pow(10, e)), T, H - B, H - B + 15, e);
    for (double e = ly0; e <= ly1; ++e)
        s += fmt::format("<line x1=\"{0}\" x2=\"{1}\" y1=\"{2:.1f}\" y2=\"{2:.1f}\" stroke=\"#ddd\"/>"
                         "<text x=\"{3}\" y=\"{2:.1f}\" text-anchor=\"end\" dy=\"4\">1e{4:g}</text>\n",
                         L, W - R, Y(std::pow(10, e)), L - 6, e);
    s += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">render time [s] (log)</text>\n", (L + W - R) / 2, H - 20);
    s += fmt::format("<text transform=\"translate(20,{}) rotate(-90)\" text-anchor=\"middle\">RMSE (log)</text>\n", (T + H - B) / 2);
    // Pareto front: the non-dominated points joined in time order (a staircase).
    std::vector<std::pair<double, double>> front;
    for (const Json& p : pts)
        if (p.value("pareto", false)) front.emplace_back(p["seconds"].get<double>(), p["error_rmse"].get<double>());
    std::sort(front.begin(), front.end());
    if (!front.empty()) {
        std::string d = fmt::format("M{:.1f},{:.1f}", X(front[0].first), Y(front[0].second));
        for (std::size_t k = 1; k < front.size(); ++k)
            d += fmt::format(" H{:.1f} V{:.1f}", X(front[k].first), Y(front[k].second));
        s += fmt::format("<path d=\"{}\" fill=\"none\" stroke=\"#888\" stroke-dasharray=\"4 3\"/>\n", d);
    }
    for (const Json& p : pts) {
        const double x = X(p["seconds"].get<double>()), y = Y(p["error_rmse"].get<double>());
        const std::string col = colour(p), r = p.value("renderer", ""), m = p.value("method", "");
        const std::string stroke = p.value("pareto", false) ? " stroke=\"black\" stroke-width=\"2\"" : "";
        if (r != "native")
            s += fmt::format("<path d=\"M{0:.1f},{1:.1f} l6,6 l-6,6 l-6,-6 z\" transform=\"translate(0,-6)\" fill=\"{2}\"{3}/>"
                             "<text x=\"{4:.1f}\" y=\"{1:.1f}\" dy=\"4\">{5}</text>\n",
                             x, y, col, stroke, x + 9, r == "povray" ? "POV-Ray" : "Blender");
        else if (m == "raster")
            s += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"4\" fill=\"{}\"{}/>\n", x, y, col, stroke);
        else
            s += fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"8\" height=\"8\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\"/>\n",
                             x - 4, y - 4, col, p.value("pareto", false) ? 3 : 1.5);
        if (r == "native")
            s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"8\" fill=\"#555\">{}</text>\n", x + 5, y - 5,
                             p.value("level", 0));
    }
    const double lx = W - R + 15;
    double ly = T + 10;
    auto legend = [&](const std::string& shape, const std::string& text) {
        s += shape + fmt::format("<text x=\"{}\" y=\"{}\" dy=\"4\">{}</text>\n", lx + 14, ly, text);
        ly += 18;
    };
    for (const auto& [sh, col] : std::vector<std::pair<std::string, std::string>>{{"flat", "#1f77b4"}, {"gouraud", "#2ca02c"}, {"phong", "#d62728"}})
        legend(fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"4\" fill=\"{}\"/>", lx, ly, col), sh);
    legend(fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"4\" fill=\"#999\"/>", lx, ly), "raster (circle)");
    legend(fmt::format("<rect x=\"{}\" y=\"{}\" width=\"8\" height=\"8\" fill=\"none\" stroke=\"#999\" stroke-width=\"1.5\"/>", lx - 4, ly - 4), "raytrace (square)");
    legend(fmt::format("<path d=\"M{},{} l6,6 l-6,6 l-6,-6 z\" fill=\"#000\"/>", lx, ly - 6), "POV-Ray");
    legend(fmt::format("<path d=\"M{},{} l6,6 l-6,6 l-6,-6 z\" fill=\"#e07b00\"/>", lx, ly - 6), "Blender");
    legend(fmt::format("<line x1=\"{}\" x2=\"{}\" y1=\"{}\" y2=\"{}\" stroke=\"#888\" stroke-dasharray=\"4 3\"/>", lx - 6, lx + 6, ly, ly), "Pareto front");
    legend("", "bold outline: on the front");
    legend("", "numbers: " + html_escape(study.value("name", "") == "teapot" ? std::string("subdivisions") : std::string("segments")));
    return s + "</svg>\n";
}

}  // namespace

void write_charts(const Json& results, const fs::path& out) {
    for (const Json& study : results.value("charts", Json::array())) {
        if (!study.contains("svg")) continue;
        write_text_atomically(out / study["svg"].get<std::string>(), svg(study));
        write_text_atomically(out / study["csv"].get<std::string>(), csv(study));
    }
}

}  // namespace shadecheck::validate
