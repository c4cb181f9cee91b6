// shadecheck render SCENE -o OUT.exr [--method] [--shading] [--display] [--png] [--time-limit]
// [--terms] [--gouraud-interpolation]
#include <fmt/format.h>

#include <iostream>
#include <optional>

#include "cli/commands.h"
#include "renderer/image_io.h"
#include "renderer/render.h"
#include "scene/error.h"
#include "scene/loader.h"

namespace shadecheck::cli {

namespace {

struct RenderArgs {
    std::string scene, output, png, method, shading, shadows, display = "clamp";
    std::string gouraud_interpolation = "perspective";
    bool quiet = false, terms = false;
    renderer::raster::ShadowMapSettings shadow_map;
    std::optional<double> time_limit;  ///< seconds
    scene::Limits limits;
};

renderer::RenderOptions to_options(const RenderArgs& a) {
    renderer::RenderOptions o;
    if (!a.method.empty()) o.method = scene::method_from_string(a.method);
    if (!a.shading.empty()) o.shading = scene::shading_from_string(a.shading);
    if (!a.shadows.empty()) o.shadows = scene::shadow_mode_from_string(a.shadows);
    o.shadow_map = a.shadow_map;
    o.time_limit = a.time_limit;
    o.gouraud_interpolation = a.gouraud_interpolation == "screen"
                                  ? renderer::GouraudInterpolation::screen
                                  : renderer::GouraudInterpolation::perspective;
    return o;
}

int run_render(const RenderArgs& a) {
    const scene::Scene s = scene::load_scene(a.scene, a.limits);
    const renderer::RenderOptions options = to_options(a);
    // The loader checked the scene's own settings; --shadows may change the cost.
    scene::check_render_limits(s, options.shadows.value_or(s.render.shadows), a.limits);
    const renderer::Render r = renderer::render(s, options);
    print_warnings(r.warnings);
    renderer::write_exr(
        r, s.name, a.output,
        a.terms ? renderer::render_terms(s, options, &r) : std::vector<renderer::TermImage>{});
    if (!a.png.empty()) renderer::write_png(r, *renderer::display_from_string(a.display), a.png);
    if (!a.quiet) {
        for (const auto& c : r.choices) {
            if (c.requested == scene::Shading::automatic)
                std::cout << fmt::format("objects[{}] ({}): auto -> {}: {}\n", c.object, c.shape,
                                         scene::to_string(c.used), c.reason);
            else if (!a.shading.empty() && c.requested != r.shading && c.reason == "requested")
                std::cout << fmt::format(
                    "objects[{}] ({}): keeps its own shading '{}' (--shading "
                    "applies to meshes without one)\n",
                    c.object, c.shape, scene::to_string(c.used));
        }
        std::cout << fmt::format("{}: {} {}x{} {} in {:.3f} s -> {}\n", s.name,
                                 scene::to_string(r.method), r.width, r.height,
                                 scene::to_string(r.shading), r.seconds, a.output);
    }
    return 0;
}

}  // namespace

void print_warnings(const std::vector<std::string>& warnings) {
    for (const auto& w : warnings) std::cerr << "warning: " << w << "\n";
}

Run add_render_command(CLI::App& app) {
    auto args = std::make_shared<RenderArgs>();
    CLI::App* cmd = app.add_subcommand("render", "Render a scene with the native renderer");
    add_scene_input(cmd, args->scene, args->limits);
    cmd->add_option("-o,--output", args->output, "Output OpenEXR (linear float, with AOVs)")
        ->required();
    cmd->add_option("--method", args->method, "Visible-surface method")
        ->check(CLI::IsMember({"raster", "raytrace"}));
    add_shading_option(cmd, args->shading);
    add_shadows_option(cmd, args->shadows, "Shadow method");
    cmd->add_option("--shadow-map-resolution", args->shadow_map.resolution,
                    "Texels per side of each shadow map (--shadows map)")
        ->capture_default_str();
    cmd->add_option("--shadow-bias", args->shadow_map.bias,
                    "Slope-scaled shadow-map depth bias, in texels at the receiver")
        ->capture_default_str();
    cmd->add_option("--shadow-pcf", args->shadow_map.pcf,
                    "Percentage-closer filter width in texels (1 = off)")
        ->capture_default_str();
    cmd->add_option_function<double>(
           "--time-limit", [args](double seconds) { args->time_limit = seconds; },
           "Seconds the render may take (set-up, visibility, shading); past it the command "
           "fails (exit 1) and writes nothing. Default: no limit")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--gouraud-interpolation", args->gouraud_interpolation,
                    "How Gouraud meshes interpolate vertex colours: perspective-correct, or "
                    "in screen space (the classic scan-line Gouraud)")
        ->check(CLI::IsMember({"perspective", "screen"}))
        ->capture_default_str();
    cmd->add_option("--display", args->display, "Display transform for --png")
        ->check(CLI::IsMember({"clamp", "normalize", "log"}));
    cmd->add_option("--png", args->png, "Also write an 8-bit sRGB PNG of the display transform");
    cmd->add_flag("--terms", args->terms,
                  "Also write each term of the illumination equation as channels NAME.R, NAME.G, "
                  "NAME.B (ambient, lights[k].diffuse, lights[k].specular, lights[k].shadowed, "
                  "depth_cue, background)");
    cmd->add_flag("-q,--quiet", args->quiet, "Print nothing but warnings and errors");
    return [args] { return run_render(*args); };
}

}  // namespace shadecheck::cli
