// The one-screen summary table and JUnit XML, both from the results document.
#include <fmt/format.h>

#include <map>

#include "compare/png_writer.h"
#include "validate/context.h"

namespace shadecheck::validate {


namespace {

std::string short_verdict(const std::string& v) {
    if (v == "PASS") return "pass";
    if (v == "WARNING") return "warn";
    if (v == "FAILURE") return "FAIL";
    if (v == "ERROR") return "ERROR";
    if (v == "SKIPPED") return "skip";
    if (v == "INFO") return "info";
    return v.empty() ? "-" : v;
}

/// The verdict of a renderer on a scene: its comparison against native
/// raytrace (for native: the worst of its method comparisons and of the
/// closed-form Gouraud check). "pass*": passed, but a feature of the scene
/// was not checked by this renderer (Gouraud compared as Phong).
std::string renderer_cell(const Json& scene, const std::string& renderer) {
    std::string worst;
    bool partial = false;
    auto rank = [](const std::string& v) {
        return v == "ERROR"     ? 5
               : v == "FAILURE" ? 4
               : v == "WARNING" ? 2
               : v == "PASS"    ? 1
               : v == "SKIPPED" ? 3
                                : 0;
    };
    for (const Json& c : scene.value("comparisons", Json::array())) {
        const std::string id = c.value("id", "");
        const bool mine = renderer == "native"
                              ? id.rfind("native.raytrace--native", 0) == 0 ||
                                    id.rfind("native.raytrace--closed-form.", 0) == 0
                              : id == "native.raytrace--" + renderer;
        if (!mine) continue;
        const std::string v = c.value("verdict", "");
        if (rank(v) > rank(worst)) worst = v;
        partial |= !c.value("not_checked", Json::array()).empty();
    }
    const std::string cell = short_verdict(worst);
    return partial && (worst == "PASS" || worst == "WARNING") ? cell + "*" : cell;
}

}  // namespace

std::string summary_table(const Json& results) {
    std::vector<std::string> refs;
    std::string header_notes;
    for (const Json& r : results.value("renderers", Json::array())) {
        const std::string name = r.value("name", "");
        refs.push_back(name);
        if (r.value("status", "") != "available")
            header_notes += fmt::format(
                "{} {}: {}\n",
                r.value("status", "") == "missing" ? "MISSING (an ERROR: required)" : "SKIPPED",
                name, r.value("reason", ""));
    }
    std::string s = fmt::format("{:<34}", "scene");
    for (const auto& r : refs) s += fmt::format(" {:>8}", r);
    s += "  verdict\n";
    std::map<std::string, int> counts;
    bool starred = false;
    for (const Json& scene : results.value("scenes", Json::array())) {
        s += fmt::format("{:<34}", scene.value("name", "?").substr(0, 34));
        for (const auto& r : refs) {
            const std::string cell = renderer_cell(scene, r);
            starred |= cell.back() == '*';
            s += fmt::format(" {:>8}", cell);
        }
        const std::string v = scene.value("verdict", "");
        counts[v]++;
        s += "  " + short_verdict(v);
        if (v == "FAILURE" || v == "ERROR")
            for (const Json& c : scene.value("comparisons", Json::array()))
                if (c.value("verdict", "") == "FAILURE" || c.value("verdict", "") == "ERROR") {
                    s += fmt::format("  ({}: {})", c.value("id", ""),
                                     c.value("reason", "").substr(0, 60));
                    break;
                }
        s += "\n";
    }
    for (const char* part : {"charts", "atlas"})
        for (const Json& item : results.value(part, Json::array())) {
            const std::string v = item.value("verdict", "");
            counts[v]++;
            s += fmt::format("{:<34}",
                             fmt::format("{} {}", part == std::string("charts") ? "chart" : "atlas",
                                         item.value("name", "?"))
                                 .substr(0, 34));
            for (std::size_t k = 0; k < refs.size(); ++k) s += fmt::format(" {:>8}", "");
            s += "  " + short_verdict(v) + "\n";
        }
    s += header_notes;
    if (starred)
        s += "pass*: passed, but Gouraud was not checked by that renderer (it has none: compared "
             "as Phong;\n"
             "       the native column's closed-form Gouraud check covers it)\n";
    s += fmt::format("{} pass, {} fail, {} error, {} skipped", counts["PASS"] + counts["WARNING"],
                     counts["FAILURE"], counts["ERROR"], counts["SKIPPED"]);
    const Json run = results.value("run", Json::object());
    if (run.contains("seconds")) s += fmt::format(" in {:.1f} s", run["seconds"].get<double>());
    s += fmt::format(" -> {}\n", exit_code(results) == 0 ? "PASS" : "FAILURE");
    return s;
}

/// JUnit: one <testsuite> per scene (and for the chart and the atlas), one
/// <testcase> per comparison; SKIPPED is <skipped message>, FAILURE a
/// <failure>, ERROR an <error>; informational comparisons are passing cases.
std::string junit_document(const Json& results) {
    std::string body;
    std::size_t tests = 0, failures = 0, errors = 0, skipped = 0;
    auto suite = [&](const std::string& name,
                     const std::vector<std::pair<std::string, Json>>& cases) {
        std::size_t f = 0, e = 0, sk = 0;
        std::string cs;
        for (const auto& [cname, c] : cases) {
            const std::string v = c.value("verdict", "");
            const std::string why = c.value("reason", "");
            cs += fmt::format("    <testcase classname=\"{}\" name=\"{}\" time=\"{:.3f}\">",
                              xml_escape(name), xml_escape(cname), c.value("seconds", 0.0));
            if (v == "FAILURE")
                ++f, cs += fmt::format("<failure message=\"{}\"/>", xml_escape(why));
            else if (v == "ERROR")
                ++e, cs += fmt::format("<error message=\"{}\"/>", xml_escape(why));
            else if (v == "SKIPPED")
                ++sk, cs += fmt::format("<skipped message=\"{}\"/>", xml_escape(why));
            else if (!why.empty())
                cs +=
                    fmt::format("<system-out>{}: {}</system-out>", xml_escape(v), xml_escape(why));
            cs += "</testcase>\n";
        }
        body += fmt::format(
            "  <testsuite name=\"{}\" tests=\"{}\" failures=\"{}\" errors=\"{}\" "
            "skipped=\"{}\">\n{}  </testsuite>\n",
            xml_escape(name), cases.size(), f, e, sk, cs);
        tests += cases.size(), failures += f, errors += e, skipped += sk;
    };
    for (const Json& scene : results.value("scenes", Json::array())) {
        std::vector<std::pair<std::string, Json>> cases;
        for (const Json& c : scene.value("comparisons", Json::array()))
            cases.emplace_back(c.value("id", "?"), c);
        if (cases.empty()) cases.emplace_back("load", scene);
        suite("scene." + scene.value("name", "?"), cases);
    }
    for (const char* part : {"charts", "atlas"}) {
        std::vector<std::pair<std::string, Json>> cases;
        for (const Json& item : results.value(part, Json::array()))
            cases.emplace_back(item.value("name", "?"), item);
        if (!cases.empty()) suite(part, cases);
    }
    return fmt::format(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"shadecheck validate\" "
        "tests=\"{}\" failures=\"{}\" errors=\"{}\" skipped=\"{}\">\n{}</testsuites>\n",
        tests, failures, errors, skipped, body);
}

}  // namespace shadecheck::validate
