// junit.xml from the results' records: one <testsuite> per scene (and for the
// charts and the atlas), one <testcase> per comparison.
#include <fmt/format.h>

#include "util/atomic_write.h"
#include "util/escape.h"
#include "validate/records.h"
#include "validate/report_writers.h"

namespace shadecheck::validate {

namespace {

/// One <testcase>: its verdict, why, and its time (0 when it has none).
struct Case {
    std::string name;
    Verdict verdict;
    std::string reason;
    double seconds = 0;
};

}  // namespace

/// JUnit: one <testsuite> per scene (and for the chart and the atlas), one
/// <testcase> per comparison; SKIPPED is <skipped message>, FAILURE a
/// <failure>, ERROR an <error>; informational comparisons are passing cases.
std::string junit_document(const Results& results) {
    std::string body;
    std::size_t tests = 0, failures = 0, errors = 0, skipped = 0;
    auto suite = [&](const std::string& name, const std::vector<Case>& cases) {
        std::size_t f = 0, e = 0, sk = 0;
        std::string cs;
        for (const Case& c : cases) {
            const std::string& why = c.reason;
            cs += fmt::format("    <testcase classname=\"{}\" name=\"{}\" time=\"{:.3f}\">",
                              xml_escape(name), xml_escape(c.name), c.seconds);
            if (c.verdict == Verdict::failure)
                ++f, cs += fmt::format("<failure message=\"{}\"/>", xml_escape(why));
            else if (c.verdict == Verdict::error)
                ++e, cs += fmt::format("<error message=\"{}\"/>", xml_escape(why));
            else if (c.verdict == Verdict::skipped)
                ++sk, cs += fmt::format("<skipped message=\"{}\"/>", xml_escape(why));
            else if (!why.empty())
                cs += fmt::format("<system-out>{}: {}</system-out>",
                                  xml_escape(to_string(c.verdict)), xml_escape(why));
            cs += "</testcase>\n";
        }
        body += fmt::format(
            "  <testsuite name=\"{}\" tests=\"{}\" failures=\"{}\" errors=\"{}\" "
            "skipped=\"{}\">\n{}  </testsuite>\n",
            xml_escape(name), cases.size(), f, e, sk, cs);
        tests += cases.size(), failures += f, errors += e, skipped += sk;
    };
    for (const ItemRecord& scene : results.scenes) {
        std::vector<Case> cases;
        for (const ComparisonRecord& c : scene.comparisons)
            cases.push_back({c.id, c.verdict, c.reason, 0.0});
        if (cases.empty()) cases.push_back({"load", scene.verdict, scene.reason, 0.0});
        suite("scene." + scene.name, cases);
    }
    for (const auto& [part, items] :
         {std::pair{"charts", &results.charts}, std::pair{"atlas", &results.atlas}}) {
        std::vector<Case> cases;
        for (const ItemRecord& item : *items)
            cases.push_back(
                {item.name, item.verdict, item.reason, item.document.value("seconds", 0.0)});
        if (!cases.empty()) suite(part, cases);
    }
    return fmt::format(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"shadecheck validate\" "
        "tests=\"{}\" failures=\"{}\" errors=\"{}\" skipped=\"{}\">\n{}</testsuites>\n",
        tests, failures, errors, skipped, body);
}

void write_junit(const Results& results, const std::filesystem::path& file) {
    write_text_atomically(file, junit_document(results));
}

}  // namespace shadecheck::validate
