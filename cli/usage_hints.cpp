// "Did you mean" lines for a command line the parser refused: a misspelt
// subcommand or option gets the nearest real one (util/suggest.h).
#include <fmt/format.h>

#include "cli/commands.h"
#include "util/suggest.h"

namespace shadecheck::cli {

namespace {

/// Close enough to be a typo: at most 2 edits, and fewer than half the word.
bool near_enough(const std::string& typed, const std::string& candidate) {
    const std::size_t d = edit_distance(typed, candidate);
    return d > 0 && d <= 2 && 2 * d < std::max(typed.size(), candidate.size());
}

/// Every spelling of every option of `cmd`: "--name" and "-n".
std::vector<std::string> option_spellings(const CLI::App& cmd) {
    std::vector<std::string> names;
    for (const CLI::Option* opt : cmd.get_options()) {
        for (const std::string& l : opt->get_lnames()) names.push_back("--" + l);
        for (const std::string& s : opt->get_snames()) names.push_back("-" + s);
    }
    return names;
}

}  // namespace

std::vector<std::string> usage_hints(CLI::App& app, int argc, char** argv) {
    std::vector<std::string> hints;
    if (argc < 2) return hints;
    const std::string first = argv[1];
    CLI::App* sub = nullptr;
    std::vector<std::string> commands;
    for (CLI::App* s : app.get_subcommands([](CLI::App*) { return true; })) {
        commands.push_back(s->get_name());
        if (s->get_name() == first) sub = s;
    }
    if (!sub) {
        if (!first.empty() && first[0] != '-') {
            const std::string best = nearest(first, commands);
            if (near_enough(first, best))
                hints.push_back(fmt::format("shadecheck: '{}' is not a command; did you mean '{}'?",
                                            first, best));
        }
        return hints;
    }
    const std::vector<std::string> known = option_spellings(*sub);
    for (int i = 2; i < argc; ++i) {
        std::string arg = argv[i];
        if (arg == "--") break;
        if (arg.size() < 2 || arg[0] != '-' || (arg[1] >= '0' && arg[1] <= '9') || arg[1] == '.')
            continue;  // a value, a negative number
        arg = arg.substr(0, arg.find('='));
        if (std::find(known.begin(), known.end(), arg) != known.end()) continue;
        const std::string best = nearest(arg, known);
        if (near_enough(arg, best))
            hints.push_back(fmt::format("shadecheck {}: '{}' is not an option; did you mean '{}'?",
                                        sub->get_name(), arg, best));
    }
    return hints;
}

}  // namespace shadecheck::cli
