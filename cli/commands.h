#pragma once
/// The `shadecheck` subcommands. Each registers its options on the app and
/// returns the function that runs it once parsed. Errors are thrown as
/// shadecheck::Error and mapped to exit codes in main.
#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <stdexcept>
#include <string>

#include "scene/loader.h"

namespace shadecheck::cli {

using Run = std::function<int()>;

/// A usage error found once the arguments are parsed (a bad `--renderer
/// NAME=COMMAND`): main prints "shadecheck: usage error: WHAT" and exits 64
/// (EX_USAGE).
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};
inline constexpr int kUsageExit = 64;

Run add_render_command(CLI::App& app);
Run add_validate_command(CLI::App& app);
Run add_export_command(CLI::App&);
Run add_reference_command(CLI::App&);
Run add_compare_command(CLI::App& app);

/// `shadecheck compare` takes idiff's single-dash spellings (-fail,
/// -failpercent, -hardfail, -warn, -warnpercent, -hardwarn, -allowfailures,
/// -abs, -scale, -od; -o, -q, -v are its own short options): the arguments
/// with those rewritten to compare's long options, for the parser. Other
/// commands' arguments are returned as they are.
std::vector<std::string> idiff_spellings(int argc, char** argv);
Run add_merge_command(CLI::App& app);
Run add_version_command(CLI::App& app);

/// What `--version` prints: version, commit, the libraries built with.
std::string version_text();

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

/// The scene limits a command enforces (docs/scene-format.md#limits), each
/// raised by the flag its error message names.
inline void add_limit_options(CLI::App* cmd, scene::Limits& limits) {
    cmd->add_option(scene::max_file_bytes_flag, limits.max_file_bytes,
                    "Largest scene, OBJ or MTL file read, in bytes (default 64 MiB)")
        ->check(CLI::PositiveNumber)
        ->group("Limits");
    cmd->add_option(scene::max_triangles_flag, limits.max_triangles,
                    "Most triangles of a scene, summed over its objects (default 20,000,000)")
        ->check(CLI::PositiveNumber)
        ->group("Limits");
    cmd->add_option(scene::max_json_values_flag, limits.max_json_values,
                    "Most JSON values in a scene file (default 2,000,000)")
        ->check(CLI::PositiveNumber)
        ->group("Limits");
    cmd->add_option(
           scene::max_memory_flag, limits.max_memory_bytes,
           "Most memory a render of the scene may be estimated to need, in bytes (default 2 GiB)")
        ->check(CLI::PositiveNumber)
        ->group("Limits");
    cmd->add_option(scene::max_light_pixels_flag, limits.max_light_pixels,
                    "Most lights x pixels of one render (default 1e9)")
        ->check(CLI::PositiveNumber)
        ->group("Limits");
}

/// The positional SCENE argument (required) and the scene limits: what every
/// command that reads one scene takes.
inline void add_scene_input(CLI::App* cmd, std::string& scene, scene::Limits& limits) {
    cmd->add_option("scene", scene, "Scene file (shadecheck-scene/1 JSON)")->required();
    add_limit_options(cmd, limits);
}

/// Prints one line to stderr for each warning, prefixed "warning: ".
void print_warnings(const std::vector<std::string>& warnings);

/// The end of `validate` and `merge`: the summary table and the report's
/// path (unless `quiet`), the run's warnings on stderr; the exit code.
int finish_validation(const nlohmann::ordered_json& results, const std::string& out, bool quiet);

}  // namespace shadecheck::cli
