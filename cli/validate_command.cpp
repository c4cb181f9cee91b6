// shadecheck validate [SCENE...] [--scenes-dir DIR] [--suite builtin] [--builtin-dir DIR]
//   [--renderers native,povray,blender,gl] [--allow-missing]
//   [--renderer NAME=COMMAND]... [--renderer-fidelity NAME=FILE]...
//   [--out DIR] [--junit FILE] [--jobs N] [--shard K/N] [--no-cache] [--no-reuse]
//   [--cache-dir DIR]
//   [-k PATTERN]... [--list] [--last-failed] [--summary-md FILE]
// Parse, run the suite (validate/validate.h), print the summary, exit 0 when
// every comparison passes, 2 when any fails or errors (a required renderer
// missing), 1 for bad input (no scene, duplicate names, a shard count too big,
// a selection that selects nothing).
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <iostream>

#include "cli/commands.h"
#include "reference/command.h"
#include "scene/error.h"
#include "util/atomic_write.h"
#include "util/read_file.h"
#include "validate/validate.h"

namespace shadecheck::cli {

namespace {

struct ValidateArgs {
    scene::Limits limits;
    std::optional<double> time_limit;
    std::vector<std::string> scenes, select, subjects, subject_fidelity;
    std::string out = "report", junit, summary_md, shard = "1/1",
                renderers = "native,povray,blender,gl";
    std::string scenes_dir, suite, builtin_dir, cache_dir, povray, blender;
    int jobs = 0, max_height = 0;
    double timeout = 600;
    bool no_cache = false, no_reuse = false, no_chart = false, no_atlas = false,
         allow_missing = false, quiet = false, keep_exr = false, list = false, last_failed = false;
};

std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> out;
    std::size_t start = 0;
    while (start <= s.size()) {
        const auto comma = s.find(',', start);
        const std::string part =
            s.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        if (!part.empty()) out.push_back(part);
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return out;
}

/// --last-failed: the items that failed or errored in OUT/results.json. None
/// failed: every item runs (as pytest's --last-failed does), and it says so.
std::optional<std::vector<std::string>> last_failed(const std::string& out) {
    const std::filesystem::path file = std::filesystem::path(out) / "results.json";
    std::error_code ec;
    if (!std::filesystem::exists(file, ec))
        throw Error(
            fmt::format("--last-failed: expected the previous run's results in {}, found "
                        "no such file (run validate with --out {} first)",
                        file.string(), out));
    const std::string text = read_regular_file(file, "previous results", 256u << 20);
    const validate::Json j = validate::Json::parse(text, nullptr, false);
    if (j.is_discarded()) throw Error(fmt::format("--last-failed: {} is not JSON", file.string()));
    std::vector<std::string> failed = validate::failed_items(j);
    if (failed.empty()) {
        std::cerr << fmt::format("--last-failed: no item failed in {}: running every item\n",
                                 file.string());
        return std::nullopt;
    }
    return failed;
}

/// --summary-md FILE: appended, as $GITHUB_STEP_SUMMARY expects, but through a
/// whole new file renamed into place (util/atomic_write.h).
void write_summary_md(const std::string& file, const validate::Json& results) {
    std::string before;
    std::error_code ec;
    if (std::filesystem::exists(file, ec))
        before = read_regular_file(file, "Markdown summary", 64u << 20);
    write_text_atomically(file, before + validate::summary_markdown(results));
}

/// The built-in suite's folder: --builtin-dir, else found from the running
/// executable (never a path compiled in, so that a copied or installed tree
/// runs its own scenes): PREFIX/share/shadecheck/scenes for PREFIX/bin/shadecheck,
/// or share/shadecheck/scenes beside it in the build tree (build/shadecheck,
/// build/share/shadecheck/scenes, copied there at build time).
std::filesystem::path builtin_scenes_dir(const std::string& given) {
    namespace fs = std::filesystem;
    if (!given.empty()) return given;
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (ec)
        throw Error(fmt::format(
            "the built-in suite: cannot find the running executable (/proc/self/exe: {}); "
            "--builtin-dir DIR names the suite's folder, --scenes-dir DIR runs your own scenes",
            ec.message()));
    const fs::path bin = exe.parent_path();
    const fs::path candidates[] = {
        (bin / SHADECHECK_SCENES_FROM_BINDIR).lexically_normal(),  // installed
        bin / "share" / "shadecheck" / "scenes",                   // the build tree
    };
    for (const fs::path& c : candidates)
        if (fs::is_directory(c, ec)) return c;
    throw Error(
        fmt::format("the built-in suite: no folder {} nor {} (looked there, beside the running "
                    "executable {}); reinstall shadecheck, pass --builtin-dir DIR for the suite's "
                    "folder, or --scenes-dir DIR to validate your own scenes",
                    candidates[0].string(), candidates[1].string(), exe.string()));
}

/// `--renderer NAME=COMMAND` and `--renderer-fidelity NAME=FILE`, each
/// checked as a usage error (exit 64) naming the flag and the value.
std::vector<validate::SubjectRenderer> subject_renderers(const ValidateArgs& a) {
    std::vector<validate::SubjectRenderer> out;
    for (const std::string& spec : a.subjects) {
        const auto eq = spec.find('=');
        if (eq == std::string::npos)
            throw UsageError(
                fmt::format("--renderer '{}': expected NAME=COMMAND (for example "
                            "mine='./my-renderer {{scene}} {{out}}'), found no '='",
                            spec));
        validate::SubjectRenderer r{spec.substr(0, eq), spec.substr(eq + 1), {}};
        if (const std::string why = validate::subject_name_problem(r.name); !why.empty())
            throw UsageError(fmt::format("--renderer '{}': {}", spec, why));
        for (const auto& other : out)
            if (other.name == r.name)
                throw UsageError(fmt::format(
                    "--renderer '{}': the name '{}' is given twice; expected each renderer's "
                    "name once",
                    spec, r.name));
        if (r.command.find_first_not_of(" \t\n") == std::string::npos)
            throw UsageError(
                fmt::format("--renderer '{}': expected a COMMAND after '=', got none", spec));
        try {
            reference::parse_render_command(r.command);
        } catch (const Error& e) {
            throw UsageError(fmt::format("--renderer '{}': {}", spec, e.what()));
        }
        out.push_back(std::move(r));
    }
    for (const std::string& spec : a.subject_fidelity) {
        const auto eq = spec.find('=');
        if (eq == std::string::npos || eq + 1 == spec.size())
            throw UsageError(fmt::format(
                "--renderer-fidelity '{}': expected NAME=FILE (a shadecheck-fidelity/1 file)",
                spec));
        const std::string name = spec.substr(0, eq);
        const auto it =
            std::find_if(out.begin(), out.end(), [&](const auto& r) { return r.name == name; });
        if (it == out.end())
            throw UsageError(fmt::format(
                "--renderer-fidelity '{}': no --renderer {}=COMMAND is given", spec, name));
        if (!it->fidelity.empty())
            throw UsageError(fmt::format(
                "--renderer-fidelity '{}': renderer '{}' has a fidelity file already", spec, name));
        it->fidelity = spec.substr(eq + 1);
    }
    return out;
}

int run_validate(const ValidateArgs& a) {
    validate::ValidateOptions o;
    o.subjects = subject_renderers(a);
    for (const auto& s : a.scenes) o.scenes.emplace_back(s);
    o.user_scenes_dir = a.scenes_dir;
    o.builtin = a.suite == "builtin";
    // Looked for only when the run includes the built-in suite.
    if (o.builtin || (o.scenes.empty() && o.user_scenes_dir.empty()))
        o.scenes_dir = builtin_scenes_dir(a.builtin_dir);
    o.renderers = split(a.renderers);
    if (o.renderers.empty())
        throw Error("--renderers: expected a comma-separated list, got nothing");
    o.allow_missing = a.allow_missing;
    o.out = a.out;
    o.junit = a.junit;
    // Refused before the run, not after it: a JUnit file whose folder is missing.
    if (!o.junit.empty() && !o.junit.parent_path().empty() &&
        !std::filesystem::is_directory(o.junit.parent_path()))
        throw Error(fmt::format("--junit {}: the folder {} does not exist", a.junit,
                                o.junit.parent_path().string()));
    o.jobs = a.jobs;
    o.limits = a.limits;
    o.time_limit = a.time_limit;
    o.shard = validate::parse_shard(a.shard);
    o.use_cache = !a.no_cache;
    o.reuse = !a.no_reuse;
    o.cache_dir = a.cache_dir;
    o.povray = a.povray;
    o.blender = a.blender;
    o.timeout_seconds = a.timeout;
    o.max_height = a.max_height;
    o.chart = !a.no_chart;
    o.atlas = !a.no_atlas;
    o.keep_exr = a.keep_exr;
    o.select = a.select;
    if (a.last_failed) o.only_names = last_failed(a.out);
    if (a.list) {
        for (const std::string& item : validate::list_items(o)) std::cout << item << "\n";
        return 0;
    }
    // On a terminal one rewritten line; piped or in CI one plain line per
    // finished item, so that a log shows how far the run is.
    const bool tty = ::isatty(STDOUT_FILENO) && !a.quiet;
    if (tty)
        o.progress = [](const std::string& line) {
            std::cout << "\r\033[K" << line.substr(0, 100) << std::flush;
        };
    else if (!a.quiet)
        o.finished = [](const std::string& line) { std::cout << line << std::endl; };
    const validate::Json results = validate::run_validate(o);
    if (tty) std::cout << "\r\033[K";
    if (!a.summary_md.empty()) write_summary_md(a.summary_md, results);
    return finish_validation(results, a.out, a.quiet);
}

}  // namespace

int finish_validation(const validate::Json& results, const std::string& out, bool quiet) {
    // -q keeps the verdict line: a quiet run still says how it ended.
    std::cout << (quiet ? validate::verdict_line(results) : validate::summary_table(results));
    for (const auto& w : results["run"].value("warnings", validate::Json::array()))
        std::cerr << "warning: " << w.get<std::string>() << "\n";
    // A failed run names its report even with -q: where to look is the next step.
    const int code = validate::exit_code(results);
    if (!quiet || code != 0) std::cout << fmt::format("report: {}/index.html\n", out);
    return code;
}

Run add_validate_command(CLI::App& app) {
    auto args = std::make_shared<ValidateArgs>();
    CLI::App* cmd = app.add_subcommand(
        "validate", "Render the suite natively and with POV-Ray and Blender, compare, report");
    cmd->add_option("scenes", args->scenes, "Scene files (default: the built-in suite)");
    cmd->add_option("--renderers", args->renderers, "Comma-separated: native, povray, blender, gl")
        ->capture_default_str();
    cmd->add_option("--renderer", args->subjects,
                    "Your renderer, NAME=COMMAND (repeatable): run for each scene and "
                    "compared with native raytrace (docs/your-renderer.md)")
        ->allow_extra_args(false);
    cmd->add_option("--renderer-fidelity", args->subject_fidelity,
                    "NAME=FILE: what your renderer NAME reproduces (shadecheck-fidelity/1; "
                    "default: every feature exact)")
        ->allow_extra_args(false);
    cmd->add_flag(
        "--allow-missing", args->allow_missing,
        "A renderer in --renderers that cannot be used is SKIPPED, not an ERROR (exit 2)");
    cmd->add_option("--out", args->out, "Output folder")->capture_default_str();
    cmd->add_option("--junit", args->junit, "JUnit XML file (default: OUT/junit.xml)");
    cmd->add_option("--jobs", args->jobs, "Scenes in flight (0: hardware threads)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--shard", args->shard, "Run shard K of N (deterministic), e.g. 2/3")
        ->capture_default_str();
    cmd->add_flag("--no-cache", args->no_cache,
                  "Render every reference again; read and write no cache");
    cmd->add_flag("--no-reuse", args->no_reuse,
                  "Run every item again, even one whose inputs, options and executable are "
                  "byte for byte those of a stored run (the reference cache is still used)");
    cmd->add_option("--cache-dir", args->cache_dir,
                    "Reference cache (default: $XDG_CACHE_HOME/shadecheck or ~/.cache/shadecheck)");
    cmd->add_option("--povray", args->povray, "POV-Ray executable (default: povray on PATH)");
    cmd->add_option("--blender", args->blender, "Blender executable (default: blender on PATH)");
    cmd->add_option("--timeout", args->timeout, "Seconds allowed per reference process")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--max-height", args->max_height,
                    "Scale every scene down to this height (0: as is)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_flag("--no-chart", args->no_chart, "Skip the speed-against-accuracy study");
    cmd->add_flag("--no-atlas", args->no_atlas, "Skip the failure atlas");
    cmd->add_flag("--keep-exr", args->keep_exr,
                  "Also write every render as 32-bit float EXR (OUT/scenes/NAME/RENDER.exr)");
    cmd->add_option("--scenes-dir", args->scenes_dir,
                    "Validate your own scenes: every *.json in DIR (no chart, no atlas); with "
                    "--suite builtin, the built-in suite too");
    cmd->add_option("--suite", args->suite,
                    "builtin: the built-in suite (the default when no scene and no --scenes-dir "
                    "is given), with its chart and atlas")
        ->check(CLI::IsMember({"builtin"}));
    cmd->add_option("--builtin-dir", args->builtin_dir,
                    "The built-in suite's folder (default: ../share/shadecheck/scenes beside the "
                    "executable, share/shadecheck/scenes beside it in a build tree)");
    cmd->add_flag("-q,--quiet", args->quiet, "Print only the verdict line, warnings and errors");
    cmd->add_option("-k", args->select,
                    "Run only the scenes, chart studies and atlas regimes whose name this "
                    "regular expression finds (repeatable: any of them)")
        ->allow_extra_args(false);
    cmd->add_flag("--list", args->list, "List the items that would run (after -k), run nothing");
    cmd->add_flag("--last-failed", args->last_failed,
                  "Run only the items that failed or errored in OUT/results.json");
    cmd->add_option("--summary-md", args->summary_md,
                    "Append a Markdown summary to FILE (e.g. $GITHUB_STEP_SUMMARY)");
    cmd->add_option("--time-limit", args->time_limit,
                    "Seconds each native render may take; a scene over it is an ERROR")
        ->check(CLI::PositiveNumber);
    add_limit_options(cmd, args->limits);
    return [args] { return run_validate(*args); };
}

}  // namespace shadecheck::cli
