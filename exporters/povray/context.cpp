#include "exporters/povray/context.h"

#include <fmt/format.h>

#include <cmath>
#include <map>

#include "exporters/povray/sdl.h"
#include "scene/mesh.h"

namespace shadecheck::exporters::povray {

namespace {

using scene::LightType;

bool is_mesh_shape(const scene::Shape& s) {
    return !scene::is_analytic(s);
}

void camera_entries(Context& c) {
    const bool ortho = c.scene.camera.type == scene::CameraType::orthographic;
    c.table.add({ortho ? "camera.orthographic" : "camera.perspective", "camera", Fidelity::exact,
                 ortho ? "orthographic camera, right -x*height*W/H and up y*height: rays through "
                         "pixel centres, as native"
                       : "right -x*W/H (screen right = view direction x up, the right-handed "
                         "convention), horizontal angle 2*atan(tan(fov_y/2)*W/H): rays through "
                         "pixel centres, as native",
                 std::nullopt});
    c.table.add({"image", "image", Fidelity::exact,
                 "+W +H, antialiasing off (-A): one ray through each pixel centre", std::nullopt});
}

void material_entries(Context& c) {
    const scene::Scene& s = c.scene;
    const auto [ambient, diffuse, phong, blinn] = terms_used(s);
    if (ambient)
        c.table.add({"ambient", "", Fidelity::exact,
                     "finish ambient ka x global ambient_light Ia x pigment Od", std::nullopt});
    if (diffuse)
        c.table.add({"diffuse", "", Fidelity::exact,
                     "finish diffuse kd, brilliance 1: kd*Od*(N.L), no 1/pi; POV-Ray skips a light "
                     "where N.L < 1e-10 (native: <= 0)",
                     std::nullopt});
    if (phong)
        c.table.add({"specular.phong", "", Fidelity::exact,
                     "finish phong ks*Os, phong_size m: exactly max(R.V,0)^m", std::nullopt});
    if (blinn)
        c.table.add({"specular.blinn", "", Fidelity::exact,
                     "finish specular ks*Os, roughness 1/m: exactly max(N.H,0)^m", std::nullopt});
    for (const FinishMapping& f : c.finishes)
        if (f.colour_entry) c.table.add(*f.colour_entry);
}

void light_entries(Context& c, const std::vector<FadeMapping>& fades) {
    for (std::size_t l = 0; l < c.scene.lights.size(); ++l) {
        const std::string subject = fmt::format("lights[{}]", l);
        if (c.scene.lights[l].type == LightType::directional) {
            c.table.add({"light.directional", subject, Fidelity::exact,
                         "parallel light_source placed beyond the scene bounds, point_at along the "
                         "direction: L is the direction itself, no fade",
                         std::nullopt});
        } else {
            c.table.add({"light.point", subject, Fidelity::exact, "point light_source, colour Ip",
                         std::nullopt});
            c.table.add(fades[l].entry);
        }
    }
}

ShadowPlan plan_shadows(const scene::Scene& s, scene::ShadowMode mode) {
    ShadowPlan p;
    for (const scene::Light& l : s.lights) {
        const bool on = l.shadows && mode != scene::ShadowMode::none;
        p.shadowed.push_back(on);
        p.any_shadowed |= on;
        p.any_unshadowed |= !on;
    }
    return p;
}

void shadow_entries(Context& c, scene::ShadowMode mode) {
    if (c.shadows.any_shadowed)
        c.table.add(
            {"shadows", "",
             mode == scene::ShadowMode::map ? Fidelity::approximate : Fidelity::exact,
             std::string(mode == scene::ShadowMode::map
                             ? "native shadow maps against POV-Ray's shadow rays: they differ "
                               "by the map's resolution and bias near shadow edges; "
                             : "") +
                 "POV-Ray traces a shadow ray from the hit point and ignores occluders "
                 "within 1e-3 world units along L (SHADOW_TOLERANCE)",
             std::nullopt});
    if (c.shadows.two_passes())
        c.table.add(
            {"shadows.per_light", "", Fidelity::exact,
             "shadowed and unshadowed lights mixed: POV-Ray's no_shadow is per object, so "
             "two passes (SC_Pass 0: ambient + shadowed lights; 1: unshadowed lights, every "
             "object no_shadow) are rendered and summed",
             std::nullopt});
    else if (c.shadows.any_unshadowed && !c.scene.lights.empty())
        c.table.add({"shadows.off", "", Fidelity::exact,
                     "lights without shadows: every object no_shadow (a shadowless light would "
                     "also lose its highlights)",
                     std::nullopt});
}

void scene_entries(Context& c) {
    const scene::Scene& s = c.scene;
    if (s.depth_cue)
        c.table.add({"depth_cue", "", Fidelity::exact,
                     "top texture layer with emission 1 whose transmit is the depth-cue factor s "
                     "(a clamped planar view-depth function pigment), adc_bailout 0: t*I + "
                     "(1-t)*I_dc (docs/povray.md: layered textures)",
                     std::nullopt});
    if ((s.background > 0).any())
        c.table.add({"background", "", Fidelity::exact,
                     "background colour, no lighting or depth cue", std::nullopt});
    const ShapesUsed shapes = shapes_used(s);
    for (const auto& [name, count] : shapes.count) {
        const std::string how = name == "sphere"  ? "sphere primitive (double precision)"
                                : name == "plane" ? "polygon primitive, the square's four corners"
                                : name == "box"
                                    ? "box primitive"
                                    : "mesh2 in world space (single-precision vertices)";
        c.table.add({"shape." + name, fmt::format("{} object(s)", count), Fidelity::exact, how,
                     std::nullopt});
    }
    if (shapes.transformed)
        c.table.add(
            {"transform", "", Fidelity::exact,
             "primitives: the 4x3 matrix of world_from_object; meshes: vertices and normals "
             "transformed as native",
             std::nullopt});
    for (std::size_t i = 0; i < s.objects.size(); ++i)
        if (is_mesh_shape(s.objects[i].shape)) c.table.add(c.mesh_shading[i].entry);
}

}  // namespace

Context::Context(const scene::Scene& s, const ExportOptions& o) : scene(s), options(o) {
    table.renderer = "povray";
    bounds = object_bounds(s);
    all = scene_bounds(bounds);
    std::vector<FadeMapping> fade_maps;
    double light_reach = 0;  // Σ max_c(Ip)·max f_att over the geometry
    for (std::size_t l = 0; l < s.lights.size(); ++l) {
        const scene::Light& light = s.lights[l];
        FadeMapping m;
        double f_max = 1;
        if (light.type == LightType::point) {
            const DistanceRange reach = distance_range(bounds, light.position);
            m = map_attenuation(light.attenuation, reach, fmt::format("lights[{}]", l));
            f_max = max_attenuation(light.attenuation, reach);
        }
        fades.push_back(m.fade);
        fade_maps.push_back(std::move(m));
        light_reach += light.intensity.maxCoeff() * f_max;
    }
    for (std::size_t k = 0; k < s.materials.size(); ++k)
        finishes.push_back(
            map_finish(s.materials[k], light_reach, fmt::format("materials[{}]", k)));
    for (std::size_t i = 0; i < s.objects.size(); ++i) {
        const scene::Object& obj = s.objects[i];
        if (!is_mesh_shape(obj.shape)) {
            world_meshes.emplace_back();
            mesh_shading.emplace_back();
            continue;
        }
        world_meshes.push_back(scene::transformed(obj.mesh, obj.world_from_object));
        mesh_shading.push_back(
            map_mesh_shading(s, int(i), world_meshes.back(), requested_shading(s, obj, o.shading)));
    }
    const scene::ShadowMode mode = o.shadows.value_or(s.render.shadows);
    shadows = plan_shadows(s, mode);
    camera_entries(*this);
    material_entries(*this);
    light_entries(*this, fade_maps);
    shadow_entries(*this, mode);
    scene_entries(*this);
}

std::string texture_name(std::size_t material) {
    return fmt::format("SC_Material_{}", material);
}

}  // namespace shadecheck::exporters::povray
