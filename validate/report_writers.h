#pragma once
/// The writers of a validate run's reports, one per file, each from the
/// results alone (so that `shadecheck merge` writes the same reports as one
/// run): from the records (records.h), or from their document where the
/// writer reads parts that other modules own (the pages, the chart, the
/// coverage table). write_reports (validate.h) calls them in order.
#include <filesystem>
#include <string>

#include "validate/records.h"
#include "validate/validate.h"

namespace shadecheck::validate {

/// OUT/results.json: the document itself (docs/validate.md, "shadecheck-validate/1").
void write_results_json(const Json& results, const std::filesystem::path& out);

/// JUnit XML: one <testsuite> per scene (and for the charts and the atlas), one
/// <testcase> per gated comparison (its time: the render it checks plus the
/// comparison); SKIPPED is <skipped>, FAILURE <failure>, ERROR <error>, with the
/// metrics and the maps' paths as text; informational comparisons and the
/// render times are <properties>.
std::string junit_document(const Results& results);

/// The <testcase> counts of junit.xml, which the summary's last line repeats.
struct CaseCounts {
    std::size_t tests = 0, failures = 0, errors = 0, skipped = 0;
};
CaseCounts case_counts(const Results& results);

/// The summary's last line: the items' verdicts, junit.xml's counts, the time
/// and the run's verdict (what `validate -q` still prints).
std::string verdict_line(const Results& results);

/// The Markdown summary (`--summary-md`, e.g. for $GITHUB_STEP_SUMMARY): the
/// verdict, the counts, every comparison that did not pass with its full
/// reason, and the scenes' table.
std::string summary_markdown(const Results& results);
void write_junit(const Results& results, const std::filesystem::path& file);

/// OUT/summary.txt: summary_table (records.h).
void write_summary(const Results& results, const std::filesystem::path& out);

/// OUT/chart-STUDY.svg and OUT/chart-STUDY.csv for every chart study.
void write_charts(const Json& results, const std::filesystem::path& out);

/// OUT/index.html and OUT/atlas.html.
void write_html_pages(const Results& results, const std::filesystem::path& out);

}  // namespace shadecheck::validate
