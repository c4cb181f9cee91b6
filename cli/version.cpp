// `shadecheck --version` and `shadecheck version [--renderers]`: what this
// build is (its version, the commit it was built from) and what it was built
// against; with --renderers, also the reference renderers this machine has,
// as validate would find them (running each once: about 2 s).
#include <OpenEXR/OpenEXRConfig.h>
#include <OpenImageIO/oiioversion.h>
#include <fmt/format.h>
#include <png.h>

#include <oneapi/tbb/version.h>
#include <CLI/Version.hpp>
#include <Eigen/Core>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "shadecheck_commit.h"
#include "validate/renderers.h"

namespace shadecheck::cli {

std::string version_text() {
    return fmt::format(
        "shadecheck {} (commit {})\n"
        "built with: OpenEXR {}, libpng {}, OpenImageIO {} (a plugin, loaded only for image "
        "formats other than EXR and PNG), Eigen {}.{}.{}, oneTBB {}, fmt {}.{}.{}, "
        "nlohmann-json {}.{}.{}, CLI11 {}\n"
        "renderers: `shadecheck version --renderers` finds and asks each\n",
        SHADECHECK_VERSION, SHADECHECK_COMMIT, OPENEXR_VERSION_STRING, PNG_LIBPNG_VER_STRING,
        OIIO_VERSION_STRING, EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION,
        TBB_VERSION_STRING, FMT_VERSION / 10000, FMT_VERSION / 100 % 100, FMT_VERSION % 100,
        NLOHMANN_JSON_VERSION_MAJOR, NLOHMANN_JSON_VERSION_MINOR, NLOHMANN_JSON_VERSION_PATCH,
        CLI11_VERSION);
}

namespace {

/// One line per reference renderer: its version as validate probes it, or why
/// it cannot be used.
std::string renderer_lines() {
    const validate::ReferenceConfig config;
    std::vector<std::unique_ptr<validate::Reference>> refs;
    refs.push_back(validate::make_povray(config));
    refs.push_back(validate::make_blender(config));
    refs.push_back(validate::make_gl(config));
    std::string out;
    for (const auto& r : refs) {
        std::string what;
        try {
            what = r->probe();
        } catch (const std::exception& e) {
            what = std::string("not usable: ") + e.what();
        }
        out += fmt::format("  {}: {}\n", r->label(), what);
    }
    return out;
}

}  // namespace

Run add_version_command(CLI::App& app) {
    auto renderers = std::make_shared<bool>(false);
    CLI::App* cmd =
        app.add_subcommand("version",
                           "Print this build's version, commit and libraries (--renderers: and the "
                           "reference renderers found)");
    cmd->add_flag("--renderers", *renderers,
                  "Also find POV-Ray, Blender and the GL worker and print their versions");
    return [renderers] {
        std::string text = version_text();
        if (*renderers) {
            text.erase(text.rfind("renderers:"));
            text += "renderers:\n" + renderer_lines();
        }
        std::cout << text;
        return 0;
    };
}

}  // namespace shadecheck::cli
