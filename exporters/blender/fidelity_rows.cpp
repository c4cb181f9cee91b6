#include "exporters/blender/fidelity_rows.h"

#include <fmt/format.h>

#include <cmath>
#include <map>

#include "exporters/blender/specular.h"
#include "exporters/povray/mesh_shading.h"

namespace shadecheck::exporters::blender {

namespace {

using scene::LightType;

/// "m=1: 2e-05, m=3: ..." for one highlight.
std::string residual_list(bool blinn) {
    std::string out;
    for (const SpecularResidual& r : kSpecularResidual)
        out +=
            fmt::format("{}m={}: {:.2g}", out.empty() ? "" : ", ", r.m, blinn ? r.blinn : r.phong);
    return out;
}

void camera_rows(const scene::Scene& s, FidelityTable& t) {
    const bool ortho = s.camera.type == scene::CameraType::orthographic;
    t.add({ortho ? "camera.orthographic" : "camera.perspective", "camera", Fidelity::exact,
           ortho ? "ORTHO camera, sensor_fit VERTICAL, ortho_scale = height"
                 : "PERSP camera, sensor_fit VERTICAL, angle_y = fov_y",
           std::nullopt});
    t.add({"image", "image", Fidelity::exact,
           "1 sample: Cycles' first sample lands 0.25/511 px right of and above the pixel "
           "centre (its filter table's even size), which a camera shift undoes; BOX filter; no bounces, denoising, adaptive sampling, clamping or "
           "light threshold; 32-bit float OpenEXR written scene-linear",
           std::nullopt});
}

void material_rows(const scene::Scene& s, FidelityTable& t) {
    const auto [ambient, diffuse, phong, blinn] = terms_used(s);
    if (ambient)
        t.add({"ambient", "", Fidelity::exact,
               "Emission closure Ia*ka*Od gated by Is Camera Ray, sample_as_light off, in the "
               "ambient pass only (world black to every other ray)",
               std::nullopt});
    if (diffuse)
        t.add({"diffuse", "", Fidelity::exact,
               "Diffuse BSDF, roughness 0 (Lambert, albedo/pi); the light factors below cancel "
               "the 1/pi",
               std::nullopt});
    for (const bool b : {false, true}) {
        if (!(b ? blinn : phong)) continue;
        t.add({b ? "specular.blinn" : "specular.phong", "", Fidelity::exact,
               fmt::format("the classical term in material nodes, not a Glossy fit: per light pass "
                           "the Diffuse BSDF colour is kd*Od + ks*Os*spec/(N.L) with spec = "
                           "max({},0)^m from the Geometry node, so Cycles' light evaluation gives "
                           "Ip*f_att*S*[kd*Od*(N.L) + ks*Os*spec] with shadows; measured "
                           "relative residual {}",
                           b ? "N.H" : "R.V", residual_list(b)),
               Bound{specular_residual(b), BoundKind::relative}});
    }
}

void light_rows(const scene::Scene& s, scene::ShadowMode mode, FidelityTable& t) {
    for (std::size_t l = 0; l < s.lights.size(); ++l) {
        const scene::Light& light = s.lights[l];
        const std::string subject = fmt::format("lights[{}]", l);
        if (light.type == LightType::directional) {
            t.add({"light.directional", subject, Fidelity::exact,
                   "SUN, angle 0, strength pi*max(Ip), colour Ip/max(Ip) (a sun of strength S "
                   "gives Kd*S*cos/pi)",
                   std::nullopt});
            continue;
        }
        t.add({"light.point", subject, Fidelity::exact,
               "POINT, radius 0, energy 4*pi^2*max(Ip), colour Ip/max(Ip) (energy P gives "
               "Kd*P*cos/(4*pi^2*d^2))",
               std::nullopt});
        const scene::Attenuation& a = light.attenuation;
        const char* how =
            a.model == scene::AttenuationModel::none ? "light node tree: Emission strength = Light "
                                                       "Falloff Constant (d^2), cancelling 1/d^2"
            : a.model == scene::AttenuationModel::inverse_square
                ? "Cycles' own 1/d^2 (no node tree)"
                : "light node tree: strength = min(d^2/(c1 + c2*d + c3*d^2), d^2) from Light "
                  "Falloff Linear (d) and Constant (d^2) and Math nodes";
        const char* tag = a.model == scene::AttenuationModel::none ? "attenuation.none"
                          : a.model == scene::AttenuationModel::inverse_square
                              ? "attenuation.inverse_square"
                              : "attenuation.quadratic";
        t.add({tag, subject, Fidelity::exact, how, std::nullopt});
    }
    if (s.lights.size() > 1)
        t.add({"lights.multiple", "", Fidelity::exact,
               "Cycles picks one light at random per sample: each light is rendered on its own "
               "in the same Blender process and the linear images are added",
               std::nullopt});
    bool any = false;
    for (const scene::Light& l : s.lights) any |= l.shadows && mode != scene::ShadowMode::none;
    if (any)
        t.add({"shadows", "",
               mode == scene::ShadowMode::map ? Fidelity::approximate : Fidelity::exact,
               std::string(mode == scene::ShadowMode::map
                               ? "native shadow maps against Cycles' shadow rays: they differ "
                                 "by the map's resolution and bias near shadow edges; "
                               : "") +
                   "cast_shadow per light, one shadow ray per light sample, shadow terminator "
                   "offsets 0 (spheres: see shape.sphere)",
               std::nullopt});
}

void scene_rows(const scene::Scene& s, FidelityTable& t) {
    if (s.depth_cue)
        t.add({"depth_cue", "", Fidelity::exact,
               "compositor on the Z pass (view-axis depth): s from Math nodes, clamped; "
               "I' = s*I on every term, (1-s)*I_dc added in the ambient term only; background "
               "(Z = 1e10) untouched",
               std::nullopt});
    if ((s.background > 0).any())
        t.add({"background", "", Fidelity::exact,
               "World Background colour, seen by camera rays in the ambient pass only",
               std::nullopt});
    std::map<std::string, int> shapes;
    bool transform = false;
    for (const scene::Object& o : s.objects) {
        ++shapes[scene::shape_name(o.shape)];
        transform |= !o.world_from_object.matrix().isIdentity(0);
    }
    for (const auto& [name, count] : shapes) {
        if (name == "sphere") continue;  // one row per sphere
        const std::string how = name == "plane" ? "two triangles, the square's corners"
                                : name == "box" ? "twelve triangles"
                                                : "triangle mesh in world space (single-precision "
                                                  "vertices in Blender)";
        t.add({"shape." + name, fmt::format("{} object(s)", count), Fidelity::exact, how,
               std::nullopt});
    }
    if (transform)
        t.add({"transform", "", Fidelity::exact,
               "vertices and normals transformed as native before export", std::nullopt});
}

}  // namespace

void Rows::sphere(int index, const SphereTessellation& t) {
    FidelityEntry e{
        "shape.sphere", fmt::format("objects[{}]", index), Fidelity::approximate,
        fmt::format("Blender has no analytic sphere: UV mesh {} rings x {} segments, "
                    "radial custom normals, every facet within {:.3g} world units "
                    "({:.3g} px <= {} px) inside the sphere; shadow_terminator_geometry_offset {} "
                    "keeps facets from shadowing their neighbours near the "
                    "terminator (not part of the bound)",
                    t.rings, t.segments, t.depth, t.depth_pixels, kSphereTolerancePixels,
                    kSphereTerminatorOffset),
        std::nullopt};
    if (t.shading_bound) {
        e.why += fmt::format(
            "; derived shading bound {:.3g} (absolute) where the native N.V >= {}: the shaded "
            "facet point lies <= depth/cos(a) along the ray from the true one",
            *t.shading_bound, kSphereMinCosine);
        e.bound = Bound{*t.shading_bound, BoundKind::absolute};
    } else {
        e.why += "; transform is not a similarity (an ellipsoid): no derived shading bound";
    }
    m_objects.push_back(std::move(e));
}

void Rows::mesh(int index, const scene::TriangleMesh& world, scene::Shading mode) {
    const std::string subject = fmt::format("objects[{}]", index);
    switch (mode) {
        case scene::Shading::flat: {
            const double bound = povray::flat_shading_bound(m_scene, index, world);
            FidelityEntry e{"shading.flat", subject,
                            bound == 0 ? Fidelity::exact : Fidelity::approximate,
                            "faceted mesh: Cycles evaluates the face normal per pixel, native flat "
                            "once per face at its centroid; they differ as L, V and f_att vary "
                            "across a face (bound from each face's bounding ball)",
                            Bound{bound, BoundKind::absolute}};
            if (!std::isfinite(bound)) {
                e.status = Fidelity::unsupported;
                e.bound.reset();
            }
            m_objects.push_back(std::move(e));
            return;
        }
        case scene::Shading::gouraud:
            m_objects.push_back({"shading.gouraud", subject, Fidelity::unsupported,
                                 "Cycles has no Gouraud shading: exported smooth (normals "
                                 "interpolated per pixel, Phong), which differs wherever lighting "
                                 "is not linear across a triangle",
                                 std::nullopt});
            return;
        case scene::Shading::automatic:
            m_objects.push_back({"shading.auto", subject, Fidelity::unsupported,
                                 "auto is decided per mesh by the native renderer at render time: "
                                 "exported smooth; compare with an explicit shading mode",
                                 std::nullopt});
            return;
        case scene::Shading::phong:
            break;
    }
    if (!world.has_vertex_normals()) {
        m_objects.push_back({"shading.phong", subject, Fidelity::exact,
                             "faceted mesh (no vertex normals): the face normal per pixel, as native",
                             std::nullopt});
        return;
    }
    // Measured, not derived (tests/blender, "smooth meshes"): the causes are
    // known but not separated, so the bound is the worst measured residual
    // rounded up, and a change that makes it grow fails that test.
    m_objects.push_back(
        {"shading.phong", subject, Fidelity::approximate,
         fmt::format("smooth mesh with custom split normals, interpolated barycentrically and "
                     "renormalised per pixel as native Phong, but: Blender stores a custom normal "
                     "as two 16-bit integers per corner (an angle in the corner's normal space, "
                     "BKE unit_float_to_short), vertices are single precision, and Cycles 3.4 "
                     "bends a normal towards the face where its reflection would go below the "
                     "surface (ensure_valid_reflection: grazing views, internal silhouettes). "
                     "Measured at 256x256 on interior pixels: tessellated-sphere-phong <= 1.7e-4, "
                     "teapot-phong <= 1.5e-2 (99.2% of pixels within 1e-4); bound {:g} absolute",
                     kSmoothMeshBound),
         Bound{kSmoothMeshBound, BoundKind::absolute}});
}

FidelityTable Rows::finish() const {
    FidelityTable t;
    t.renderer = "blender";
    camera_rows(m_scene, t);
    material_rows(m_scene, t);
    light_rows(m_scene, m_mode, t);
    scene_rows(m_scene, t);
    for (const FidelityEntry& e : m_objects) t.add(e);
    t.add({"output.precision", "", Fidelity::exact,
           "32-bit float OpenEXR per term, added in double and stored as float", std::nullopt});
    return t;
}

}  // namespace shadecheck::exporters::blender
