#include "exporters/blender/exporter.h"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include "exporters/blender/fidelity_rows.h"
#include "exporters/blender/sphere_tessellation.h"
#include "exporters/povray/mesh_shading.h"
#include "renderer/illumination.h"
#include "scene/error.h"
#include "util/atomic_write.h"

namespace shadecheck::exporters::blender {

namespace {

using nlohmann::json;
constexpr double kPi = std::numbers::pi;

/// Blender is Z-up: (x, y, z)_blender = (x, −z, y)_scene, a rotation (no mirror).
Vec3 to_blender(const Vec3& v) {
    return {v.x(), -v.z(), v.y()};
}

void check_finite(double x, const std::string& what) {
    if (!std::isfinite(x))
        throw Error(fmt::format("Blender export: {}: expected a finite number, got {}", what, x));
}

json vec(const Vec3& v, const std::string& what) {
    for (int k = 0; k < 3; ++k) check_finite(v[k], what);
    return json::array({v.x(), v.y(), v.z()});
}

json colour(const Color& c) {
    return json::array({c[0], c[1], c[2]});
}

/// 4×4 row-major: columns x, y, z axes and the translation.
json matrix_world(const Vec3& x, const Vec3& y, const Vec3& z, const Vec3& t) {
    json rows = json::array();
    for (int r = 0; r < 3; ++r) rows.push_back(json::array({x[r], y[r], z[r], t[r]}));
    rows.push_back(json::array({0.0, 0.0, 0.0, 1.0}));
    return rows;
}

/// A Blender camera looks along its local −Z with +Y up.
json camera_json(const scene::Scene& s, double far) {
    const scene::Camera& c = s.camera;
    const Vec3 f = to_blender((c.look_at - c.position).normalized());
    const Vec3 right = f.cross(to_blender(c.up)).normalized();
    const Vec3 up = right.cross(f);
    // Cycles' first sample lands kCyclesSampleOffset px right of and above the
    // pixel centre (its filter table's even size); shift the view back by it.
    // With sensor_fit VERTICAL, Blender's shift is in units of the image
    // height (measured: with the larger side, a 41x33 image kept 1e-4 px).
    const double shift = -kCyclesSampleOffset / s.image.height;
    json j = {{"matrix_world", matrix_world(right, up, -f, to_blender(c.position))},
              {"shift_x", shift},
              {"shift_y", shift},
              {"clip_start", std::max(1e-6, far * 1e-7)},
              {"clip_end", std::max(1.0, far * 4)}};
    if (c.type == scene::CameraType::orthographic) {
        j["type"] = "ORTHO";
        j["ortho_height"] = c.height;
    } else {
        j["type"] = "PERSP";
        j["angle_y"] = c.fov_y_deg * kPi / 180;
    }
    return j;
}

json light_json(const scene::Light& l, bool shadows) {
    const double scale = l.intensity.maxCoeff();
    const Color rgb = scale > 0 ? Color(l.intensity / scale) : Color(Color::Ones());
    json j = {{"color", colour(rgb)}, {"cast_shadow", shadows}};
    if (l.type == scene::LightType::directional) {
        // Local −Z along the direction of travel.
        const Vec3 z = to_blender(-l.direction).normalized();
        const Vec3 helper = std::abs(z.z()) < 0.9 ? Vec3::UnitZ() : Vec3::UnitX();
        const Vec3 x = helper.cross(z).normalized();
        j["type"] = "SUN";
        j["strength"] = kPi * scale;  // pixel = Kd·S·cos/π
        j["toward"] = vec(z, "light direction");
        j["matrix_world"] = matrix_world(x, z.cross(x), z, Vec3::Zero());
        return j;
    }
    const Vec3 p = to_blender(l.position);
    j["type"] = "POINT";
    j["energy"] = 4 * kPi * kPi * scale;  // pixel = Kd·P·cos/(4π²d²)
    j["shading_point"] = vec(p, "light position");
    j["matrix_world"] = matrix_world(Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ(), p);
    const scene::Attenuation& a = l.attenuation;
    const char* model = a.model == scene::AttenuationModel::none             ? "none"
                        : a.model == scene::AttenuationModel::inverse_square ? "inverse_square"
                                                                             : "quadratic";
    j["falloff"] = {{"model", model}, {"c1", a.c1}, {"c2", a.c2}, {"c3", a.c3}};
    return j;
}

json material_json(const scene::Scene& s, const scene::Material& m) {
    return {{"scene_name", m.name},
            {"diffuse", colour(m.kd * m.Od)},
            {"specular", colour(m.ks * m.Os)},
            {"m", m.m},
            {"highlight", m.highlight == scene::Highlight::blinn ? "blinn" : "phong"},
            {"ambient", colour(renderer::ambient_term(s.ambient, m))}};
}

/// The mesh in Blender axes; smooth with its normals, or faceted.
json mesh_json(const scene::TriangleMesh& w, int material, bool smooth) {
    json v = json::array(), t = json::array(), n = json::array();
    for (const Vec3& p : w.positions)
        for (double x : vec(to_blender(p), "vertex")) v.push_back(x);
    for (const auto& tri : w.triangles)
        for (auto i : tri) t.push_back(i);
    if (smooth && w.has_vertex_normals())
        for (const Vec3& q : w.normals)
            for (double x : vec(to_blender(q), "normal")) n.push_back(x);
    // Material slots: the object's own, then each per-triangle one it uses.
    std::vector<int> slots_of = {material};
    json slots = json::array();
    if (!w.material_ids.empty())
        for (int id : w.material_ids) {
            const int g = id < 0 ? material : id;
            auto it = std::find(slots_of.begin(), slots_of.end(), g);
            if (it == slots_of.end()) it = slots_of.insert(slots_of.end(), g);
            slots.push_back(int(it - slots_of.begin()));
        }
    return {{"vertices", v},         {"triangles", t},
            {"normals", n},          {"smooth", smooth && w.has_vertex_normals()},
            {"materials", slots_of}, {"triangle_slots", slots}};
}

double farthest(const scene::Scene& s, const std::vector<scene::TriangleMesh>& meshes) {
    double far = 1;
    for (const auto& m : meshes)
        for (const Vec3& p : m.positions) far = std::max(far, (p - s.camera.position).norm());
    return far;
}

}  // namespace

Export export_scene(const scene::Scene& s, const ExportOptions& options) {
    Export e;
    e.name = s.name;
    e.width = s.image.width;
    e.height = s.image.height;
    const scene::ShadowMode mode = options.shadows.value_or(s.render.shadows);

    std::vector<scene::TriangleMesh> meshes;
    json objects = json::array();
    Rows rows(s, mode);
    for (std::size_t i = 0; i < s.objects.size(); ++i) {
        const scene::Object& o = s.objects[i];
        if (std::holds_alternative<scene::Sphere>(o.shape)) {
            SphereTessellation t = tessellate_sphere(s, int(i));
            rows.sphere(int(i), t);
            meshes.push_back(std::move(t.world));
            objects.push_back(mesh_json(meshes.back(), o.material, true));
            objects.back()["terminator_offset"] = kSphereTerminatorOffset;
            continue;
        }
        meshes.push_back(scene::transformed(o.mesh, o.world_from_object));
        bool smooth = false;
        if (!scene::is_analytic(o.shape)) {
            const scene::Shading mode_i = povray::requested_shading(s, o, options.shading);
            smooth = mode_i != scene::Shading::flat;
            rows.mesh(int(i), meshes.back(), mode_i);
        }
        objects.push_back(mesh_json(meshes.back(), o.material, smooth));
    }
    for (const auto& m : meshes) e.triangles += m.triangle_count();

    json lights = json::array();
    e.terms.push_back("ambient");
    for (std::size_t l = 0; l < s.lights.size(); ++l) {
        lights.push_back(
            light_json(s.lights[l], s.lights[l].shadows && mode != scene::ShadowMode::none));
        e.terms.push_back(fmt::format("lights[{}]", l));
    }
    json materials = json::array();
    for (const scene::Material& m : s.materials) materials.push_back(material_json(s, m));
    json depth_cue = nullptr;
    if (s.depth_cue)
        depth_cue = {{"near", s.depth_cue->near},
                     {"far", s.depth_cue->far},
                     {"s_near", s.depth_cue->s_near},
                     {"s_far", s.depth_cue->s_far},
                     {"color", colour(s.depth_cue->color)}};
    const json data = {{"format", "shadecheck-blender/1"},
                       {"exporter_version", kExporterVersion},
                       {"name", s.name},
                       {"axes", "blender (x, y, z) = scene (x, -z, y)"},
                       {"image", {{"width", s.image.width}, {"height", s.image.height}}},
                       {"camera", camera_json(s, farthest(s, meshes))},
                       {"background", colour(s.background)},
                       {"lights", lights},
                       {"materials", materials},
                       {"objects", objects},
                       {"depth_cue", depth_cue},
                       {"terms", e.terms}};
    e.data_json = data.dump();
    e.fidelity = rows.finish();
    return e;
}

ExportFiles write_export(const Export& e, const std::filesystem::path& dir) {
    create_output_folder(dir, "export");
    ExportFiles files{
        dir / (e.name + ".json"), dir / "driver.py", dir / (e.name + ".fidelity.json"), {}};
    write_text_atomically(files.data, e.data_json);
    write_text_atomically(files.driver, driver_source());
    write_text_atomically(files.fidelity, to_json(e.fidelity, e.name));
    return files;
}

}  // namespace shadecheck::exporters::blender
