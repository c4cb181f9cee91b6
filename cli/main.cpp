// shadecheck: validate illumination and shading against closed forms,
// POV-Ray and Blender. Parse, dispatch, map errors to exit codes.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>

#include "cli/commands.h"
#include "reference/interrupt.h"
#include "scene/error.h"

int main(int argc, char** argv) {
    shadecheck::reference::install_signal_handlers();
    std::vector<std::string> args = shadecheck::cli::idiff_spellings(argc, argv);
    std::vector<char*> arg_pointers;
    for (std::string& s : args) arg_pointers.push_back(s.data());
    arg_pointers.push_back(nullptr);
    argv = arg_pointers.data();
    CLI::App app{"shadecheck: is this illumination and shading right?"};
    app.set_version_flag("--version", [] {
        std::string text = shadecheck::cli::version_text();
        return text.substr(0, text.size() - 1);  // CLI11 adds the last newline
    });
    app.require_subcommand(1);
    std::vector<std::pair<CLI::App*, shadecheck::cli::Run>> commands;
    auto add = [&](auto adder) {
        auto run = adder(app);
        commands.emplace_back(app.get_subcommands({}).back(), std::move(run));
    };
    add(shadecheck::cli::add_render_command);
    add(shadecheck::cli::add_validate_command);
    add(shadecheck::cli::add_export_command);
    add(shadecheck::cli::add_reference_command);
    add(shadecheck::cli::add_compare_command);
    add(shadecheck::cli::add_merge_command);
    add(shadecheck::cli::add_version_command);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        if (code != 0)
            for (const std::string& hint : shadecheck::cli::usage_hints(app, argc, argv))
                std::cerr << hint << "\n";
        return code;
    }
    try {
        for (auto& [sub, run] : commands)
            if (sub->parsed()) return run();
    } catch (const shadecheck::cli::UsageError& e) {
        std::cerr << "shadecheck: usage error: " << e.what() << "\n";
        return shadecheck::cli::kUsageExit;
    } catch (const shadecheck::Error& e) {
        std::cerr << "shadecheck: error: " << e.what() << "\n";
        return 1;
    } catch (const std::bad_alloc&) {
        // Input that asks for more memory than the machine has is bad input,
        // not a bug: the documented limits are meant to stop it earlier.
        std::cerr << "shadecheck: error: out of memory (the input needs more memory than is "
                     "available; see the limits in docs/scene-format.md and docs/cli.md)\n";
        return 1;
    } catch (const std::filesystem::filesystem_error& e) {
        // A folder or file the system refused (permissions, a full disk, a
        // path through a file): bad I/O, not a bug.
        std::cerr << "shadecheck: error: "
                  << (e.path1().empty() ? std::string(e.what())
                                        : e.path1().string() + ": " + e.code().message())
                  << "\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "shadecheck: internal error: " << e.what() << "\n";
        return 70;
    }
    return 0;
}
