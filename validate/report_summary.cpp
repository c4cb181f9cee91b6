// The one-screen summary table (summary.txt and the terminal), from the
// results' records.
#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <set>

#include "validate/records.h"
#include "validate/report_writers.h"
#include "validate/run_context.h"

namespace shadecheck::validate {

namespace {

std::string short_verdict(Verdict v) {
    switch (v) {
        case Verdict::pass:
            return "pass";
        case Verdict::warning:
            return "warn";
        case Verdict::failure:
            return "FAIL";
        case Verdict::error:
            return "ERROR";
        case Verdict::skipped:
            return "skip";
        case Verdict::info:
            return "info";
    }
    return "-";
}

/// Worst first: ERROR, FAILURE, SKIPPED, WARNING, PASS, INFO.
int rank(Verdict v) {
    switch (v) {
        case Verdict::error:
            return 5;
        case Verdict::failure:
            return 4;
        case Verdict::skipped:
            return 3;
        case Verdict::warning:
            return 2;
        case Verdict::pass:
            return 1;
        case Verdict::info:
            return 0;
    }
    return 0;
}

/// The verdict of a renderer on a scene: its comparison against native
/// raytrace (for native: the worst of its method comparisons and of the
/// closed-form Gouraud check). "pass*": passed, but a feature of the scene
/// was not checked by this renderer (Gouraud compared as Phong, R·V through
/// the Blinn twin); those features are added to `unchecked`.
std::string renderer_cell(const ItemRecord& scene, const std::string& renderer,
                          std::set<std::string>& unchecked) {
    const auto mine = [&](const ComparisonRecord& c) {
        return renderer == "native" ? c.id.rfind("native.raytrace--native", 0) == 0 ||
                                          c.id.rfind("native.raytrace--closed-form.", 0) == 0
                                    : c.id == "native.raytrace--" + renderer ||
                                          c.id == "native.raytrace--" + renderer + ".objectId";
    };
    std::optional<Verdict> worst;
    bool partial = false;
    for (const ComparisonRecord& c : scene.comparisons) {
        if (!mine(c)) continue;
        if (!worst || rank(c.verdict) > rank(*worst)) worst = c.verdict;
        partial |= !c.not_checked.empty();
    }
    if (!worst) return "-";
    const std::string cell = short_verdict(*worst);
    if (!partial || (*worst != Verdict::pass && *worst != Verdict::warning)) return cell;
    for (const ComparisonRecord& c : scene.comparisons)
        if (mine(c)) unchecked.insert(c.not_checked.begin(), c.not_checked.end());
    return cell + "*";
}

/// The last line: the items' verdicts, then the comparisons' as junit.xml counts
/// them (the same numbers), the time and the run's verdict.
std::string verdict_line(const Results& results, std::map<Verdict, int>& counts) {
    const CaseCounts n = case_counts(results);
    return fmt::format(
        "{} pass, {} fail, {} error, {} skipped; junit: {} tests, {} failures, {} errors, {} "
        "skipped in {:.1f} s -> {}\n",
        counts[Verdict::pass] + counts[Verdict::warning], counts[Verdict::failure],
        counts[Verdict::error], counts[Verdict::skipped], n.tests, n.failures, n.errors, n.skipped,
        results.run.seconds, exit_code(results) == 0 ? "PASS" : "FAILURE");
}

}  // namespace

std::string summary_table(const Json& results) {
    return summary_table(results_from_json(results));
}

std::string summary_table(const Results& results) {
    std::vector<std::string> refs;
    std::string header_notes;
    for (const RendererRecord& r : results.renderers) {
        refs.push_back(r.name);
        if (r.status != RendererStatus::available)
            header_notes += fmt::format(
                "{} {}: {}\n",
                r.status == RendererStatus::missing ? "MISSING (an ERROR: required)" : "SKIPPED",
                r.name, r.reason.value_or(""));
    }
    std::string s = fmt::format("{:<34}", "scene");
    // A user's renderer may have a longer name than the built-in ones: its column widens.
    const auto width = [](const std::string& r) { return std::max<std::size_t>(8, r.size()); };
    for (const auto& r : refs) s += fmt::format(" {:>{}}", r, width(r));
    s += "  verdict\n";
    std::map<Verdict, int> counts;
    std::set<std::string> unchecked;  // the features behind the starred cells
    for (const ItemRecord& scene : results.scenes) {
        s += fmt::format("{:<34}", scene.name.substr(0, 34));
        for (const auto& r : refs) {
            s += fmt::format(" {:>{}}", renderer_cell(scene, r, unchecked), width(r));
        }
        counts[scene.verdict]++;
        s += "  " + short_verdict(scene.verdict);
        if (is_problem(scene.verdict))
            for (const ComparisonRecord& c : scene.comparisons)
                if (is_problem(c.verdict)) {
                    s += fmt::format("  ({}: {})", c.id, c.reason);
                    break;
                }
        s += "\n";
        // One line under the scene per diagnosed comparison (a failing subject renderer).
        for (const ComparisonRecord& c : scene.comparisons)
            if (c.diagnosis.is_object())
                s += fmt::format("    {}: {}\n", c.id, c.diagnosis.value("summary", ""));
    }
    for (const auto& [part, items] :
         {std::pair{"chart", &results.charts}, std::pair{"atlas", &results.atlas}})
        for (const ItemRecord& item : *items) {
            counts[item.verdict]++;
            s += fmt::format("{:<34}", fmt::format("{} {}", part, item.name).substr(0, 34));
            for (const auto& r : refs) s += fmt::format(" {:>{}}", "", width(r));
            s += "  " + short_verdict(item.verdict) + "\n";
        }
    s += header_notes;
    if (!unchecked.empty()) {
        s += "pass*: passed, but a feature of the scene was not checked by that renderer:\n";
        for (const std::string& f : unchecked)
            s += f == "shading.gouraud"
                     ? "       Gouraud (it has none: compared as Phong; the native column's "
                       "closed-form Gouraud check covers it)\n"
                 : f == "specular.phong"
                     ? "       Phong's R·V highlight (it has only Blinn's N·H: compared with "
                       "native's render of the scene's Blinn twin)\n"
                     : "       " + f + "\n";
    }
    std::string times;  // the one line on time per renderer (RendererRecord::seconds)
    for (const RendererRecord& r : results.renderers)
        if (r.seconds)
            times += fmt::format("{}{} {:.1f} s{}", times.empty() ? "time per renderer: " : ", ",
                                 r.label.value_or(r.name), *r.seconds,
                                 r.processes ? fmt::format(" ({} processes)", *r.processes) : "");
    if (!times.empty()) s += times + "\n";
    if (results.run.reused && *results.run.reused > 0) {
        std::size_t items = 0;
        for (const auto* list : {&results.scenes, &results.charts, &results.atlas})
            items += list->size();
        s += fmt::format(
            "reused {} of {} items: their inputs, options and executable are byte for byte those "
            "of a stored run (--no-reuse runs them again)\n",
            *results.run.reused, items);
    }
    return s + verdict_line(results, counts);
}

std::string verdict_line(const Results& results) {
    std::map<Verdict, int> counts;
    for (const auto* items : {&results.scenes, &results.charts, &results.atlas})
        for (const ItemRecord& item : *items) counts[item.verdict]++;
    return verdict_line(results, counts);
}

std::string verdict_line(const Json& results) {
    return verdict_line(results_from_json(results));
}

std::string summary_markdown(const Json& results) {
    return summary_markdown(results_from_json(results));
}

namespace {

/// Text for a Markdown table cell: pipes escaped, line breaks flattened.
std::string md_cell(const std::string& text) {
    std::string out;
    for (const char ch : text) {
        if (ch == '|')
            out += "\\|";
        else if (ch == '\n' || ch == '\r')
            out += ' ';
        else
            out += ch;
    }
    return out;
}

}  // namespace

std::string summary_markdown(const Results& results) {
    const bool pass = exit_code(results) == 0;
    std::string s = fmt::format("## shadecheck validate: {}\n\n", pass ? "PASS" : "FAILURE");
    s += verdict_line(results) + "\n";
    for (const RendererRecord& r : results.renderers)
        if (r.status != RendererStatus::available)
            s += fmt::format("- **{} {}**: {}\n",
                             r.status == RendererStatus::missing ? "MISSING" : "SKIPPED", r.name,
                             md_cell(r.reason.value_or("")));
    std::string problems;
    for (const ItemRecord& scene : results.scenes)
        for (const ComparisonRecord& c : scene.comparisons)
            if (c.verdict != Verdict::pass && c.verdict != Verdict::info)
                problems +=
                    fmt::format("| {} | `{}` | {} | {}{} |\n", md_cell(scene.name), c.id,
                                to_string(c.verdict), md_cell(c.reason),
                                c.diagnosis.is_object()
                                    ? "<br>" + md_cell(c.diagnosis.value("summary", std::string()))
                                    : std::string());
    for (const auto* items : {&results.charts, &results.atlas})
        for (const ItemRecord& item : *items)
            if (item.verdict != Verdict::pass)
                problems += fmt::format("| {} | {} | {} | {} |\n", md_cell(item.name), item.kind,
                                        to_string(item.verdict), md_cell(item.reason));
    if (problems.empty())
        s += "\nEvery comparison passed.\n";
    else
        s += "\n| scene | comparison | verdict | reason |\n|---|---|---|---|\n" + problems;
    s += "\n<details><summary>Every scene</summary>\n\n```\n" + summary_table(results) +
         "```\n\n</details>\n";
    return s;
}

}  // namespace shadecheck::validate
