// Speed against accuracy (docs/design.md, "Principles"): for the tessellated sphere
// and the teapot, the error against the analytic (sphere) or finest (teapot)
// answer against render time, for flat / Gouraud / Phong × tessellation
// levels × raster / raytrace, with POV-Ray and Blender as points, and the
// Pareto front marked: the study's record. chart_svg.cpp draws it.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <span>

#include "scene/loader.h"
#include "scene/teapot.h"
#include "scene/tessellate.h"
#include "validate/run_context.h"

namespace shadecheck::validate {

namespace fs = std::filesystem;

namespace {

struct Study {
    std::string scene_file;  ///< the built-in scene it starts from
    std::vector<int> levels;
    std::string level_name, answer;
};

Study study(const std::string& name) {
    if (name == "tessellated-sphere")
        return {"tessellated-sphere-phong.json",
                {6, 12, 24, 48, 96},
                "segments",
                "the analytic sphere, ray traced (exact per pixel)"};
    return {"teapot-phong.json",
            {2, 4, 8, 16, 32},
            "subdivisions",
            "the teapot at 64 subdivisions, ray traced, Phong"};
}

/// The scene with its mesh at a tessellation level (0: the answer).
scene::Scene at_level(const scene::Scene& base, const std::string& name, int level) {
    scene::Scene s = base;
    scene::Object& o = s.objects.at(0);
    if (name == "tessellated-sphere") {
        auto ts = std::get<scene::TessellatedSphere>(o.shape);
        if (level == 0) {
            o.shape = scene::Sphere{ts.center, ts.radius};
            o.mesh = {};
        } else {
            ts.segments = level, ts.rings = std::max(2, level / 2);
            o.shape = ts;
            o.mesh = scene::uv_sphere_mesh(ts);
        }
    } else {
        const int n = level == 0 ? 64 : level;
        o.shape = scene::Teapot{n};
        o.mesh = scene::teapot_mesh(n);
    }
    return s;
}

/// GL's scene at one level of the study: its Gouraud of that mesh.
scene::Scene gl_scene(const scene::Scene& base, const std::string& name, int level) {
    scene::Scene s = at_level(base, name, level);
    s.objects[0].shading = scene::Shading::gouraud;
    return s;
}

double rmse(std::span<const float> a, std::span<const float> b) {
    double sum = 0;
    for (std::size_t k = 0; k < a.size(); ++k) sum += double(a[k] - b[k]) * double(a[k] - b[k]);
    return std::sqrt(sum / double(std::max<std::size_t>(1, a.size())));
}

double max_abs(std::span<const float> a, std::span<const float> b) {
    double m = 0;
    for (std::size_t k = 0; k < a.size(); ++k)
        m = std::max(m, std::abs(double(a[k]) - double(b[k])));
    return m;
}

/// Best of a few runs: render times of small images are noisy.
renderer::Render timed(const scene::Scene& s, const renderer::RenderOptions& o) {
    renderer::Render best = renderer::render(s, o);
    for (int k = 0; k < 2 && best.seconds < 0.2; ++k) {
        renderer::Render r = renderer::render(s, o);
        if (r.seconds < best.seconds) best = std::move(r);
    }
    return best;
}

/// GL's points: fixed-function GL renders per-vertex (Gouraud) lighting only,
/// so its point at each of the study's levels is its Gouraud of that mesh,
/// against the analytic answer of the scene it draws (the same answer, or of
/// the Blinn twin where R·V is the only feature GL lacks), with the worker's
/// drawing time. Where GL does not draw a level, its status and reason.
void gl_points(Context& c, ReferenceState& gl, const scene::Scene& base, const std::string& name,
               const Study& st, const renderer::Render& answer, Json& points) {
    std::optional<renderer::Render> blinn_answer;
    for (int level : st.levels) {
        c.progress(fmt::format("chart {}: gl gouraud {}", name, level));
        const scene::Scene s = gl_scene(base, name, level);
        const ReferenceOutcome o = reference_render(c, gl, s);
        if (!o.render || o.render->image.rgb.size() != answer.rgb.size()) {
            points.push_back({{"renderer", gl.ref->name()},
                              {"shading", "gouraud"},
                              {"level", level},
                              {"status", to_string(o.render ? RenderStatus::error : o.status)},
                              {"reason", o.render ? "image of another size" : o.reason}});
            continue;
        }
        const renderer::Render* truth = &answer;
        if (o.phong_as_blinn) {
            if (!blinn_answer) {
                scene::Scene twin = at_level(base, name, 0);
                for (scene::Material& m : twin.materials) m.highlight = scene::Highlight::blinn;
                renderer::RenderOptions ro;
                ro.method = scene::Method::raytrace;
                blinn_answer = renderer::render(twin, ro);
            }
            truth = &*blinn_answer;
        }
        const auto& img = o.render->image.rgb;
        points.push_back({{"renderer", gl.ref->name()},
                          {"method", "reference"},
                          {"shading", "gouraud"},
                          {"level", level},
                          {"triangles", s.objects[0].mesh.triangle_count()},
                          {"seconds", o.render->render_seconds > 0 ? o.render->render_seconds
                                                                   : o.render->seconds},
                          {"process_seconds", o.render->seconds},
                          {"answer", o.phong_as_blinn ? "the answer's Blinn twin (GL has no R·V)"
                                                      : "the answer"},
                          {"error_rmse", rmse(img, truth->rgb)},
                          {"error_max", max_abs(img, truth->rgb)}});
    }
}

void mark_pareto(Json& points) {
    for (Json& p : points) {
        bool dominated = false;
        for (const Json& q : points)
            if (&q != &p && q["seconds"].get<double>() <= p["seconds"].get<double>() &&
                q["error_rmse"].get<double>() <= p["error_rmse"].get<double>() &&
                (q["seconds"].get<double>() < p["seconds"].get<double>() ||
                 q["error_rmse"].get<double>() < p["error_rmse"].get<double>()))
                dominated = true;
        p["pareto"] = !dominated;
    }
}

/// The study's base scene, as the chart and the run's batches load it.
scene::Scene base_scene(const Context& c, const Study& st) {
    scene::Scene base = scene::load_scene(c.options.scenes_dir / st.scene_file);
    shrink(base, c.options.max_height);
    return base;
}

}  // namespace

std::vector<RendererScene> chart_reference_scenes(const Context& c, const std::string& name) {
    const Study st = study(name);
    std::vector<RendererScene> out;
    try {
        const scene::Scene base = base_scene(c, st);
        for (int level : st.levels) out.push_back({"gl", gl_scene(base, name, level)});
    } catch (const std::exception&) {
        return {};  // run_chart meets and reports the same error
    }
    return out;
}

Json run_chart(Context& c, const std::string& name) {
    const Study st = study(name);
    const scene::Scene base = base_scene(c, st);
    Json rec = {{"name", name},
                {"answer", st.answer},
                {"base_scene", base.name},
                {"width", base.image.width},
                {"height", base.image.height}};
    renderer::RenderOptions ro;
    ro.method = scene::Method::raytrace;
    const renderer::Render answer = renderer::render(at_level(base, name, 0), ro);
    Json points = Json::array();
    bool finite = true;
    std::map<std::string, std::vector<double>> phong_errors;
    for (const std::string method : {"raster", "raytrace"})
        for (const scene::Shading shading :
             {scene::Shading::flat, scene::Shading::gouraud, scene::Shading::phong})
            for (int level : st.levels) {
                c.progress(fmt::format("chart {}: {} {} {}", name, method,
                                       scene::to_string(shading), level));
                scene::Scene s = at_level(base, name, level);
                s.objects[0].shading = shading;
                ro.method = *scene::method_from_string(method);
                const renderer::Render r = timed(s, ro);
                const double e = rmse(r.rgb, answer.rgb);
                finite &= std::isfinite(e);
                if (shading == scene::Shading::phong) phong_errors[method].push_back(e);
                points.push_back({{"renderer", "native"},
                                  {"method", method},
                                  {"shading", scene::to_string(shading)},
                                  {"level", level},
                                  {"triangles", s.objects[0].mesh.triangle_count()},
                                  {"seconds", r.seconds},
                                  {"error_rmse", e},
                                  {"error_max", max_abs(r.rgb, answer.rgb)}});
            }
    // The references render the built-in scene itself (its own tessellation; cached with the
    // suite). GL lights vertices only: its points are its Gouraud at each level (below).
    for (ReferenceState& ref : c.references) {
        if (ref.ref->name() == "gl") continue;
        ReferenceOutcome o = reference_render(c, ref, base);
        if (!o.render) {
            points.push_back({{"renderer", ref.ref->name()},
                              {"status", to_string(o.status)},
                              {"reason", o.reason}});
            continue;
        }
        const auto& img = o.render->image.rgb;
        if (img.size() != answer.rgb.size()) continue;
        points.push_back({{"renderer", ref.ref->name()},
                          {"method", "reference"},
                          {"shading", "phong"},
                          {"level", base.objects[0].mesh.triangle_count()},
                          {"triangles", base.objects[0].mesh.triangle_count()},
                          {"seconds", o.render->render_seconds > 0 ? o.render->render_seconds
                                                                   : o.render->seconds},
                          {"process_seconds", o.render->seconds},
                          {"error_rmse", rmse(img, answer.rgb)},
                          {"error_max", max_abs(img, answer.rgb)}});
    }
    if (ReferenceState* gl = c.find("gl")) gl_points(c, *gl, base, name, st, answer, points);
    Json measured = Json::array();
    for (const Json& p : points)
        if (p.contains("seconds")) measured.push_back(p);
    mark_pareto(measured);
    rec["points"] = measured;
    rec["reference_status"] = Json::array();
    for (const Json& p : points)
        if (!p.contains("seconds")) rec["reference_status"].push_back(p);
    // Expectation (theory): Phong's error falls as the tessellation is refined, for both methods.
    bool converges = finite;
    std::string why;
    for (const auto& [method, errs] : phong_errors) {
        converges &= errs.back() < errs.front();
        why += fmt::format("{} phong: {:.3g} at {} {} -> {:.3g} at {}; ", method, errs.front(),
                           st.levels.front(), st.level_name, errs.back(), st.levels.back());
    }
    rec["verdict"] = to_string(converges ? Verdict::pass : Verdict::failure);
    rec["reason"] = why + (converges ? "error falls with tessellation as expected"
                                     : "error does not fall with tessellation");
    rec["svg"] = "chart-" + name + ".svg";
    rec["csv"] = "chart-" + name + ".csv";
    return rec;
}

}  // namespace shadecheck::validate
