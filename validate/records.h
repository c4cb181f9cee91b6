#pragma once
/// The results of a validate run as typed records: what each step produces,
/// what `merge` reads back from shards, what the reports are written from.
/// to_json and from_json give and read the "shadecheck-validate/1" document of
/// docs/validate.md key for key (an absent optional is an absent key); parts
/// whose schema belongs to another module stay JSON documents: a comparison's
/// metrics (compare/reports.h), its gates (gate_plan.h), its features_checked
/// (coverage.h), a reference's fidelity table (exporters/fidelity.h), and the
/// chart and atlas records (chart.cpp, atlas.cpp).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "compare/gates.h"
#include "validate/validate.h"

namespace shadecheck::validate {

/// A verdict as results.json spells it: compare's PASS / WARNING / FAILURE, and
/// ERROR (could not be checked), SKIPPED (not checked, loudly), INFO (not gated).
enum class Verdict { pass, warning, failure, error, skipped, info };

std::string to_string(Verdict v);  ///< "PASS", "WARNING", ...
/// Throws Error naming the text found and the six verdicts expected.
Verdict verdict_from_string(const std::string& text);
/// compare's verdict of a comparison (pass, warn, fail).
Verdict verdict_from_compare(compare::Verdict v);
/// FAILURE or ERROR: a verdict that makes the run exit 2.
bool is_problem(Verdict v);

/// A render's outcome: "ok", "skipped" (not available, unsupported), "error".
enum class RenderStatus { ok, skipped, error };
std::string to_string(RenderStatus s);
RenderStatus render_status_from_string(const std::string& text);

/// A renderer of the run: "available", "skipped" (--allow-missing), "missing".
enum class RendererStatus { available, skipped, missing };
std::string to_string(RendererStatus s);
RendererStatus renderer_status_from_string(const std::string& text);

/// The thresholds of a comparison's exact region and its caps (gate_plan.h).
struct Tolerance {
    double abs = 0, rel = 0, band_percent = 0, interior_percent = 0;
    std::string source;
};

/// Error maps of a comparison, paths relative to the output folder.
struct ErrorMapFiles {
    std::string abs, signed_map;
    std::optional<std::string> flip;
    std::optional<std::string> gate;          ///< the gate map (gate_map.h)
    std::optional<std::string> viewer;        ///< compare's own page of the pair (flip, zoom)
    std::optional<std::string> a_exr, b_exr;  ///< the inputs, kept when failing or --keep-exr
};

struct ComparisonRecord {
    std::string id;  ///< "A--B"
    std::string a, b;
    bool gating = true;  ///< false: informational (verdict INFO)
    std::optional<Tolerance> tolerance;
    std::optional<ErrorMapFiles> maps;
    std::optional<double> map_scale;
    Verdict verdict = Verdict::error;
    std::optional<Verdict> measured_verdict;  ///< what the gates said, before INFO
    std::string reason;
    Json gates;                            ///< plan_json (gate_plan.h); null: none
    Json metrics;                          ///< compare's result document; null: none
    std::vector<std::string> not_checked;  ///< features this comparison could not check
    Json features_checked;                 ///< feature → how (coverage.h); null: none
    /// What is wrong with a failing subject renderer (diagnose.h); null: none.
    Json diagnosis;
};

struct RenderTerm {
    std::string name, image;
};

struct RenderRecord {
    std::string id;        ///< "native.raytrace", "povray", "closed-form.gouraud", ...
    std::string renderer;  ///< "native", "povray", "blender", "closed-form"
    std::optional<std::string> method, shading, shadows;
    RenderStatus status = RenderStatus::ok;
    std::optional<std::string> reason, cache;
    Json fidelity;  ///< the export's fidelity table; null: none
    std::optional<std::string> version;
    std::optional<double> seconds, render_seconds;
    std::optional<std::uint64_t> pixels;
    std::optional<std::string> image;  ///< preview PNG, relative to the output folder
    std::optional<std::vector<RenderTerm>> terms;
    std::optional<std::vector<std::string>> shading_used, warnings;
};

/// The record of one item of the suite: a scene with its renders and
/// comparisons, or a chart study or an atlas regime (kept as its own document
/// in `document`, with its verdict typed).
struct ItemRecord {
    std::string kind = "scene";  ///< "scene", "chart", "atlas"
    std::size_t suite_index = 0;
    std::string name;
    Verdict verdict = Verdict::error;
    std::string reason;
    // A scene's own fields:
    std::optional<std::string> file;
    std::optional<std::vector<std::string>> validates;
    std::optional<int> width, height;
    std::optional<std::string> scene_sha256;
    std::optional<std::vector<std::string>> features;
    std::vector<RenderRecord> renders;
    std::vector<ComparisonRecord> comparisons;
    /// A chart or atlas record: its document (without kind and suite_index).
    Json document;
    /// Reused from the item store (item_store.h): when the record was made
    /// (Unix seconds); absent when this run made it.
    std::optional<std::int64_t> reused_from;
};

struct RendererRecord {
    std::string name;
    std::optional<std::string> label;
    RendererStatus status = RendererStatus::available;
    std::optional<bool> required;
    std::optional<std::string> version;
    std::optional<int> exporter_version;
    std::optional<std::string> reason;
    /// This run's time in the renderer: native, its renders' seconds summed; a
    /// reference, the wall time of the processes it started, summed (a batch
    /// process once, processes side by side each), and their count.
    std::optional<double> seconds;
    std::optional<int> processes;
};

struct RunRecord {
    std::optional<std::vector<std::string>> merged_from;  ///< a merge: the shards joined
    std::optional<std::string> shard;                     ///< one run: "K/N"
    std::optional<int> jobs;
    std::optional<std::string> cache;
    double seconds = 0;
    std::vector<std::string> warnings;
    std::optional<bool> partial;
    /// Items whose record this run reused from the item store, of those it ran.
    std::optional<std::size_t> reused;
};

struct Results {
    std::vector<RendererRecord> renderers;
    RunRecord run;
    std::size_t suite_size = 0;
    std::vector<ItemRecord> scenes, charts, atlas;
};

Json to_json(const ComparisonRecord& c);
Json to_json(const RenderRecord& r);
Json to_json(const ItemRecord& item);
Json to_json(const Results& results);

/// Each throws Error naming the key and what was found when the document does
/// not follow the schema.
ComparisonRecord comparison_from_json(const Json& j);
RenderRecord render_from_json(const Json& j);
ItemRecord item_from_json(const Json& j);
Results results_from_json(const Json& j);

/// 2 when any scene, chart or atlas item is a FAILURE or an ERROR, else 0.
int exit_code(const Results& results);

/// write_reports (validate.h) from the records: results.json is to_json(results).
void write_reports(const Results& results, const std::filesystem::path& out,
                   const std::filesystem::path& junit = {});

/// The one-screen summary table (summary_table in validate.h reads the document into these).
std::string summary_table(const Results& results);

}  // namespace shadecheck::validate
