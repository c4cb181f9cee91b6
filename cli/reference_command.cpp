// shadecheck reference povray SCENE -o OUT.exr [--povray PATH] [--timeout S]
//   [--threads N] [--precision png16|half] [--exposure K] [--shading] [--shadows]
//   [--keep-scratch] [-q]
// shadecheck reference blender SCENE -o OUT.exr [--blender PATH] [--timeout S]
//   [--threads N] [--blend FILE] [--shading] [--shadows] [--keep-scratch] [-q]
// shadecheck reference gl SCENE -o OUT.exr [--gl-worker PATH] [--timeout S]
//   [--threads N] [--shading] [--shadows] [--keep-scratch] [-q]
// shadecheck reference cmd --renderer 'COMMAND' [--fidelity FILE] SCENE -o OUT.exr
//   [--timeout S] [--keep-scratch] [-q]
#include <fmt/format.h>

#include <cmath>
#include <iostream>

#include "cli/commands.h"
#include "exporters/povray/exporter.h"
#include "reference/blender.h"
#include "reference/command.h"
#include "reference/gl.h"
#include "reference/povray.h"
#include "scene/error.h"
#include "scene/loader.h"
#include "util/atomic_write.h"
#include "util/escape.h"
#include "validate/coverage.h"
#include "validate/renderers.h"

namespace shadecheck::cli {

namespace fs = std::filesystem;

namespace {

exporters::povray::ExportOptions export_options(const std::string& shading,
                                                const std::string& shadows) {
    exporters::povray::ExportOptions o;
    if (!shading.empty()) o.shading = scene::shading_from_string(shading);
    if (!shadows.empty()) o.shadows = scene::shadow_mode_from_string(shadows);
    return o;
}

struct ReferenceArgs {
    scene::Limits limits;
    std::string scene, output, povray, blender, blend, gl_worker, command, fidelity, shading,
        shadows, precision = "png16";
    double timeout = 600;
    int threads = 0;
    std::string exposure;  ///< "", a number, or "bound"
    bool keep = false, quiet = false;
};

reference::PovrayOptions povray_options(const ReferenceArgs& a) {
    reference::PovrayOptions o;
    o.povray = a.povray;
    o.timeout_seconds = a.timeout;
    o.threads = a.threads;
    o.precision = a.precision == "half" ? reference::Precision::half : reference::Precision::png16;
    if (!a.exposure.empty() && a.exposure != "bound") o.exposure = std::stod(a.exposure);
    o.keep_scratch = a.keep;
    return o;
}

int run_reference_povray(const ReferenceArgs& a) {
    const scene::Scene s = scene::load_scene(a.scene, a.limits);
    print_warnings(s.warnings);
    const auto e = exporters::povray::export_scene(s, export_options(a.shading, a.shadows));
    reference::PovrayOptions o = povray_options(a);
    if (a.exposure == "bound") {
        if (const auto k = reference::exposure_from_bound(s)) {
            o.exposure = *k;
            if (!a.quiet)
                std::cout << fmt::format("{}: exposure {:.6g} from the closed-form bound\n", s.name,
                                         *k);
        } else {
            std::cerr << fmt::format(
                "{}: no finite closed-form bound (an inverse-square light inside an object's "
                "bounds, or a value beyond float range): the exposure probe renders instead\n",
                s.name);
        }
    }
    const reference::PovrayResult r = reference::render_povray(e, o);
    reference::write_povray_result(r, s.name, a.output);
    if (!a.quiet)
        std::cout << fmt::format(
            "{}: POV-Ray {} {}x{}, {} pass(es), fidelity {}, precision {:.3g} {}; {:.3f} s "
            "({} process(es), POV-Ray trace time {:.3f} s) -> {}\n",
            s.name, r.version, e.width, e.height, e.passes.size(),
            exporters::to_string(r.fidelity.overall()), r.precision_bound,
            r.precision_relative ? "relative" : "absolute", r.seconds(), r.runs.size(),
            r.trace_seconds(), a.output);
    return 0;
}

int run_reference_blender(const ReferenceArgs& a) {
    const scene::Scene s = scene::load_scene(a.scene, a.limits);
    print_warnings(s.warnings);
    const auto po = export_options(a.shading, a.shadows);
    const auto e = exporters::blender::export_scene(s, {po.shading, po.shadows});
    reference::BlenderOptions o;
    o.blender = a.blender;
    o.timeout_seconds = a.timeout;
    o.threads = a.threads;
    o.keep_scratch = a.keep;
    o.save_blend = a.blend;
    const reference::BlenderResult r = reference::render_blender(e, o);
    reference::write_blender_result(r, s.name, a.output);
    if (!a.quiet)
        std::cout << fmt::format(
            "{}: Blender {} Cycles {}x{}, {} term(s), {} triangles, fidelity {}; {:.3f} s "
            "(one process; render {:.3f} s) -> {}\n",
            s.name, r.version, e.width, e.height, r.terms.size(), e.triangles,
            exporters::to_string(r.fidelity.overall()), r.seconds, r.render_seconds, a.output);
    return 0;
}

int run_reference_gl(const ReferenceArgs& a) {
    const scene::Scene s = scene::load_scene(a.scene, a.limits);
    print_warnings(s.warnings);
    const auto po = export_options(a.shading, a.shadows);
    const auto e = exporters::gl::export_scene(s, {po.shading, po.shadows});
    reference::GlOptions o;
    o.worker = a.gl_worker;
    o.timeout_seconds = a.timeout;
    o.threads = a.threads;
    o.keep_scratch = a.keep;
    const reference::GlResult r = reference::render_gl(e, o);
    reference::write_gl_result(r, s.name, a.output);
    if (!a.quiet)
        std::cout << fmt::format(
            "{}: OpenGL {} ({}) {}x{}, {} light pass(es), {} triangles, fidelity {}; {:.3f} s "
            "(one worker process; drawing and read-back {:.3f} s) -> {}\n",
            s.name, r.version, r.renderer, e.width, e.height, e.passes(), e.triangles(),
            exporters::to_string(r.fidelity.overall()), r.seconds, r.render_seconds, a.output);
    return 0;
}

/// `reference cmd`: a user's renderer through the renderer protocol, one
/// scene; OUT.exr is linear float RGB (plus objectId when the renderer gave
/// it) and, with --fidelity, OUT.fidelity.json the rows that apply to the scene.
int run_reference_command(const ReferenceArgs& a) {
    reference::RenderCommand command;
    try {
        command = reference::parse_render_command(a.command);
    } catch (const Error& e) {
        throw UsageError(fmt::format("--renderer '{}': {}", a.command, e.what()));
    }
    exporters::FidelityTable rows{"cmd", {}};
    if (!a.fidelity.empty()) rows = validate::read_subject_fidelity(a.fidelity, "cmd");
    const scene::Scene s = scene::load_scene(a.scene, a.limits);
    print_warnings(s.warnings);
    reference::CommandOptions o;
    o.name = "cmd";
    o.timeout_seconds = a.timeout;
    o.keep_scratch = a.keep;
    const reference::CommandResult r = reference::render_command(command, s, o);
    const reference::Metadata meta = {{"shadecheck:scene", s.name},
                                      {"shadecheck:renderer", "command " + r.program.string()},
                                      {"shadecheck:command", a.command},
                                      {"shadecheck:seconds", fmt::format("{:.6f}", r.seconds)}};
    if (!a.fidelity.empty()) {
        fs::path json = a.output;
        json.replace_extension(".fidelity.json");
        write_text_atomically(json, exporters::to_json(validate::subject_fidelity_for(
                                                           rows, s, validate::scene_features(s)),
                                                       s.name));
    }
    if (r.object_id)
        reference::write_linear_exr(r.image, *r.object_id, a.output, meta);
    else
        reference::write_linear_exr(r.image, a.output, meta);
    if (a.keep) std::cerr << fmt::format("scratch folder kept: {}\n", r.scratch.string());
    if (!a.quiet)
        std::cout << fmt::format("{}: {} {}x{}{}; {:.3f} s -> {}\n", s.name,
                                 escape_control_bytes(r.program.string()), s.image.width,
                                 s.image.height, r.object_id ? ", with objectId" : ", no objectId",
                                 r.seconds, a.output);
    return 0;
}

}  // namespace

Run add_reference_command(CLI::App& app) {
    auto args = std::make_shared<ReferenceArgs>();
    CLI::App* cmd = app.add_subcommand("reference", "Render a scene with a reference renderer");
    cmd->require_subcommand(1);
    CLI::App* pov = cmd->add_subcommand(
        "povray", "Export to POV-Ray 3.7, render it in a sandbox, write linear float OpenEXR");
    add_scene_input(pov, args->scene, args->limits);
    pov->add_option("-o,--output", args->output, "Output OpenEXR (32-bit float, linear RGB)")
        ->required();
    pov->add_option("--povray", args->povray, "POV-Ray executable (default: povray on PATH)");
    pov->add_option("--timeout", args->timeout, "Seconds allowed per POV-Ray process")
        ->check(CLI::PositiveNumber);
    pov->add_option("--threads", args->threads, "POV-Ray render threads (0: all)")
        ->check(CLI::NonNegativeNumber);
    pov->add_option("--precision", args->precision,
                    "png16: exposure-scaled 16-bit PNG (default); half: half-float OpenEXR")
        ->check(CLI::IsMember({"png16", "half"}));
    pov->add_option("--exposure", args->exposure,
                    "png16: K, a known upper bound of the image, or 'bound', the scene's "
                    "closed-form bound (either skips the exposure probe)")
        ->check([](const std::string& v) -> std::string {
            if (v == "bound") return "";
            try {
                std::size_t used = 0;
                const double k = std::stod(v, &used);
                if (used == v.size() && k > 0 && std::isfinite(k)) return "";
            } catch (const std::exception&) {
            }
            return "expected a positive number or 'bound', got '" + v + "'";
        });
    add_shading_option(pov, args->shading);
    add_shadows_option(pov, args->shadows, "Shadows (none: no object casts any)");
    pov->add_flag("--keep-scratch", args->keep, "Keep POV-Ray's scratch folder (for debugging)");
    pov->add_flag("-q,--quiet", args->quiet, "Print nothing but warnings and errors");
    CLI::App* bl = cmd->add_subcommand(
        "blender",
        "Export to Blender 3.4+, render with Cycles (one process, one term at a time), write "
        "linear float OpenEXR");
    add_scene_input(bl, args->scene, args->limits);
    bl->add_option("-o,--output", args->output, "Output OpenEXR (32-bit float, linear RGB)")
        ->required();
    bl->add_option("--blender", args->blender, "Blender executable (default: blender on PATH)");
    bl->add_option("--timeout", args->timeout, "Seconds allowed for the Blender process")
        ->check(CLI::PositiveNumber);
    bl->add_option("--threads", args->threads, "Cycles threads (0: all)")
        ->check(CLI::NonNegativeNumber);
    bl->add_option("--blend", args->blend, "Also save the scene as this .blend");
    add_shading_option(bl, args->shading);
    add_shadows_option(bl, args->shadows, "Shadows (none: no light casts any)");
    bl->add_flag("--keep-scratch", args->keep, "Keep Blender's scratch folder (for debugging)");
    bl->add_flag("-q,--quiet", args->quiet, "Print nothing but warnings and errors");
    CLI::App* gl = cmd->add_subcommand(
        "gl",
        "Draw with OpenGL fixed-function lighting (Mesa llvmpipe, headless EGL, float "
        "framebuffer), write linear float OpenEXR with object ids");
    add_scene_input(gl, args->scene, args->limits);
    gl->add_option("-o,--output", args->output,
                   "Output OpenEXR (32-bit float, linear RGB and objectId)")
        ->required();
    gl->add_option("--gl-worker", args->gl_worker,
                   "The GL worker executable (default: shadecheck-gl-worker beside shadecheck)");
    gl->add_option("--timeout", args->timeout, "Seconds allowed for the worker process")
        ->check(CLI::PositiveNumber);
    gl->add_option("--threads", args->threads, "llvmpipe threads (0: Mesa's default)")
        ->check(CLI::NonNegativeNumber);
    add_shading_option(gl, args->shading);
    add_shadows_option(gl, args->shadows, "Shadows (GL has none: only none is exact)");
    gl->add_flag("--keep-scratch", args->keep, "Keep the worker's scratch folder (for debugging)");
    gl->add_flag("-q,--quiet", args->quiet, "Print nothing but warnings and errors");
    CLI::App* cm = cmd->add_subcommand(
        "cmd",
        "Run your renderer COMMAND on a scene through the renderer protocol "
        "(docs/your-renderer.md), check its OpenEXR, write linear float OpenEXR");
    add_scene_input(cm, args->scene, args->limits);
    cm->add_option("--renderer", args->command,
                   "The command: words split as a shell splits them (never run through one), "
                   "with {scene} {out} {width} {height} {dir}")
        ->required();
    cm->add_option("--fidelity", args->fidelity,
                   "What the renderer reproduces (shadecheck-fidelity/1); also writes "
                   "OUT.fidelity.json with the rows that apply to the scene");
    cm->add_option("-o,--output", args->output,
                   "Output OpenEXR (32-bit float, linear RGB, objectId when given)")
        ->required();
    cm->add_option("--timeout", args->timeout, "Seconds allowed for the renderer")
        ->check(CLI::PositiveNumber);
    cm->add_flag("--keep-scratch", args->keep, "Keep the renderer's scratch folder {dir}");
    cm->add_flag("-q,--quiet", args->quiet, "Print nothing but warnings and errors");
    return [args, pov, bl, gl, cm] {
        if (cm->parsed()) return run_reference_command(*args);
        if (pov->parsed()) return run_reference_povray(*args);
        if (bl->parsed()) return run_reference_blender(*args);
        if (gl->parsed()) return run_reference_gl(*args);
        return 0;
    };
}

}  // namespace shadecheck::cli
