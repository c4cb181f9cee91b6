#pragma once
/// The `shadecheck` subcommands. Each registers its options on the app and
/// returns the function that runs it once parsed. Errors are thrown as
/// shadecheck::Error and mapped to exit codes in main.
#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <string>

namespace shadecheck::cli {

using Run = std::function<int()>;

Run add_render_command(CLI::App& app);
Run add_validate_command(CLI::App& app);
Run add_export_command(CLI::App&);
Run add_reference_command(CLI::App&);
Run add_compare_command(CLI::App& app);
Run add_merge_command(CLI::App& app);

/// --shading: the shading of meshes, one of the scene format's modes.
inline void add_shading_option(CLI::App* cmd, std::string& shading) {
    cmd->add_option("--shading", shading, "Shading of meshes (default: the scene's)")
        ->check(CLI::IsMember({"flat", "gouraud", "phong", "auto"}));
}

/// --shadows: ray, map or none, described by `help`.
inline void add_shadows_option(CLI::App* cmd, std::string& shadows, const std::string& help) {
    cmd->add_option("--shadows", shadows, help)->check(CLI::IsMember({"ray", "map", "none"}));
}

/// After a usage error: one "did you mean" line for a misspelt subcommand
/// (`rendr`) or option (`--ouput`), nearest by edit distance; none when
/// nothing is close.
std::vector<std::string> usage_hints(CLI::App& app, int argc, char** argv);

/// Prints one line to stderr for each warning, prefixed "warning: ".
void print_warnings(const std::vector<std::string>& warnings);

/// The end of `validate` and `merge`: the summary table and the report's
/// path (unless `quiet`), the run's warnings on stderr; the exit code.
int finish_validation(const nlohmann::ordered_json& results, const std::string& out, bool quiet);

}  // namespace shadecheck::cli
