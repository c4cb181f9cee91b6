#pragma once
/// The `shadecheck` subcommands. Each registers its options on the app and
/// returns the function that runs it once parsed. Errors are thrown as
/// shadecheck::Error and mapped to exit codes in main.
#include <CLI/CLI.hpp>
#include <functional>

namespace shadecheck::cli {

using Run = std::function<int()>;

Run add_render_command(CLI::App& app);
Run add_validate_command(CLI::App& app);
Run add_export_command(CLI::App&);
Run add_reference_command(CLI::App&);
Run add_compare_command(CLI::App& app);
Run add_merge_command(CLI::App& app);

/// Prints one line to stderr for each warning, prefixed "warning: ".
void print_warnings(const std::vector<std::string>& warnings);

}  // namespace shadecheck::cli
