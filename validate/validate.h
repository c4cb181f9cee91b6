#pragma once
/// `shadecheck validate`, the main job (docs/validate.md): for every scene, the
/// native renders it validates, the POV-Ray and Blender references (cached),
/// comparisons whose thresholds come from the exporters' fidelity tables, and
/// the reports (results.json, junit.xml, index.html, a summary table).
///
/// The results are typed records (records.h) written as one JSON document
/// ("shadecheck-validate/1", docs/validate.md); every report is made from it
/// alone, so that `shadecheck merge` can read shards' results back into
/// records, join them and write the same reports as one run.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "renderer/render.h"
#include "scene/loader.h"

namespace shadecheck::validate {

using Json = nlohmann::ordered_json;

/// Which part of the suite a run does: item i (0-based, in the suite's
/// deterministic order) belongs to shard (i mod count) + 1.
struct Shard {
    int index = 1, count = 1;
};
/// Parses "K/N" (1 ≤ K ≤ N). Throws Error naming what was found.
Shard parse_shard(const std::string& text);

/// A user's renderer, the subject (docs/your-renderer.md): `--renderer
/// NAME=COMMAND` and its `--renderer-fidelity NAME=FILE`.
struct SubjectRenderer {
    std::string name;                ///< [a-z0-9][a-z0-9_-]*, at most 32 characters
    std::string command;             ///< split as reference/command.h splits it
    std::filesystem::path fidelity;  ///< a shadecheck-fidelity/1 file; empty: every feature exact
};

/// Why `name` cannot name a user's renderer, "" when it can: the pattern,
/// the length, and the built-in names (native, povray, blender, gl,
/// closed-form).
std::string subject_name_problem(const std::string& name);

struct ValidateOptions {
    /// Scene files given one by one (`validate SCENE...`).
    std::vector<std::filesystem::path> scenes;
    /// `--scenes-dir`: a folder of the user's scenes, every *.json in it (not
    /// its subfolders); empty: none. Its scenes get no chart and no atlas.
    std::filesystem::path user_scenes_dir;
    /// `--suite builtin`: run the built-in suite too. It runs anyway when
    /// neither `scenes` nor `user_scenes_dir` is given.
    bool builtin = false;
    /// The built-in suite's folder (its scenes, the chart's scenes, atlas/).
    std::filesystem::path scenes_dir;
    std::vector<std::string> renderers = {"native", "povray", "blender", "gl"};
    /// Every renderer in `renderers` is required: one that cannot be used (not
    /// installed, wrong version, no Blender support in this build) makes each
    /// comparison with it an ERROR. With allow_missing they are SKIPPED instead
    /// (loudly: the reason heads the summary, the report and results.json).
    bool allow_missing = false;
    std::filesystem::path out = "report";
    std::filesystem::path junit;  ///< empty: OUT/junit.xml
    int jobs = 0;                 ///< scenes in flight; 0: hardware threads
    Shard shard;
    bool use_cache = true;
    /// Reuse an item's stored record when nothing it depends on changed
    /// (item_store.h; `--no-reuse` turns it off). Only with use_cache, and
    /// never with users' renderers or a native_render given: neither can be
    /// fingerprinted.
    bool reuse = true;
    std::filesystem::path cache_dir;        ///< empty: default_cache_dir()
    std::filesystem::path povray, blender;  ///< executables; empty: PATH
    /// Users' renderers, each compared against native raytrace (gating,
    /// never cached), in this order after the references.
    std::vector<SubjectRenderer> subjects;
    double timeout_seconds = 600;  ///< per reference process
    /// Limits on each scene (docs/scene-format.md#limits); a scene over one is an ERROR.
    scene::Limits limits;
    /// Seconds each native render may take (`--time-limit`); over it, an ERROR.
    std::optional<double> time_limit;
    /// Scale every scene to this image height (keeping the aspect ratio); 0 keeps
    /// the scene's size. Tests use it to stay small.
    int max_height = 0;
    /// Also write every render of every scene as 32-bit float OpenEXR
    /// (OUT/scenes/NAME/RENDER.exr), so that a report can be re-measured.
    bool keep_exr = false;
    bool chart = true;  ///< the speed-against-accuracy study (built-in suite only by default)
    bool atlas = true;  ///< the failure atlas (built-in suite only by default)
    std::filesystem::path atlas_dir;  ///< empty: SCENES_DIR/atlas
    int chart_height = 0;             ///< 0: 160
    /// The native renderer under validation (empty: renderer::render). Tests
    /// put a failing or a wrong renderer here to show that validate sees it.
    std::function<renderer::Render(const scene::Scene&, const renderer::RenderOptions&)>
        native_render;
    /// Progress lines ("[3/23] phong-m3: povray"); called from worker threads, serialised.
    std::function<void(const std::string&)> progress;
    /// One line per finished item ("scene phong-m3: PASS (1.2 s)"), serialised.
    std::function<void(const std::string&)> finished;
    /// `-k`: run only the items whose name (a scene's `name` or its file's stem,
    /// a chart study's, an atlas regime's) some pattern finds (ECMAScript regular
    /// expressions, searched). Empty: every item.
    std::vector<std::string> select;
    /// `--last-failed`: run only the items with these names. Absent: every item.
    std::optional<std::vector<std::string>> only_names;
};

/// The items a run with `options` would run, after -k, --last-failed and the
/// shard: "scene NAME (FILE)", "chart NAME", "atlas NAME", in the suite's order.
/// Throws Error as run_validate does for a bad suite, and when the selection
/// leaves nothing.
std::vector<std::string> list_items(const ValidateOptions& options);

/// The names of the items that failed or errored in a results document.
std::vector<std::string> failed_items(const Json& results);

/// $XDG_CACHE_HOME/shadecheck, else ~/.cache/shadecheck, else OUT/.cache.
std::filesystem::path default_cache_dir(const std::filesystem::path& out);

/// Runs the suite and returns the results document (also written, with every
/// report, into options.out). Never throws for a scene's failure: each scene
/// and each renderer gets a verdict with its reason. Throws Error, before
/// anything runs or is written, for a suite with no scene, a shard count N
/// larger than the suite's items, or two scenes with one `name`.
Json run_validate(const ValidateOptions& options);

/// Writes results.json, junit.xml (or `junit`), index.html, atlas.html,
/// summary.txt and the chart files from `results` into `out`.
void write_reports(const Json& results, const std::filesystem::path& out,
                   const std::filesystem::path& junit = {});

/// The one-screen summary table (also summary.txt).
std::string summary_table(const Json& results);
/// Its last line: the counts, junit.xml's counts, the time and the verdict.
std::string verdict_line(const Json& results);
/// The Markdown summary (`--summary-md`).
std::string summary_markdown(const Json& results);

/// Exit status of a results document: 0 when no comparison failed or
/// errored, 2 otherwise.
int exit_code(const Json& results);

/// Joins shards' output folders into `out`: copies their files, joins their
/// results (scenes, chart series and atlas entries in suite order) and writes
/// the reports. Throws Error when a folder has no results.json, two shards
/// hold the same scene, or the shards are of different splits or suites; and,
/// unless allow_partial, when a shard is missing (the shards' `run.shard`
/// K/N do not cover 1..N, or the items do not add up to the suite), before
/// writing anything. With allow_partial a missing shard is a run warning.
Json merge_results(const std::vector<std::filesystem::path>& dirs, const std::filesystem::path& out,
                   const std::filesystem::path& junit = {}, bool allow_partial = false);

/// `results` without what legitimately differs between two runs of the same
/// suite (times, cache state, host): for comparing a merged run with one run.
Json without_run_details(Json results);

}  // namespace shadecheck::validate
