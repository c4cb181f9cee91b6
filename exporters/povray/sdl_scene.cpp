// The .pov sections before the objects: header, global settings, camera,
// lights and textures (docs/povray.md, "The mapping, fact by fact").
#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <set>

#include "exporters/povray/context.h"
#include "exporters/povray/sdl.h"

namespace shadecheck::exporters::povray {

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

std::string pass_condition_open(const Context& ctx, bool shadowed) {
    if (!ctx.shadows.two_passes()) return "";
    return shadowed ? "#if (SC_Pass = 0)\n" : "#if (SC_Pass = 1)\n";
}

std::string pass_condition_close(const Context& ctx) {
    return ctx.shadows.two_passes() ? "#end\n" : "";
}

std::string bound_text(const FidelityEntry& e) {
    if (!e.bound) return "";
    return fmt::format("  (bound {:.3g} {})", e.bound->value, to_string(e.bound->kind));
}

}  // namespace

std::string fidelity_comment(const FidelityTable& table) {
    std::string out =
        fmt::format("// Fidelity in POV-Ray: {} overall.\n", to_string(table.overall()));
    for (const FidelityEntry& e : table.entries)
        out += comment_line(fmt::format("//   {:<12} {:<28} {}{}", to_string(e.status), e.feature,
                                        e.subject, bound_text(e))) +
               "\n";
    return out;
}

std::string header_sdl(const Context& ctx) {
    const std::string name = comment_text(ctx.scene.name);
    std::string out = "#version 3.7;\n";
    out += fmt::format(
        "// Scene {} exported by shadecheck (POV-Ray exporter version {}).\n"
        "// Render by hand: povray {}.ini (linear half-float OpenEXR, one ray per pixel centre).\n"
        "// Coordinates are the scene's own: right-handed, +Y up; the camera's `right -x*W/H`\n"
        "// makes POV-Ray's left-handed camera show them unmirrored.\n"
        "// Linear colour throughout: #version 3.7, assumed_gamma 1.0 and File_Gamma=1.0.\n",
        name, kExporterVersion, name);
    out += "//\n" + fidelity_comment(ctx.table) + "// Details: " + name + ".fidelity.json\n//\n";
    if (ctx.shadows.two_passes())
        out +=
            "// Two passes, to be added: SC_Pass 0 (ambient and the shadowed lights) and\n"
            "// SC_Pass 1 (the unshadowed lights, every object no_shadow): POV-Ray's no_shadow\n"
            "// is per object, not per light. Render pass 1 with: povray " +
            name + ".ini[pass1]\n";
    out +=
        "#ifndef (SC_Pass) #declare SC_Pass = 0; #end\n"
        "// Every light, the ambient light, the background and the depth-cue colour are\n"
        "// divided by SC_Exposure; multiply the image by it to get scene units back.\n"
        "#ifndef (SC_Exposure) #declare SC_Exposure = 1; #end\n\n";
    return out;
}

std::string settings_sdl(const Context& ctx) {
    const scene::Scene& s = ctx.scene;
    std::string out = "#declare SC_Ambient = " + rgb(s.ambient) + ";  // Ia\n";
    const bool background = (s.background > 0).any();
    if (background) out += "#declare SC_Background = " + rgb(s.background) + ";\n";
    if (s.depth_cue)
        out += "#declare SC_DepthCueColour = " + rgb(s.depth_cue->color) + ";  // I_dc\n";
    if (ctx.shadows.two_passes()) {
        out +=
            "#if (SC_Pass = 1)  // the unshadowed lights alone: no ambient, background or I_dc\n"
            "  #declare SC_Ambient = rgb 0;\n";
        if (background) out += "  #declare SC_Background = rgb 0;\n";
        if (s.depth_cue) out += "  #declare SC_DepthCueColour = rgb 0;\n";
        out += "#end\n";
    }
    out += "global_settings {\n  assumed_gamma 1.0\n  ambient_light SC_Ambient / SC_Exposure\n";
    if (s.depth_cue)
        out += "  adc_bailout 0  // keep the layer under the depth-cue layer at any transmit\n";
    out += "}\n";
    if (background) out += "background { SC_Background / SC_Exposure }\n";
    return out + "\n";
}

std::string camera_sdl(const Context& ctx) {
    const scene::Camera& c = ctx.scene.camera;
    const double aspect = double(ctx.scene.image.width) / double(ctx.scene.image.height);
    std::string out = "camera {\n";
    if (c.type == scene::CameraType::orthographic) {
        out += "  orthographic\n  location " + vec(c.position) + "\n";
        out += "  right -x*" + num(c.height * aspect) + "  // -x: right-handed; height*W/H\n";
        out += "  up y*" + num(c.height) + "  // world units seen vertically\n";
    } else {
        const double angle = 2.0 * std::atan(std::tan(0.5 * c.fov_y_deg / kDeg) * aspect) * kDeg;
        out += "  perspective\n  location " + vec(c.position) + "\n";
        out += "  right -x*" + num(aspect) + "  // -x: right-handed; W/H: square pixels\n";
        out += "  up y\n";
        out += "  angle " + num(angle) +
               "  // horizontal: 2*atan(tan(fov_y/2)*W/H), fov_y = " + num(c.fov_y_deg) + "\n";
    }
    out += "  sky " + vec(c.up) + "\n  look_at " + vec(c.look_at) + "\n}\n\n";
    return out;
}

std::string lights_sdl(const Context& ctx) {
    const scene::Scene& s = ctx.scene;
    const Vec3 centre = ctx.all.isEmpty() ? Vec3(Vec3::Zero()) : Vec3(ctx.all.center());
    const double radius = ctx.all.isEmpty() ? 1.0 : 0.5 * ctx.all.diagonal().norm();
    std::string out;
    for (std::size_t l = 0; l < s.lights.size(); ++l) {
        const scene::Light& light = s.lights[l];
        const LightFade& fade = ctx.fades[l];
        out += fmt::format("// lights[{}]: {}, shadows {}\n", l,
                           light.type == scene::LightType::point ? "point" : "directional",
                           ctx.shadows.shadowed[l] ? "on" : "off");
        out += pass_condition_open(ctx, ctx.shadows.shadowed[l]);
        out += "light_source {\n";
        if (light.type == scene::LightType::directional) {
            // The parallel light's plane must lie beyond every surface to shadow them all.
            const double back = 2.0 * radius + 1.0;
            out += "  " + vec(centre - back * light.direction) + "\n";
            out += "  color " + rgb(light.intensity) + " / SC_Exposure\n";
            out += "  parallel\n  point_at " + vec(centre) + "\n";
        } else {
            out += "  " + vec(light.position) + "\n";
            out += "  color " + rgb(light.intensity * fade.colour_scale) + " / SC_Exposure";
            out += fade.colour_scale != 1 ? "  // Ip x " + num(fade.colour_scale) + "\n" : "\n";
            if (fade.power)
                out += "  fade_distance " + num(*fade.distance) + "\n  fade_power " +
                       num(*fade.power) + "\n";
        }
        out += "}\n" + pass_condition_close(ctx);
    }
    return out + "\n";
}

namespace {

std::set<std::size_t> used_materials(const scene::Scene& s) {
    std::set<std::size_t> used;
    for (const scene::Object& o : s.objects) {
        used.insert(std::size_t(o.material));
        for (int id : o.mesh.material_ids) used.insert(std::size_t(id));
    }
    return used;
}

/// s = s_near + (z − near)·(s_far − s_near)/(far − near), clamped to
/// [min, max] inside the function (function pigments wrap values above 1).
std::string depth_cue_layer(const Context& ctx) {
    const scene::DepthCue& dc = *ctx.scene.depth_cue;
    const scene::Camera& cam = ctx.scene.camera;
    const Vec3 f = (cam.look_at - cam.position).normalized();
    const double z0 = dc.near + cam.position.dot(f);  // view depth z = P·f − position·f
    const double slope = (dc.s_far - dc.s_near) / (dc.far - dc.near);
    const auto p = [](double v) { return v < 0 ? "(" + num(v) + ")" : num(v); };
    std::string out =
        "// Depth cue: I' = s*I + (1-s)*I_dc, s linear in view depth z from s_near at near to\n"
        "// s_far at far, clamped. This top layer's transmit is s and its emission (1-s)*I_dc;\n"
        "// the layer under it is scaled by s (docs/povray.md: layered textures).\n";
    out += "#declare SC_DepthCue = texture {\n  pigment {\n    function { min(max(" +
           num(dc.s_near) + " + (x*" + p(f.x()) + " + y*" + p(f.y()) + " + z*" + p(f.z()) + " - " +
           p(z0) + ")*" + p(slope) + ", " + num(std::min(dc.s_near, dc.s_far)) + "), " +
           num(std::max(dc.s_near, dc.s_far)) + ") }\n";
    out +=
        "    color_map { [0 SC_DepthCueColour / SC_Exposure transmit 0]\n"
        "                [1 SC_DepthCueColour / SC_Exposure transmit 1] }\n  }\n";
    out += "  finish { ambient 0 diffuse 0 emission 1 }\n}\n";
    return out;
}

}  // namespace

std::string textures_sdl(const Context& ctx) {
    const scene::Scene& s = ctx.scene;
    std::string out = s.depth_cue ? depth_cue_layer(ctx) : "";
    for (std::size_t k : used_materials(s)) {
        const scene::Material& m = s.materials[k];
        const FinishMapping& f = ctx.finishes[k];
        out += fmt::format("// materials[{}] {}: {} highlight\n", k, comment_text(m.name),
                           m.highlight == scene::Highlight::phong ? "Phong" : "Blinn");
        out += "#declare " + texture_name(k) + " = texture {\n";
        out += "  pigment { " + rgb(f.pigment) + " }  // Od\n";
        out += "  finish {\n    ambient " + num(f.ambient) + "  diffuse " + num(f.diffuse) +
               "  brilliance 1\n";
        if (m.highlight == scene::Highlight::phong)
            out += "    phong " + num(f.phong) + "  phong_size " + num(f.phong_size) +
                   "  specular 0  // ks*Os, m\n";
        else
            out += "    phong 0  specular " + num(f.specular) + "  roughness " + num(f.roughness) +
                   "  // ks*Os, 1/m\n";
        out += "  }\n}";
        out += s.depth_cue ? " texture { SC_DepthCue }\n" : "\n";
    }
    return out + "\n";
}

}  // namespace shadecheck::exporters::povray
