#include "validate/coverage.h"

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <map>
#include <optional>
#include <set>

#include "renderer/illumination.h"
#include "renderer/raytrace/bvh.h"
#include "renderer/raytrace/ray_shadows.h"
#include "renderer/world.h"
#include "scene/error.h"
#include "scene/loader.h"
#include "util/atomic_write.h"

namespace shadecheck::validate {

namespace fs = std::filesystem;

const std::vector<FeatureInfo>& feature_vocabulary() {
    static const std::vector<FeatureInfo> v = {
        {"term.ambient", "Ia·ka·Od: a material with ka > 0 under a non-black ambient light"},
        {"term.lambert", "kd·Od·max(N·L, 0): a material with kd > 0 and a light"},
        {"term.phong", "ks·Os·max(R·V, 0)^m: a material with ks > 0, highlight phong, and a light"},
        {"term.blinn", "ks·Os·max(N·H, 0)^m: a material with ks > 0, highlight blinn, and a light"},
        {"material.coloured_specular", "a material with ks > 0 whose Os channels differ"},
        {"attenuation.none", "a point light with f_att = 1"},
        {"attenuation.inverse_square", "a point light with f_att = 1/d²"},
        {"attenuation.quadratic", "a point light with f_att = min(1/(c1 + c2·d + c3·d²), 1)"},
        {"attenuation.quadratic_clamp_acting",
         "the min(·, 1) acts: lit visible points closer to a quadratic light than where "
         "c1 + c2·d + c3·d² reaches 1"},
        {"light.directional", "a directional light (L constant, never attenuated)"},
        {"light.point", "a point light"},
        {"lights.multiple", "two or more lights: the sum over lights"},
        {"light.coloured", "a light whose Ip channels differ"},
        {"shadows", "visible lit-side points in the shadow of a shadow-casting light (S = 0)"},
        {"shadows.occluder_beyond_point_light",
         "lit visible points whose ray towards a shadow-casting point light hits something "
         "beyond the light (a shadow ray must stop at the light)"},
        {"shadows.multiple_lights", "visible shadows of two or more lights (S per light)"},
        {"shadows.mixed", "shadow-casting lights and lights without shadows in one scene"},
        {"shadows.map", "shadows rendered by the rasterizer's shadow maps (native.raster-map)"},
        {"depth_cue.before_near", "visible points with view depth < near (s = s_near)"},
        {"depth_cue.inside", "visible points with near <= view depth <= far (s interpolated)"},
        {"depth_cue.beyond_far", "visible points with view depth > far (s = s_far)"},
        {"shading.flat", "a mesh shaded flat (once per face)"},
        {"shading.gouraud", "a mesh shaded Gouraud (vertex colours interpolated)"},
        {"shading.phong", "a mesh shaded Phong (normals interpolated per pixel)"},
        {"shape.sphere", "an analytic sphere"},
        {"shape.plane", "a plane (a square)"},
        {"shape.box", "a box"},
        {"shape.mesh", "a triangle mesh: tessellated sphere, teapot or OBJ file"},
        {"transform", "an object with a non-identity transform"},
        {"camera.perspective", "a perspective camera"},
        {"camera.orthographic", "an orthographic camera"},
        {"background", "a non-black background seen by some pixel"},
        {"vsd.raytrace", "visible surfaces by ray casting (native.raytrace, the reference method)"},
        {"vsd.raster", "visible surfaces by the Z-buffer rasterizer (native.raster)"},
    };
    return v;
}

namespace {

using scene::AttenuationModel;
using scene::LightType;

/// Counts of what one pass of primary and shadow rays saw.
struct ScreenCounts {
    int background = 0;
    int before_near = 0, inside = 0, beyond_far = 0;
    std::vector<int> clamp_acting;  ///< per light
    std::vector<int> shadowed;      ///< per light
    std::vector<int> beyond_light;  ///< per light
};

bool casts(const scene::Scene& s, const scene::Light& l) {
    return l.shadows && s.render.shadows != scene::ShadowMode::none;
}

/// The unit geometric normal at a primary hit, facing the viewer.
Vec3 geometric_normal(const renderer::World& w, const renderer::SurfaceHit& hit, const Vec3& P,
                      const Vec3& V) {
    const renderer::PrimitiveRef ref = w.resolve(hit.primitive);
    const Vec3 N =
        ref.sphere ? ref.sphere->geometry.normal_at(P) : ref.mesh->face_normals[ref.triangle];
    return renderer::facing_viewer(N, V);
}

/// One light at one visible point: clamp, shadow and beyond-the-light counts.
void count_light(const renderer::World& w, const renderer::raytrace::Bvh& bvh, std::size_t l,
                 const Vec3& P, const Vec3& Ng, std::uint32_t primitive, double scale,
                 ScreenCounts& c) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const scene::Scene& s = w.scene();
    const scene::Light& light = s.lights[l];
    const renderer::LightVector lv = renderer::light_vector(light, P);
    if (!(Ng.dot(lv.L) > 0)) return;  // the light does not reach this side
    const scene::Attenuation& a = light.attenuation;
    if (light.type == LightType::point && a.model == AttenuationModel::quadratic &&
        a.c1 + a.c2 * lv.d + a.c3 * lv.d * lv.d < 1)
        ++c.clamp_acting[l];
    if (!casts(s, light)) return;
    // As renderer/raytrace/ray_shadows.cpp: offset origin, the own triangle skipped.
    const double eps = renderer::raytrace::kShadowOffset * scale;
    const Vec3 origin = P + eps * Ng;
    const std::uint32_t skip = primitive < w.triangle_count() ? primitive : renderer::kNoPrimitive;
    if (light.type == LightType::directional) {
        c.shadowed[l] += bvh.any_hit({origin, lv.L}, 0.0, kInf, skip);
        return;
    }
    const Vec3 to_light = light.position - origin;
    const double d = to_light.norm();
    if (!(d > 2 * eps)) return;
    const renderer::Ray ray{origin, to_light / d};
    if (bvh.any_hit(ray, 0.0, d - eps, skip))
        ++c.shadowed[l];
    else if (bvh.any_hit(ray, d + eps, kInf, skip))
        ++c.beyond_light[l];
}

ScreenCounts count_on_screen(const scene::Scene& s, const renderer::World& w) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    ScreenCounts c;
    c.clamp_acting.assign(s.lights.size(), 0);
    c.shadowed.assign(s.lights.size(), 0);
    c.beyond_light.assign(s.lights.size(), 0);
    const renderer::raytrace::Bvh bvh(w);
    const renderer::CameraModel& camera = w.camera();
    const Eigen::AlignedBox3d& box = w.bounds();
    const double radius = box.isEmpty() ? 1.0 : std::max(0.5 * box.diagonal().norm(), 1e-300);
    for (int j = 0; j < camera.height(); ++j)
        for (int i = 0; i < camera.width(); ++i) {
            const renderer::Ray ray = camera.ray(i + 0.5, j + 0.5);
            const double cos_axis = ray.d.dot(camera.forward());
            const auto hit = bvh.closest_hit(ray, camera.near() / cos_axis, kInf);
            if (!hit) {
                ++c.background;
                continue;
            }
            const Vec3 P = ray.o + hit->t * ray.d;
            const double z = hit->t * cos_axis;
            if (s.depth_cue) {
                if (z < s.depth_cue->near)
                    ++c.before_near;
                else if (z > s.depth_cue->far)
                    ++c.beyond_far;
                else
                    ++c.inside;
            }
            const Vec3 Ng = geometric_normal(w, *hit, P, camera.to_viewer(P));
            const double scale = std::max(P.cwiseAbs().maxCoeff(), radius);
            for (std::size_t l = 0; l < s.lights.size(); ++l)
                count_light(w, bvh, l, P, Ng, hit->primitive, scale, c);
        }
    return c;
}

bool coloured(const Color& c) {
    return c.maxCoeff() - c.minCoeff() > 1e-12 * c.maxCoeff();
}

int count_at_least(const std::vector<int>& v, int n) {
    return int(std::count_if(v.begin(), v.end(), [n](int x) { return x >= n; }));
}

}  // namespace

std::vector<std::string> scene_features(const scene::Scene& s) {
    std::set<std::string> f;
    const exporters::TermsUsed terms = exporters::terms_used(s);
    if (terms.ambient) f.insert("term.ambient");
    if (terms.diffuse) f.insert("term.lambert");
    if (terms.phong) f.insert("term.phong");
    if (terms.blinn) f.insert("term.blinn");
    for (const scene::Material& m : s.materials)
        if (m.ks > 0 && coloured(m.Os) && !s.lights.empty()) f.insert("material.coloured_specular");

    int lit = 0, shadowing = 0, unshadowed = 0;
    for (const scene::Light& l : s.lights) {
        lit += (l.intensity > 0).any();
        (casts(s, l) ? shadowing : unshadowed) += 1;
        if (coloured(l.intensity)) f.insert("light.coloured");
        if (l.type == LightType::directional) {
            f.insert("light.directional");
            continue;
        }
        f.insert("light.point");
        f.insert(l.attenuation.model == AttenuationModel::none ? "attenuation.none"
                 : l.attenuation.model == AttenuationModel::inverse_square
                     ? "attenuation.inverse_square"
                     : "attenuation.quadratic");
    }
    if (lit >= 2) f.insert("lights.multiple");
    if (shadowing > 0 && unshadowed > 0) f.insert("shadows.mixed");

    f.insert(s.camera.type == scene::CameraType::orthographic ? "camera.orthographic"
                                                              : "camera.perspective");
    for (const scene::Object& o : s.objects) {
        const std::string shape = scene::shape_name(o.shape);
        f.insert(shape == "sphere" || shape == "plane" || shape == "box"
                     ? "shape." + shape
                     : std::string("shape.mesh"));
        if (!o.world_from_object.matrix().isIdentity(0)) f.insert("transform");
    }
    if (s.objects.empty()) return {};  // nothing is drawn: nothing is exercised but the set-up

    f.insert("vsd.raytrace");
    f.insert("vsd.raster");
    const renderer::World w(s, s.render.shading);
    for (const renderer::MeshInstance& m : w.meshes())
        if (!m.analytic) f.insert(std::string("shading.") + scene::to_string(m.shading));

    const ScreenCounts c = count_on_screen(s, w);
    const int n = kMinFeaturePixels;
    if ((s.background > 0).any() && c.background >= n) f.insert("background");
    if (s.depth_cue) {
        if (c.before_near >= n) f.insert("depth_cue.before_near");
        if (c.inside >= n) f.insert("depth_cue.inside");
        if (c.beyond_far >= n) f.insert("depth_cue.beyond_far");
    }
    if (count_at_least(c.clamp_acting, n) > 0) f.insert("attenuation.quadratic_clamp_acting");
    const int shadows = count_at_least(c.shadowed, n);
    if (shadows > 0) f.insert({"shadows", "shadows.map"});
    if (shadows > 1) f.insert("shadows.multiple_lights");
    if (count_at_least(c.beyond_light, n) > 0) f.insert("shadows.occluder_beyond_point_light");

    std::vector<std::string> out;
    for (const FeatureInfo& v : feature_vocabulary())
        if (f.count(v.name)) out.emplace_back(v.name);
    return out;
}

std::vector<std::string> fidelity_tags_of(const std::string& feature) {
    static const std::map<std::string, std::vector<std::string>> tags = {
        {"term.ambient", {"ambient"}},
        {"term.lambert", {"diffuse"}},
        {"term.phong", {"specular.phong"}},
        {"term.blinn", {"specular.blinn"}},
        {"material.coloured_specular", {"specular_color", "specular.phong", "specular.blinn"}},
        {"attenuation.none", {"attenuation.none"}},
        {"attenuation.inverse_square", {"attenuation.inverse_square"}},
        {"attenuation.quadratic", {"attenuation.quadratic"}},
        {"attenuation.quadratic_clamp_acting", {"attenuation.quadratic"}},
        {"light.directional", {"light.directional"}},
        {"light.point", {"light.point"}},
        {"lights.multiple", {"lights.multiple", "light.point", "light.directional"}},
        {"light.coloured", {"light.point", "light.directional"}},
        {"shadows", {"shadows"}},
        {"shadows.occluder_beyond_point_light", {"shadows"}},
        {"shadows.multiple_lights", {"shadows", "shadows.per_light"}},
        {"shadows.mixed", {"shadows", "shadows.per_light", "shadows.off"}},
        {"depth_cue.before_near", {"depth_cue"}},
        {"depth_cue.inside", {"depth_cue"}},
        {"depth_cue.beyond_far", {"depth_cue"}},
        {"shading.flat", {"shading.flat"}},
        {"shading.gouraud", {"shading.gouraud"}},
        {"shading.phong", {"shading.phong"}},
        {"shape.sphere", {"shape.sphere"}},
        {"shape.plane", {"shape.plane"}},
        {"shape.box", {"shape.box"}},
        {"shape.mesh", {"shape.tessellated_sphere", "shape.teapot", "shape.mesh"}},
        {"transform", {"transform"}},
        {"camera.perspective", {"camera.perspective"}},
        {"camera.orthographic", {"camera.orthographic"}},
        {"background", {"background"}},
        {"vsd.raytrace",
         {"image", "camera.perspective", "camera.orthographic", "shape.sphere", "shape.plane",
          "shape.box", "shape.tessellated_sphere", "shape.teapot", "shape.mesh"}},
    };
    const auto it = tags.find(feature);
    return it == tags.end() ? std::vector<std::string>{} : it->second;
}

namespace {

constexpr const char* kNotCompared = "not checked: not compared: ";
constexpr const char* kUnsupported = "not checked: unsupported: ";
constexpr const char* kNoRow = "not checked: no fidelity row of ";
constexpr const char* kAsPhong =
    "not checked: Gouraud not checked by this renderer (it has no Gouraud; its meshes were "
    "compared as Phong)";

/// native.raytrace against another native method.
std::string native_status(const std::string& feature, const std::string& b) {
    const bool map = b == "native.raster-map";
    if (b != "native.raster" && !map)
        return std::string(kNotCompared) + "no fidelity table for " + b;
    // The shadow map against shadow rays, within the shadow-map tolerance.
    if (map && feature.rfind("shadows", 0) == 0) return "bound";
    const bool visibility = feature == "vsd.raster" || feature == "vsd.raytrace" ||
                            feature.rfind("shape.", 0) == 0 || feature.rfind("camera.", 0) == 0 ||
                            feature == "transform";
    if (visibility) return map ? "bound" : "exact";
    return std::string(kNotCompared) +
           "both methods shade their visibility data with the same shading code "
           "(renderer/surface_shader.h, renderer/illumination.h): only visibility" +
           (map ? " and shadows (map against rays)" : "") + " can differ";
}

std::string shorten(const std::string& s, std::size_t n = 160) {
    return s.size() <= n ? s : s.substr(0, n) + "…";
}

std::string reference_status(const std::string& feature, const exporters::FidelityTable& t,
                             bool compared_as_phong) {
    using exporters::Fidelity;
    if (feature == "vsd.raster" || feature == "shadows.map")
        return std::string(kNotCompared) + t.renderer +
               " is compared with native.raytrace (ray casting, shadow rays)";
    if (feature == "shading.gouraud" && compared_as_phong) return kAsPhong;
    const std::vector<std::string> tags = fidelity_tags_of(feature);
    std::vector<const exporters::FidelityEntry*> rows;
    for (const exporters::FidelityEntry& e : t.entries)
        if (std::find(tags.begin(), tags.end(), e.feature) != tags.end()) rows.push_back(&e);
    if (rows.empty()) return fmt::format("{}{} concerns it", kNoRow, t.renderer);
    for (const auto* e : rows)
        if (e->status == Fidelity::unsupported)
            return fmt::format("{}{} {}{}: {}", kUnsupported, t.renderer, e->feature,
                               e->subject.empty() ? "" : " " + e->subject, shorten(e->why));
    for (const auto* e : rows) {
        if (e->status != Fidelity::approximate) continue;
        if (feature == "attenuation.quadratic_clamp_acting")
            return fmt::format(
                "{}{}'s attenuation.quadratic row for {} is approximate: its bound covers the "
                "clamp's whole effect{}",
                kUnsupported, t.renderer, e->subject,
                t.renderer == "povray" ? " (POV-Ray has no min(.,1) clamp)" : "");
        return "bound";
    }
    return "exact";
}

}  // namespace

Json comparison_coverage(const std::vector<std::string>& features, const std::string& b,
                         const exporters::FidelityTable* table, bool compared_as_phong) {
    Json out = Json::object();
    const bool native = b.rfind("native.", 0) == 0;
    for (const std::string& f : features) {
        if (native || !table)
            out[f] = native_status(f, b);
        else
            out[f] = reference_status(f, *table, compared_as_phong);
    }
    return out;
}

bool status_means_supported(const std::string& status) {
    return status == "exact" || status == "bound" || status.rfind(kNoRow, 0) == 0;
}

namespace {

int rank(const std::string& status) {
    return status == "exact" ? 2 : status == "bound" ? 1 : 0;
}

/// The column a gating comparison fills: its B side when A is native, else its id.
std::string column_of(const ComparisonRecord& cmp) {
    return cmp.a.rfind("native.", 0) == 0 ? cmp.b : cmp.id;
}

/// How a comparison checked feature f, as comparison_coverage reported it; a
/// comparison that was SKIPPED or in ERROR checked nothing.
std::string status_of(const ComparisonRecord& cmp, const std::string& f) {
    if (cmp.verdict == Verdict::skipped || cmp.verdict == Verdict::error)
        return fmt::format("not checked: comparison {}: {}", to_string(cmp.verdict),
                           shorten(cmp.reason, 120));
    const Json& checked = cmp.features_checked;
    return checked.is_object()
               ? checked.value(f, std::string("not checked: not reported by the comparison"))
               : std::string("not checked: not reported by the comparison");
}

}  // namespace

Json coverage_table(const Results& results) {
    std::vector<std::string> columns = {"native.raster", "native.raster-map", "povray", "blender"};
    std::map<std::string, Json> cells;  // feature → {column → cell}
    std::map<std::string, std::vector<std::string>> exercised;
    std::set<std::string> supported;
    for (const ItemRecord& sc : results.scenes) {
        const std::vector<std::string> features = sc.features.value_or(std::vector<std::string>{});
        for (const std::string& f : features) exercised[f].push_back(sc.name);
        for (const ComparisonRecord& cmp : sc.comparisons) {
            if (!cmp.gating) continue;
            const std::string col = column_of(cmp);
            if (std::find(columns.begin(), columns.end(), col) == columns.end())
                columns.push_back(col);
            for (const std::string& f : features) {
                const std::string status = status_of(cmp, f);
                if (status_means_supported(status)) supported.insert(f);
                Json& cell = cells[f][col];
                if (cell.is_null() || rank(status) > rank(cell["status"].get<std::string>())) {
                    cell = {{"status", status}, {"scenes", Json::array()}};
                    if (rank(status) == 0) cell["reason"] = status;
                }
                if (rank(status) > 0 && rank(status) == rank(cell["status"].get<std::string>()))
                    cell["scenes"].push_back(sc.name);
            }
        }
    }
    Json table = {{"format", "shadecheck-coverage/1"}, {"columns", columns}};
    Json rows = Json::array(), unchecked = Json::array(), unexercised = Json::array();
    for (const FeatureInfo& v : feature_vocabulary()) {
        const auto it = exercised.find(v.name);
        if (it == exercised.end()) {
            unexercised.push_back(v.name);
            continue;
        }
        Json row = {{"feature", v.name}, {"meaning", v.meaning}, {"scenes", it->second}};
        Json rc = Json::object();
        bool any = false;
        for (const std::string& col : columns) {
            Json cell = cells[v.name].contains(col) ? cells[v.name][col]
                                                    : Json{{"status", "not checked: no comparison"},
                                                           {"scenes", Json::array()}};
            any |= rank(cell["status"].get<std::string>()) > 0;
            rc[col] = cell;
        }
        row["cells"] = rc;
        rows.push_back(row);
        if (!any && supported.count(v.name)) unchecked.push_back(v.name);
    }
    table["features"] = rows;
    table["supported_unchecked"] = unchecked;
    table["unexercised"] = unexercised;
    return table;
}

std::string coverage_markdown(const Json& table) {
    const std::vector<std::string> columns = table.at("columns").get<std::vector<std::string>>();
    std::string out = "| feature | scenes |";
    std::string rule = "|---|---|";
    for (const std::string& c : columns) out += " " + c + " |", rule += "---|";
    out += "\n" + rule + "\n";
    std::vector<std::string> notes;
    const auto note = [&](const std::string& reason) {
        auto it = std::find(notes.begin(), notes.end(), reason);
        if (it == notes.end()) it = notes.insert(notes.end(), reason);
        return int(it - notes.begin()) + 1;
    };
    for (const Json& row : table.at("features")) {
        out += fmt::format("| `{}` | {} |", row.at("feature").get<std::string>(),
                           row.at("scenes").size());
        for (const std::string& c : columns) {
            const Json& cell = row.at("cells").at(c);
            const std::string status = cell.at("status").get<std::string>();
            if (rank(status) > 0)
                out += fmt::format(" {} ({}) |", status, cell.at("scenes").size());
            else
                out += fmt::format(" — [{}] |", note(status));
        }
        out += "\n";
    }
    out +=
        "\n\"exact (n)\": held to exact thresholds in n scenes; \"bound (n)\": only within a "
        "declared bound; \"—\": not checked, for the reason in the note.\n\n";
    for (std::size_t k = 0; k < notes.size(); ++k) out += fmt::format("{}. {}\n", k + 1, notes[k]);
    const auto list = [](const Json& names) {
        std::string s;
        for (const Json& n : names) s += (s.empty() ? "`" : ", `") + n.get<std::string>() + "`";
        return s.empty() ? std::string("none") : s;
    };
    out += "\nFeatures some renderer supports that nothing checks: " +
           list(table.at("supported_unchecked")) + ".\n";
    out += "\nFeatures of the model no scene exercises: " + list(table.at("unexercised")) + ".\n";
    out += "\nWhat each feature means, and the scenes that exercise it:\n\n";
    for (const Json& row : table.at("features"))
        out += fmt::format("- `{}`: {}. {}\n", row.at("feature").get<std::string>(),
                           row.at("meaning").get<std::string>(), list(row.at("scenes")));
    return out;
}

void write_coverage(const Results& results, const fs::path& out) {
    write_text_atomically(out / "coverage.md", "# Coverage of the model\n\n" +
                                                   coverage_markdown(coverage_table(results)));
}

}  // namespace shadecheck::validate
