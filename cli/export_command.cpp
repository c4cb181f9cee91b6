// shadecheck export povray SCENE -o DIR [--shading] [--shadows] [-q]
// shadecheck export blender SCENE -o DIR [--blend] [--blender PATH] [--shading] [--shadows] [-q]
#include <fmt/format.h>

#include <iostream>

#include "cli/commands.h"
#include "exporters/blender/exporter.h"
#include "exporters/povray/exporter.h"
#include "reference/blender.h"
#include "scene/error.h"
#include "scene/loader.h"

namespace shadecheck::cli {

namespace {

struct ExportArgs {
    scene::Limits limits;
    std::string scene, out, shading, shadows, blender;
    bool quiet = false, blend = false;
};

exporters::povray::ExportOptions export_options(const std::string& shading,
                                                const std::string& shadows) {
    exporters::povray::ExportOptions o;
    if (!shading.empty()) o.shading = scene::shading_from_string(shading);
    if (!shadows.empty()) o.shadows = scene::shadow_mode_from_string(shadows);
    return o;
}

/// Every row that is not exact, one line each.
void print_fidelity(const exporters::FidelityTable& t) {
    for (const exporters::FidelityEntry& e : t.entries) {
        if (e.status == exporters::Fidelity::exact) continue;
        std::cout << fmt::format("  {} {}{}: {}{}\n", exporters::to_string(e.status), e.feature,
                                 e.subject.empty() ? "" : " (" + e.subject + ")", e.why,
                                 e.bound ? fmt::format(" [bound {:.3g} {}]", e.bound->value,
                                                       exporters::to_string(e.bound->kind))
                                         : "");
    }
}

int run_export_povray(const ExportArgs& a) {
    const scene::Scene s = scene::load_scene(a.scene, a.limits);
    print_warnings(s.warnings);
    const auto e = exporters::povray::export_scene(s, export_options(a.shading, a.shadows));
    const auto files = exporters::povray::write_export(e, a.out);
    if (!a.quiet) {
        std::cout << fmt::format("{}: POV-Ray fidelity {}; {} pass(es) -> {}, {}, {}\n", s.name,
                                 exporters::to_string(e.fidelity.overall()), e.passes.size(),
                                 files.pov.string(), files.ini.string(), files.fidelity.string());
        print_fidelity(e.fidelity);
    }
    return 0;
}

int run_export_blender(const ExportArgs& a) {
    const scene::Scene s = scene::load_scene(a.scene, a.limits);
    print_warnings(s.warnings);
    const auto po = export_options(a.shading, a.shadows);
    const auto e = exporters::blender::export_scene(s, {po.shading, po.shadows});
    auto files = exporters::blender::write_export(e, a.out);
    if (a.blend) {
        reference::BlenderOptions bo;
        bo.blender = a.blender;
        files.blend = std::filesystem::path(a.out) / (e.name + ".blend");
        reference::save_blend(e, bo, files.blend);
    }
    if (!a.quiet) {
        std::cout << fmt::format(
            "{}: Blender fidelity {}; {} term(s), {} triangles -> {}, {}, {}{}\n", s.name,
            exporters::to_string(e.fidelity.overall()), e.terms.size(), e.triangles,
            files.data.string(), files.driver.string(), files.fidelity.string(),
            files.blend.empty() ? "" : ", " + files.blend.string());
        print_fidelity(e.fidelity);
    }
    return 0;
}

}  // namespace

Run add_export_command(CLI::App& app) {
    auto args = std::make_shared<ExportArgs>();
    CLI::App* cmd = app.add_subcommand("export", "Export a scene to another renderer's input");
    cmd->require_subcommand(1);
    CLI::App* pov = cmd->add_subcommand(
        "povray", "Write NAME.pov, NAME.ini and NAME.fidelity.json for POV-Ray 3.7");
    add_scene_input(pov, args->scene, args->limits);
    pov->add_option("-o,--output", args->out, "Folder to write into (created)")->required();
    add_shading_option(pov, args->shading);
    add_shadows_option(pov, args->shadows, "Shadows (none: no object casts any)");
    pov->add_flag("-q,--quiet", args->quiet, "Print nothing but warnings and errors");
    CLI::App* bl = cmd->add_subcommand(
        "blender",
        "Write NAME.json (scene data), driver.py (the fixed Blender driver) and "
        "NAME.fidelity.json for Blender 3.4+ Cycles");
    add_scene_input(bl, args->scene, args->limits);
    bl->add_option("-o,--output", args->out, "Folder to write into (created)")->required();
    bl->add_flag("--blend", args->blend, "Also run Blender to save NAME.blend (opens in Blender)");
    bl->add_option("--blender", args->blender, "Blender executable for --blend (default: PATH)");
    add_shading_option(bl, args->shading);
    add_shadows_option(bl, args->shadows, "Shadows (none: no light casts any)");
    bl->add_flag("-q,--quiet", args->quiet, "Print nothing but warnings and errors");
    return [args, pov, bl] {
        if (pov->parsed()) return run_export_povray(*args);
        if (bl->parsed()) return run_export_blender(*args);
        return 0;
    };
}

}  // namespace shadecheck::cli
