// junit.xml from the results' records: one <testsuite> per scene (and for the
// charts and the atlas), one <testcase> per gated comparison.
#include <fmt/format.h>

#include "util/atomic_write.h"
#include "util/escape.h"
#include "validate/records.h"
#include "validate/report_writers.h"

namespace shadecheck::validate {

namespace {

/// One <testcase>: its verdict, why, its time and the text of a failure.
struct Case {
    std::string name;
    Verdict verdict;
    std::string reason;
    double seconds = 0;
    std::string details;
};

std::string number(const Json& v) {
    if (v.is_number()) return fmt::format("{:.4g}", v.get<double>());
    if (v.is_string()) return v.get<std::string>();
    return "-";
}

/// The value at "a.b" in compare's mask `mask` of the comparison's metrics, or "-".
std::string mask_metric(const ComparisonRecord& c, const std::string& mask, const std::string& key,
                        const std::string& sub = "") {
    if (!c.metrics.is_object() || !c.metrics.contains("masks")) return "-";
    for (const Json& m : c.metrics["masks"]) {
        if (m.value("name", "") != mask || !m.contains(key)) continue;
        const Json& v = m[key];
        if (sub.empty()) return number(v);
        return v.is_object() && v.contains(sub) ? number(v[sub]) : "-";
    }
    return "-";
}

/// What a failure's reader needs without opening the report: the regions'
/// gates and measurements, compare's metrics, and where the maps are.
std::string failure_details(const ComparisonRecord& c) {
    std::string s = c.reason + "\n";
    if (c.gates.is_object()) {
        for (const Json& g : c.gates["regions"])
            s += fmt::format(
                "region {}: gate {} abs / {} rel; {} of {} pixels over; band {} of {} over; max "
                "|B-A| {}\n",
                g.value("name", ""), number(g["abs"]), number(g["rel"]), g.value("over", 0),
                g.value("pixels", 0), g.value("band_over", 0), g.value("band_pixels", 0),
                number(g["max_abs"]));
        const Json& band = c.gates["band"];
        s += fmt::format("edge band: {} of {} pixels over (cap {}%)\n", band.value("over", 0),
                         band.value("pixels", 0), number(band["cap_percent"]));
    }
    if (c.metrics.is_object())
        s += fmt::format(
            "metrics: interior max |B-A| {}, all max |B-A| {}, RMSE {}, PSNR {} dB, SSIM {}, FLIP "
            "mean {}\n",
            mask_metric(c, "interior", "max_abs", "error"),
            mask_metric(c, "all", "max_abs", "error"), mask_metric(c, "all", "rmse"),
            mask_metric(c, "all", "psnr_db"), mask_metric(c, "all", "ssim"),
            mask_metric(c, "all", "flip", "mean"));
    if (c.maps) {
        s += "maps (relative to the report folder): gate " + c.maps->gate.value_or("-") +
             ", |B-A| " + c.maps->abs + ", B-A " + c.maps->signed_map;
        if (c.maps->flip) s += ", FLIP " + *c.maps->flip;
        if (c.maps->viewer) s += "\nviewer: " + *c.maps->viewer;
        if (c.maps->a_exr && c.maps->b_exr)
            s += "\nimages: " + *c.maps->a_exr + " " + *c.maps->b_exr;
        s += "\n";
    }
    return s;
}

/// The seconds a comparison's case stands for: the render it checks (B) and
/// the comparison itself.
double case_seconds(const ItemRecord& scene, const ComparisonRecord& c) {
    double t = c.metrics.is_object() ? c.metrics.value("seconds", 0.0) : 0.0;
    for (const RenderRecord& r : scene.renders)
        if (r.id == c.b && r.seconds) t += *r.seconds;
    return t;
}

struct Suite {
    std::string name;
    std::vector<Case> cases;
    std::vector<std::pair<std::string, std::string>> properties;
};

std::vector<Suite> suites(const Results& results) {
    std::vector<Suite> out;
    for (const ItemRecord& scene : results.scenes) {
        Suite s{"scene." + scene.name, {}, {}};
        for (const RenderRecord& r : scene.renders)
            if (r.seconds)
                s.properties.emplace_back(r.id + ".seconds", fmt::format("{:.3f}", *r.seconds));
        for (const ComparisonRecord& c : scene.comparisons) {
            // Informational comparisons gate nothing: a property, never a passing case.
            if (c.verdict == Verdict::info) {
                s.properties.emplace_back(c.id, "INFO: " + c.reason);
                continue;
            }
            s.cases.push_back({c.id, c.verdict, c.reason, case_seconds(scene, c),
                               is_problem(c.verdict) ? failure_details(c) : ""});
        }
        if (scene.comparisons.empty())
            s.cases.push_back({"load", scene.verdict, scene.reason, 0.0, scene.reason});
        out.push_back(std::move(s));
    }
    for (const auto& [part, items] :
         {std::pair{"charts", &results.charts}, std::pair{"atlas", &results.atlas}}) {
        Suite s{part, {}, {}};
        for (const ItemRecord& item : *items)
            s.cases.push_back({item.name, item.verdict, item.reason,
                               item.document.value("seconds", 0.0), item.reason});
        if (!s.cases.empty()) out.push_back(std::move(s));
    }
    return out;
}

}  // namespace

CaseCounts case_counts(const Results& results) {
    CaseCounts n;
    for (const Suite& s : suites(results))
        for (const Case& c : s.cases) {
            ++n.tests;
            n.failures += c.verdict == Verdict::failure, n.errors += c.verdict == Verdict::error;
            n.skipped += c.verdict == Verdict::skipped;
        }
    return n;
}

/// JUnit: SKIPPED is <skipped message>, FAILURE a <failure> and ERROR an <error>,
/// each with the reason as message and the details as text; WARNING passes with
/// its reason in <system-out>.
std::string junit_document(const Results& results) {
    std::string body;
    double total_time = 0;
    for (const Suite& suite : suites(results)) {
        std::size_t f = 0, e = 0, sk = 0;
        double time = 0;
        std::string cs;
        for (const Case& c : suite.cases) {
            const std::string why = xml_escape(c.reason);
            cs += fmt::format("    <testcase classname=\"{}\" name=\"{}\" time=\"{:.3f}\">",
                              xml_escape(suite.name), xml_escape(c.name), c.seconds);
            if (c.verdict == Verdict::failure)
                ++f, cs += fmt::format("<failure message=\"{}\" type=\"FAILURE\">{}</failure>", why,
                                       xml_escape(c.details));
            else if (c.verdict == Verdict::error)
                ++e, cs += fmt::format("<error message=\"{}\" type=\"ERROR\">{}</error>", why,
                                       xml_escape(c.details));
            else if (c.verdict == Verdict::skipped)
                ++sk, cs += fmt::format("<skipped message=\"{}\"/>", why);
            else if (!c.reason.empty())
                cs += fmt::format("<system-out>{}: {}</system-out>",
                                  xml_escape(to_string(c.verdict)), why);
            cs += "</testcase>\n";
            time += c.seconds;
        }
        std::string props;
        for (const auto& [name, value] : suite.properties)
            props += fmt::format("      <property name=\"{}\" value=\"{}\"/>\n", xml_escape(name),
                                 xml_escape(value));
        if (!props.empty()) props = "    <properties>\n" + props + "    </properties>\n";
        body += fmt::format(
            "  <testsuite name=\"{}\" tests=\"{}\" failures=\"{}\" errors=\"{}\" "
            "skipped=\"{}\" time=\"{:.3f}\">\n{}{}  </testsuite>\n",
            xml_escape(suite.name), suite.cases.size(), f, e, sk, time, props, cs);
        total_time += time;
    }
    const CaseCounts n = case_counts(results);
    return fmt::format(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"shadecheck validate\" "
        "tests=\"{}\" failures=\"{}\" errors=\"{}\" skipped=\"{}\" time=\"{:.3f}\">\n{}"
        "</testsuites>\n",
        n.tests, n.failures, n.errors, n.skipped, total_time, body);
}

void write_junit(const Results& results, const std::filesystem::path& file) {
    write_text_atomically(file, junit_document(results));
}

}  // namespace shadecheck::validate
