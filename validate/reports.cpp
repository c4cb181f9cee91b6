// Every report of a run, from its results, each by its own writer.
#include "util/atomic_write.h"
#include "validate/coverage.h"
#include "validate/report_writers.h"

namespace shadecheck::validate {

namespace fs = std::filesystem;

void write_summary(const Results& results, const fs::path& out) {
    write_text_atomically(out / "summary.txt", summary_table(results));
}

void write_reports(const Results& records, const fs::path& out, const fs::path& junit) {
    fs::create_directories(out);
    const Json results = to_json(records);
    write_charts(results, out);
    write_results_json(results, out);
    write_junit(records, junit.empty() ? out / "junit.xml" : junit);
    write_summary(records, out);
    write_coverage(records, out);
    write_html_pages(records, out);
}

void write_reports(const Json& results, const fs::path& out, const fs::path& junit) {
    write_reports(results_from_json(results), out, junit);
}

}  // namespace shadecheck::validate
