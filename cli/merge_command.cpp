// shadecheck merge DIR... [--out DIR] [--junit FILE] [--allow-partial]: shards
// of a validate run joined into one report; exit 0 when all pass, 2 when any
// fails, 1 when a shard is missing (unless --allow-partial).
#include "cli/commands.h"
#include "validate/validate.h"

namespace shadecheck::cli {

namespace {

struct MergeArgs {
    std::vector<std::string> dirs;
    std::string out = "report", junit;
    bool allow_partial = false, quiet = false;
};

int run_merge(const MergeArgs& a) {
    std::vector<std::filesystem::path> dirs(a.dirs.begin(), a.dirs.end());
    const validate::Json results = validate::merge_results(dirs, a.out, a.junit, a.allow_partial);
    return finish_validation(results, a.out, a.quiet);
}

}  // namespace

Run add_merge_command(CLI::App& app) {
    auto args = std::make_shared<MergeArgs>();
    CLI::App* cmd =
        app.add_subcommand("merge", "Join the output folders of validate shards into one report");
    cmd->add_option("dirs", args->dirs, "Output folders of `validate --shard K/N`")->required();
    cmd->add_option("--out", args->out, "Output folder of the merged report")
        ->capture_default_str();
    cmd->add_option("--junit", args->junit, "JUnit XML file (default: OUT/junit.xml)");
    cmd->add_flag("--allow-partial", args->allow_partial,
                  "Merge even when a shard is missing (a warning, not an error)");
    cmd->add_flag("-q,--quiet", args->quiet, "Print only the verdict line, warnings and errors");
    return [args] { return run_merge(*args); };
}

}  // namespace shadecheck::cli
