#include "exporters/gl/exporter.h"

#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>

#include "exporters/blender/sphere_tessellation.h"
#include "exporters/povray/mesh_shading.h"
#include "renderer/illumination.h"
#include "scene/error.h"

namespace shadecheck::exporters::gl {

namespace {

/// Native's camera frame and extents (renderer/camera.cpp, the same steps).
struct EyeFrame {
    Vec3 position, forward, right, up;
    double half_w = 0, half_h = 0, near = 0;

    EyeFrame(const scene::Camera& camera, int width, int height) : position(camera.position) {
        const Vec3 view = camera.look_at - camera.position;
        forward = view.normalized();
        right = forward.cross(camera.up).normalized();
        up = right.cross(forward);
        const bool ortho = camera.type == scene::CameraType::orthographic;
        half_h = ortho ? 0.5 * camera.height
                       : std::tan(0.5 * camera.fov_y_deg * std::numbers::pi / 180.0);
        half_w = double(width) / double(height) * half_h;
        near = 1e-4 * view.norm();
    }
    /// GL eye space: x right, y up, z towards the viewer.
    Vec3 point(const Vec3& p) const {
        const Vec3 q = p - position;
        return {q.dot(right), q.dot(up), -q.dot(forward)};
    }
    Vec3 direction(const Vec3& d) const { return {d.dot(right), d.dot(up), -d.dot(forward)}; }
    double depth(const Vec3& p) const { return (p - position).dot(forward); }
};

std::array<float, 3> rgb(const Color& c) {
    return {float(c.x()), float(c.y()), float(c.z())};
}

/// Column-major; depth reversed (1 at `near`, 0 at infinity for perspective,
/// 0 at `far` for orthographic) for glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE).
std::array<float, 16> projection(const EyeFrame& f, bool ortho, double far) {
    std::array<double, 16> m{};
    m[0] = 1.0 / f.half_w;
    m[5] = 1.0 / f.half_h;
    if (ortho) {
        m[10] = 1.0 / (far - f.near);  // z_ndc = (far + z_e)/(far − near)
        m[14] = far / (far - f.near);
        m[15] = 1;
    } else {
        m[14] = f.near;  // z_clip = near, w_clip = −z_e: z_ndc = near/depth
        m[11] = -1;
    }
    std::array<float, 16> out{};
    for (int k = 0; k < 16; ++k) out[std::size_t(k)] = float(m[std::size_t(k)]);
    return out;
}

bool usable(const Vec3& n) {
    const double len = n.norm();
    return len > 0 && std::isfinite(len);
}

/// The native renderer's repair (renderer/world.cpp): zero or non-finite vertex
/// normals become the area-weighted mean of the adjacent face normals.
void repair_normals(scene::TriangleMesh& mesh) {
    if (!mesh.has_vertex_normals()) return;
    std::vector<Vec3> face_sum(mesh.positions.size(), Vec3::Zero());
    for (const auto& t : mesh.triangles) {
        const Vec3 &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
        if (!a.allFinite() || !b.allFinite() || !c.allFinite()) continue;
        const Vec3 n = (b - a).cross(c - a);
        if (usable(n))
            for (auto v : t) face_sum[v] += n;
    }
    for (std::size_t v = 0; v < mesh.normals.size(); ++v)
        if (!usable(mesh.normals[v]))
            mesh.normals[v] = usable(face_sum[v]) ? Vec3(face_sum[v].normalized()) : Vec3::UnitY();
}

Vec3 face_normal(const scene::TriangleMesh& m, const std::array<std::uint32_t, 3>& t) {
    return renderer::unit_or_zero(
        (m.positions[t[1]] - m.positions[t[0]]).cross(m.positions[t[2]] - m.positions[t[0]]));
}

void check_finite(double v, const std::string& what) {
    if (!std::isfinite(v))
        throw Error(fmt::format("GL export: {} is {}, expected a finite number", what, v));
}

/// How one object is drawn, and its fidelity row.
struct Mapping {
    bool flat = false;    ///< GL_FLAT with the face normal at every corner
    bool smooth = false;  ///< the vertex normals (Gouraud)
    FidelityEntry row;
};

bool all_lights_directional(const scene::Scene& s) {
    for (const auto& l : s.lights)
        if (l.type != scene::LightType::directional) return false;
    return true;
}

/// Per-pixel shading (native Phong, analytic shapes) is exact in GL only where
/// the equation is constant over each planar face: no light, or directional
/// lights only and no highlight that V could change (orthographic or ks = 0).
bool constant_per_face(const scene::Scene& s, const scene::Material& m) {
    if (s.lights.empty()) return true;
    if (!all_lights_directional(s)) return false;
    return s.camera.type == scene::CameraType::orthographic || m.ks == 0;
}

Mapping map_object(const scene::Scene& s, int index, const scene::TriangleMesh& world,
                   const ExportOptions& o) {
    const scene::Object& obj = s.objects[std::size_t(index)];
    const std::string subject = fmt::format("objects[{}]", index);
    const scene::Material& mat = s.materials[std::size_t(obj.material)];
    Mapping m;
    if (std::holds_alternative<scene::Sphere>(obj.shape)) {
        m.smooth = true;
        if (s.lights.empty())
            m.row = {"shape.sphere", subject, Fidelity::exact,
                     "no light: the sphere is its ambient term everywhere; tessellated within "
                     "0.05 px of the sphere (validate's edge band holds the silhouette)",
                     std::nullopt};
        else
            m.row = {"shape.sphere", subject, Fidelity::unsupported,
                     "native evaluates the analytic sphere per pixel; GL lights only the "
                     "vertices of a tessellation",
                     std::nullopt};
        return m;
    }
    if (scene::is_analytic(obj.shape)) {
        m.flat = true;
        const char* feature =
            std::holds_alternative<scene::Plane>(obj.shape) ? "shape.plane" : "shape.box";
        if (constant_per_face(s, mat))
            m.row = {feature, subject, Fidelity::exact,
                     "the equation is constant over each face (no point light, no highlight "
                     "that V changes): per vertex equals per pixel",
                     std::nullopt};
        else
            m.row = {feature, subject, Fidelity::unsupported,
                     "native evaluates planes and boxes per pixel; GL lights only their corners "
                     "(point lights or a perspective highlight vary across a face)",
                     std::nullopt};
        return m;
    }
    switch (povray::requested_shading(s, obj, o.shading)) {
        case scene::Shading::gouraud:
            m.smooth = true;
            m.row = {"shading.gouraud", subject, Fidelity::exact,
                     "per-vertex lighting, colours interpolated perspective-correctly, the seen "
                     "side's normals (GL_LIGHT_MODEL_TWO_SIDE: the window winding is the sign "
                     "of Ng·V) as native; single precision: 1e-5 relative on 99.5% of interior "
                     "pixels, 5e-5 on the rest; not tight: 2e-4 covers a pixel centre within "
                     "GL's 1/256-pixel vertex snap of an edge that GL gives to the neighbouring "
                     "triangle, off by the colour gradient's jump across the edge times that "
                     "distance (scene-dependent; 1.4e-4 measured on the teapot)",
                     Bound{kMeshResidual, BoundKind::relative}};
            break;
        case scene::Shading::flat: {
            m.flat = true;
            const double bound = povray::flat_shading_bound(s, index, world);
            if (bound == 0)
                m.row = {"shading.flat", subject, Fidelity::exact,
                         "directional lights and an orthographic camera: the face's colour is "
                         "the same at the provoking vertex as at the centroid",
                         Bound{kMeshResidual, BoundKind::relative}};
            else
                m.row = {"shading.flat", subject, Fidelity::approximate,
                         "GL_FLAT lights the provoking (last) vertex, native the centroid: "
                         "bounded by the equation's change over the face's bounding ball "
                         "(L, V and f_att turning; povray::flat_shading_bound)",
                         Bound{bound, BoundKind::absolute}};
            break;
        }
        case scene::Shading::phong:
            m.smooth = true;
            if (constant_per_face(s, mat) && world.normals.empty())
                m.row = {"shading.phong", subject, Fidelity::exact,
                         "the equation is constant over each face", std::nullopt};
            else
                m.row = {"shading.phong", subject, Fidelity::unsupported,
                         "per-pixel (Phong) shading: fixed-function GL lights vertices only",
                         std::nullopt};
            break;
        case scene::Shading::automatic:
            m.smooth = true;
            m.row = {"shading.auto", subject, Fidelity::unsupported,
                     "the native renderer chooses per mesh at render time; compare with an "
                     "explicit --shading",
                     std::nullopt};
            break;
    }
    return m;
}

/// The attenuation rows: exact for none and inverse_square; quadratic exact
/// where its min(·, 1) clamp acts at no vertex (GL has no clamp; it lights
/// vertices only, so the vertices are where the clamp matters), else GL is
/// brighter by at most the relative 1/den − 1 at the nearest vertex.
void attenuation_rows(const scene::Scene& s, const std::vector<Vec3>& world_vertices,
                      FidelityTable& t) {
    for (std::size_t k = 0; k < s.lights.size(); ++k) {
        const scene::Light& l = s.lights[k];
        const std::string subject = fmt::format("lights[{}]", k);
        if (l.type == scene::LightType::directional) {
            t.add({"light.directional", subject, Fidelity::exact,
                   "w = 0: GL_POSITION is the direction towards the light, never attenuated",
                   std::nullopt});
            continue;
        }
        t.add({"light.point", subject, Fidelity::exact, "GL_POSITION in eye space, w = 1",
               std::nullopt});
        const auto& a = l.attenuation;
        switch (a.model) {
            case scene::AttenuationModel::none:
                t.add({"attenuation.none", subject, Fidelity::exact, "kc = 1", std::nullopt});
                break;
            case scene::AttenuationModel::inverse_square:
                t.add({"attenuation.inverse_square", subject, Fidelity::exact, "kq = 1",
                       std::nullopt});
                break;
            case scene::AttenuationModel::quadratic: {
                double least = std::numeric_limits<double>::infinity();
                for (const Vec3& p : world_vertices) {
                    const double d = (l.position - p).norm();
                    least = std::min(least, a.c1 + a.c2 * d + a.c3 * d * d);
                }
                if (least >= 1)
                    t.add({"attenuation.quadratic", subject, Fidelity::exact,
                           fmt::format("kc, kl, kq = c1, c2, c3; the min(·, 1) clamp acts at no "
                                       "vertex (least denominator {:.4g})",
                                       least),
                           std::nullopt});
                else if (least > 0)
                    t.add({"attenuation.quadratic", subject, Fidelity::approximate,
                           fmt::format("the min(·, 1) clamp acts at some vertex and GL has none: "
                                       "brighter by at most 1/{:.4g} − 1 relative (the least "
                                       "denominator over the vertices)",
                                       least),
                           Bound{1.0 / least - 1.0, BoundKind::relative}});
                else
                    t.add({"attenuation.quadratic", subject, Fidelity::unsupported,
                           "the denominator reaches 0 at a vertex: GL's factor is unbounded",
                           std::nullopt});
                break;
            }
        }
    }
}

void material_rows(const scene::Scene& s, const std::vector<bool>& drawn, FidelityTable& t) {
    std::vector<bool> used(s.materials.size(), false);
    for (std::size_t i = 0; i < s.objects.size(); ++i)
        if (drawn[i]) used[std::size_t(s.objects[i].material)] = true;
    for (const auto& o : s.objects)
        for (int id : o.mesh.material_ids)
            if (id >= 0) used[std::size_t(id)] = true;
    for (std::size_t k = 0; k < s.materials.size(); ++k) {
        const scene::Material& m = s.materials[k];
        if (!used[k] || m.ks == 0 || s.lights.empty()) continue;
        const std::string subject = fmt::format("materials[{}]", k);
        if (m.highlight == scene::Highlight::phong)
            t.add({"specular.phong", subject, Fidelity::unsupported,
                   "fixed-function GL has only Blinn's (N·H)^s, no R·V", std::nullopt});
        else if (m.m > kMaxShininess)
            t.add({"specular.blinn", subject, Fidelity::unsupported,
                   fmt::format("m = {:g} > 128, the largest GL_SHININESS", m.m), std::nullopt});
        else
            t.add({"specular.blinn", subject, Fidelity::exact,
                   "GL_SHININESS = m, GL_SPECULAR = ks·Os per channel; H = (L + V)/|L + V| with "
                   "GL_LIGHT_MODEL_LOCAL_VIEWER for a perspective camera",
                   std::nullopt});
    }
}

/// Whether a light casts shadows in this render (as the native renderer decides).
bool casts_shadows(const scene::Scene& s, const ExportOptions& o) {
    const scene::ShadowMode mode = o.shadows.value_or(s.render.shadows);
    if (mode == scene::ShadowMode::none) return false;
    for (const auto& l : s.lights)
        if (l.shadows) return true;
    return false;
}

void put(std::string& out, const void* p, std::size_t n) {
    out.append(static_cast<const char*>(p), n);
}
void put_i32(std::string& out, std::int32_t v) {
    put(out, &v, 4);
}
void put_f32s(std::string& out, const float* v, std::size_t n) {
    put(out, v, 4 * n);
}

}  // namespace

int Export::passes() const {
    return std::max(1, int((lights.size() + kLightsPerPass - 1) / kLightsPerPass));
}

std::string Export::serialize() const {
    std::string out;
    put(out, kInputMagic, 8);
    put_i32(out, width);
    put_i32(out, height);
    put_i32(out, orthographic ? 1 : 0);
    put_f32s(out, projection.data(), 16);
    put_f32s(out, global_ambient.data(), 3);
    put_i32(out, std::int32_t(lights.size()));
    for (const GlLight& l : lights) {
        put_f32s(out, l.position.data(), 4);
        put_f32s(out, l.color.data(), 3);
        put_f32s(out, l.attenuation.data(), 3);
    }
    put_i32(out, depth_cue ? 1 : 0);
    const float fog[2] = {depth_cue ? float(depth_cue->near) : 0.f,
                          depth_cue ? float(depth_cue->far) : 1.f};
    put_f32s(out, fog, 2);
    put_i32(out, std::int32_t(batches.size()));
    for (const GlBatch& b : batches) {
        put_i32(out, std::int32_t(b.first));
        put_i32(out, std::int32_t(b.count));
        put_i32(out, b.flat ? 1 : 0);
        put_f32s(out, b.ambient.data(), 3);
        put_f32s(out, b.diffuse.data(), 3);
        put_f32s(out, b.specular.data(), 3);
        put_f32s(out, &b.shininess, 1);
        put_f32s(out, &b.object_id, 1);
    }
    put_i32(out, std::int32_t(positions.size() / 3));
    put_f32s(out, positions.data(), positions.size());
    put_f32s(out, normals.data(), normals.size());
    return out;
}

Export export_scene(const scene::Scene& s, const ExportOptions& o) {
    Export e;
    e.name = s.name;
    e.width = s.image.width;
    e.height = s.image.height;
    e.orthographic = s.camera.type == scene::CameraType::orthographic;
    e.fidelity.renderer = "gl";
    e.background = s.background;
    e.depth_cue = s.depth_cue;
    const EyeFrame f(s.camera, e.width, e.height);
    e.global_ambient = rgb(s.ambient);
    auto& T = e.fidelity;
    T.add({e.orthographic ? "camera.orthographic" : "camera.perspective", "", Fidelity::exact,
           "native's frame and half extents as the projection; one sample at each pixel "
           "centre, rows flipped on read-back",
           std::nullopt});

    std::vector<Vec3> world_vertices;  // every vertex drawn, for the attenuation rows
    std::vector<bool> drawn(s.objects.size(), false);
    double max_depth = f.near;
    for (std::size_t i = 0; i < s.objects.size(); ++i) {
        const scene::Object& obj = s.objects[i];
        scene::TriangleMesh world;
        if (std::holds_alternative<scene::Sphere>(obj.shape))
            world = blender::tessellate_sphere(s, int(i)).world;
        else
            world = scene::transformed(obj.mesh, obj.world_from_object);
        repair_normals(world);
        const Mapping m = map_object(s, int(i), world, o);
        T.add(m.row);
        drawn[i] = true;
        const bool smooth = m.smooth && world.has_vertex_normals();
        for (std::size_t t = 0; t < world.triangles.size(); ++t) {
            const auto& tri = world.triangles[t];
            const Vec3 &a = world.positions[tri[0]], &b = world.positions[tri[1]],
                       &c = world.positions[tri[2]];
            if (!a.allFinite() || !b.allFinite() || !c.allFinite()) continue;
            const int mat_id = world.material_ids.empty() || world.material_ids[t] < 0
                                   ? obj.material
                                   : world.material_ids[t];
            const scene::Material& mat = s.materials[std::size_t(mat_id)];
            const float id = float(i + 1);
            if (e.batches.empty() || e.batches.back().object_id != id ||
                e.batches.back().flat != m.flat ||
                e.batches.back().diffuse != rgb(mat.kd * mat.Od) ||
                e.batches.back().ambient != rgb(mat.ka * mat.Od) ||
                e.batches.back().specular != rgb(mat.ks * mat.Os) ||
                e.batches.back().shininess != float(std::min(mat.m, kMaxShininess))) {
                GlBatch batch;
                batch.first = std::uint32_t(e.positions.size() / 3);
                batch.flat = m.flat;
                batch.ambient = rgb(mat.ka * mat.Od);
                batch.diffuse = rgb(mat.kd * mat.Od);
                batch.specular = rgb(mat.ks * mat.Os);
                batch.shininess = float(std::min(mat.m, kMaxShininess));
                batch.object_id = id;
                e.batches.push_back(batch);
            }
            const Vec3 Ng = face_normal(world, tri);
            for (int k = 0; k < 3; ++k) {
                const Vec3& p = world.positions[tri[std::size_t(k)]];
                const Vec3 n = smooth ? world.normals[tri[std::size_t(k)]] : Ng;
                const Vec3 pe = f.point(p), ne = f.direction(renderer::unit_or_zero(n));
                for (int axis = 0; axis < 3; ++axis) {
                    e.positions.push_back(float(pe[axis]));
                    e.normals.push_back(float(ne[axis]));
                }
                world_vertices.push_back(p);
                max_depth = std::max(max_depth, f.depth(p));
            }
            e.batches.back().count += 3;
        }
    }
    for (std::size_t k = 0; k < s.lights.size(); ++k) {
        const scene::Light& l = s.lights[k];
        GlLight g;
        const std::string what = fmt::format("lights[{}]", k);
        if (l.type == scene::LightType::directional) {
            const Vec3 d = f.direction(-l.direction);
            g.position = {float(d.x()), float(d.y()), float(d.z()), 0.f};
        } else {
            const Vec3 p = f.point(l.position);
            for (int c = 0; c < 3; ++c) check_finite(p[c], what + ".position");
            g.position = {float(p.x()), float(p.y()), float(p.z()), 1.f};
            if (l.attenuation.model == scene::AttenuationModel::inverse_square)
                g.attenuation = {0.f, 0.f, 1.f};
            else if (l.attenuation.model == scene::AttenuationModel::quadratic)
                g.attenuation = {float(l.attenuation.c1), float(l.attenuation.c2),
                                 float(l.attenuation.c3)};
        }
        g.color = rgb(l.intensity);
        e.lights.push_back(g);
    }
    e.projection = projection(f, e.orthographic, 2 * max_depth + 1);
    for (float v : e.projection) check_finite(v, "the projection");

    const TermsUsed terms = terms_used(s);
    if (terms.ambient)
        T.add({"ambient", "", Fidelity::exact,
               "GL_LIGHT_MODEL_AMBIENT = Ia (first pass only) × GL_AMBIENT = ka·Od", std::nullopt});
    if (terms.diffuse)
        T.add({"diffuse", "", Fidelity::exact, "GL_DIFFUSE = Ip (light) × kd·Od (material)",
               std::nullopt});
    material_rows(s, drawn, T);
    attenuation_rows(s, world_vertices, T);
    if (s.lights.size() > 1)
        T.add({"lights.multiple", "", Fidelity::exact,
               fmt::format("{} light(s) in {} additive pass(es) of at most {}, summed in double",
                           s.lights.size(), e.passes(), kLightsPerPass),
               std::nullopt});
    if (casts_shadows(s, o))
        T.add({"shadows", "", Fidelity::unsupported,
               "fixed-function GL has no shadows (render with --shadows none to compare the "
               "unshadowed scene)",
               std::nullopt});
    if (s.depth_cue)
        T.add({"depth_cue", "", Fidelity::exact,
               "GL's linear fog factor f = (far − z)/(far − near), clamped, at the view depth z "
               "GL interpolates per pixel (a pass of its own): s = s_far + (s_near − s_far)·f, "
               "I' = s·I + (1 − s)·I_dc, combined in double",
               std::nullopt});
    if ((s.background != 0).any())
        T.add(
            {"background", "", Fidelity::exact, "where the id pass found no object", std::nullopt});
    T.add({"output.precision", "", Fidelity::exact,
           "GL_RGBA32F colour buffer, no clamping (glClampColor off for vertex, fragment and "
           "read colours); single-precision lighting",
           Bound{kFloatResidual, BoundKind::relative}});
    return e;
}

}  // namespace shadecheck::exporters::gl
