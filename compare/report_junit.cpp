#include <fmt/format.h>

#include "compare/png_writer.h"
#include "compare/reports.h"
#include "util/atomic_write.h"

namespace shadecheck::compare {

JunitCase junit_case(const CompareResult& r, const std::string& classname,
                     const std::string& name) {
    JunitCase c{
        classname,      name, r.seconds, JunitCase::Status::pass, to_string(r.evaluation.verdict),
        text_summary(r)};
    if (r.evaluation.verdict == Verdict::warn) c.status = JunitCase::Status::warn;
    if (r.evaluation.verdict == Verdict::fail) c.status = JunitCase::Status::fail;
    for (const auto& check : r.evaluation.checks)
        if (check.outcome == r.evaluation.verdict && check.outcome != Verdict::pass) {
            c.message = check.message;
            break;
        }
    return c;
}

JunitCase junit_error_case(const std::string& classname, const std::string& name,
                           const std::string& message) {
    return {classname, name, 0.0, JunitCase::Status::error, message, message};
}

std::string junit_xml(const std::string& suite, const std::vector<JunitCase>& cases) {
    std::size_t failures = 0, errors = 0;
    double seconds = 0;
    for (const auto& c : cases) {
        failures += c.status == JunitCase::Status::fail;
        errors += c.status == JunitCase::Status::error;
        seconds += c.seconds;
    }
    std::string body;
    for (const auto& c : cases) {
        body += fmt::format("    <testcase classname=\"{}\" name=\"{}\" time=\"{:.3f}\">\n",
                            xml_escape(c.classname), xml_escape(c.name), c.seconds);
        if (c.status == JunitCase::Status::fail)
            body += fmt::format("      <failure message=\"{}\" type=\"FAILURE\"/>\n",
                                xml_escape(c.message));
        if (c.status == JunitCase::Status::error)
            body += fmt::format("      <error message=\"{}\" type=\"error\"/>\n",
                                xml_escape(c.message));
        const std::string prefix =
            c.status == JunitCase::Status::warn ? "WARNING: " + c.message + "\n" : "";
        body += fmt::format("      <system-out>{}</system-out>\n", xml_escape(prefix + c.details));
        body += "    </testcase>\n";
    }
    return fmt::format(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
        "<testsuites tests=\"{0}\" failures=\"{1}\" errors=\"{2}\" time=\"{3:.3f}\">\n"
        "  <testsuite name=\"{4}\" tests=\"{0}\" failures=\"{1}\" errors=\"{2}\" skipped=\"0\" "
        "time=\"{3:.3f}\">\n{5}  </testsuite>\n</testsuites>\n",
        cases.size(), failures, errors, seconds, xml_escape(suite), body);
}

void write_junit(const std::filesystem::path& file, const std::string& suite,
                 const std::vector<JunitCase>& cases) {
    write_text_atomically(file, junit_xml(suite, cases));
}

}  // namespace shadecheck::compare
