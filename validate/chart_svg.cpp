// The speed-against-accuracy chart drawn from a study's record (chart.cpp
// runs the study): a log–log SVG of RMSE against render time with the Pareto
// front, and the CSV of its points beside it.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "util/atomic_write.h"
#include "util/escape.h"
#include "validate/report_writers.h"

namespace shadecheck::validate {

namespace fs = std::filesystem;

namespace {

std::string csv(const Json& study) {
    std::string s =
        "study,renderer,method,shading,level,triangles,seconds,error_rmse,error_max,pareto\n";
    for (const Json& p : study.value("points", Json::array()))
        s += fmt::format("{},{},{},{},{},{},{:.6g},{:.6g},{:.6g},{}\n", study.value("name", ""),
                         p.value("renderer", ""), p.value("method", ""), p.value("shading", ""),
                         p.value("level", 0), p.value("triangles", 0), p.value("seconds", 0.0),
                         p.value("error_rmse", 0.0), p.value("error_max", 0.0),
                         p.value("pareto", false) ? 1 : 0);
    return s;
}

std::string colour(const Json& p) {
    const std::string r = p.value("renderer", ""), sh = p.value("shading", "");
    if (r == "povray") return "#000000";
    if (r == "blender") return "#e07b00";
    if (r == "gl") return "#9467bd";
    return sh == "flat" ? "#1f77b4" : sh == "gouraud" ? "#2ca02c" : "#d62728";
}

std::string svg(const Json& study) {
    const double W = 720, H = 480, L = 80, R = 200, T = 40, B = 60;
    const Json pts = study.value("points", Json::array());
    double x0 = 1e300, x1 = 0, y0 = 1e300, y1 = 0;
    for (const Json& p : pts) {
        const double x = std::max(1e-6, p["seconds"].get<double>()),
                     y = std::max(1e-8, p["error_rmse"].get<double>());
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
    if (pts.empty()) x0 = 1e-3, x1 = 1, y0 = 1e-4, y1 = 1;
    const double lx0 = std::floor(std::log10(x0)),
                 lx1 = std::max(lx0 + 1, std::ceil(std::log10(x1)));
    const double ly0 = std::floor(std::log10(y0)),
                 ly1 = std::max(ly0 + 1, std::ceil(std::log10(y1)));
    auto X = [&](double x) {
        return L + (std::log10(std::max(1e-6, x)) - lx0) / (lx1 - lx0) * (W - L - R);
    };
    auto Y = [&](double y) {
        return H - B - (std::log10(std::max(1e-8, y)) - ly0) / (ly1 - ly0) * (H - T - B);
    };
    std::string s = fmt::format(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" "
        "viewBox=\"0 0 {} {}\" font-family=\"sans-serif\" font-size=\"11\">\n"
        "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
        W, H, W, H);
    s += fmt::format(
        "<text x=\"{}\" y=\"20\" font-size=\"14\">{}: RMSE against {} vs render time</text>\n", L,
        html_escape(study.value("name", "")), html_escape(study.value("answer", "")));
    for (double e = lx0; e <= lx1; ++e)
        s += fmt::format(
            "<line x1=\"{0:.1f}\" x2=\"{0:.1f}\" y1=\"{1}\" y2=\"{2}\" stroke=\"#ddd\"/>"
            "<text x=\"{0:.1f}\" y=\"{3}\" text-anchor=\"middle\">1e{4:g}</text>\n",
            X(std::pow(10, e)), T, H - B, H - B + 15, e);
    for (double e = ly0; e <= ly1; ++e)
        s += fmt::format(
            "<line x1=\"{0}\" x2=\"{1}\" y1=\"{2:.1f}\" y2=\"{2:.1f}\" stroke=\"#ddd\"/>"
            "<text x=\"{3}\" y=\"{2:.1f}\" text-anchor=\"end\" dy=\"4\">1e{4:g}</text>\n",
            L, W - R, Y(std::pow(10, e)), L - 6, e);
    s +=
        fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">render time [s] (log)</text>\n",
                    (L + W - R) / 2, H - 20);
    s += fmt::format(
        "<text transform=\"translate(20,{}) rotate(-90)\" text-anchor=\"middle\">RMSE "
        "(log)</text>\n",
        (T + H - B) / 2);
    // Pareto front: the non-dominated points joined in time order (a staircase).
    std::vector<std::pair<double, double>> front;
    for (const Json& p : pts)
        if (p.value("pareto", false))
            front.emplace_back(p["seconds"].get<double>(), p["error_rmse"].get<double>());
    std::sort(front.begin(), front.end());
    if (!front.empty()) {
        std::string d = fmt::format("M{:.1f},{:.1f}", X(front[0].first), Y(front[0].second));
        for (std::size_t k = 1; k < front.size(); ++k)
            d += fmt::format(" H{:.1f} V{:.1f}", X(front[k].first), Y(front[k].second));
        s += fmt::format(
            "<path d=\"{}\" fill=\"none\" stroke=\"#888\" stroke-dasharray=\"4 3\"/>\n", d);
    }
    for (const Json& p : pts) {
        const double x = X(p["seconds"].get<double>()), y = Y(p["error_rmse"].get<double>());
        const std::string col = colour(p), r = p.value("renderer", ""), m = p.value("method", "");
        const std::string stroke =
            p.value("pareto", false) ? " stroke=\"black\" stroke-width=\"2\"" : "";
        if (r != "native")
            s += fmt::format(
                "<path d=\"M{0:.1f},{1:.1f} l6,6 l-6,6 l-6,-6 z\" transform=\"translate(0,-6)\" "
                "fill=\"{2}\"{3}/>"
                "<text x=\"{4:.1f}\" y=\"{1:.1f}\" dy=\"4\">{5}</text>\n",
                x, y, col, stroke, x + 9,
                r == "povray"    ? std::string("POV-Ray")
                : r == "blender" ? std::string("Blender")
                : r == "gl"      ? fmt::format("GL {}", p.value("level", 0))
                                 : r);
        else if (m == "raster")
            s += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"4\" fill=\"{}\"{}/>\n", x, y,
                             col, stroke);
        else
            s += fmt::format(
                "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"8\" height=\"8\" fill=\"none\" "
                "stroke=\"{}\" stroke-width=\"{}\"/>\n",
                x - 4, y - 4, col, p.value("pareto", false) ? 3 : 1.5);
        if (r == "native")
            s += fmt::format(
                "<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"8\" fill=\"#555\">{}</text>\n", x + 5,
                y - 5, p.value("level", 0));
    }
    const double lx = W - R + 15;
    double ly = T + 10;
    auto legend = [&](const std::string& shape, const std::string& text) {
        s += shape + fmt::format("<text x=\"{}\" y=\"{}\" dy=\"4\">{}</text>\n", lx + 14, ly, text);
        ly += 18;
    };
    for (const auto& [sh, col] : std::vector<std::pair<std::string, std::string>>{
             {"flat", "#1f77b4"}, {"gouraud", "#2ca02c"}, {"phong", "#d62728"}})
        legend(fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"4\" fill=\"{}\"/>", lx, ly, col), sh);
    legend(fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"4\" fill=\"#999\"/>", lx, ly),
           "raster (circle)");
    legend(fmt::format("<rect x=\"{}\" y=\"{}\" width=\"8\" height=\"8\" fill=\"none\" "
                       "stroke=\"#999\" stroke-width=\"1.5\"/>",
                       lx - 4, ly - 4),
           "raytrace (square)");
    legend(fmt::format("<path d=\"M{},{} l6,6 l-6,6 l-6,-6 z\" fill=\"#000\"/>", lx, ly - 6),
           "POV-Ray");
    legend(fmt::format("<path d=\"M{},{} l6,6 l-6,6 l-6,-6 z\" fill=\"#e07b00\"/>", lx, ly - 6),
           "Blender");
    legend(fmt::format("<path d=\"M{},{} l6,6 l-6,6 l-6,-6 z\" fill=\"#9467bd\"/>", lx, ly - 6),
           "GL Gouraud (level)");
    legend(fmt::format("<line x1=\"{}\" x2=\"{}\" y1=\"{}\" y2=\"{}\" stroke=\"#888\" "
                       "stroke-dasharray=\"4 3\"/>",
                       lx - 6, lx + 6, ly, ly),
           "Pareto front");
    legend("", "bold outline: on the front");
    legend("", "numbers: " + html_escape(study.value("name", "") == "teapot"
                                             ? std::string("subdivisions")
                                             : std::string("segments")));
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
