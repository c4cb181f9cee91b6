// One scene of the suite: the native renders it validates, the references,
// the comparisons and the verdict of each renderer with its reason.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "compare/sha256.h"
#include "reference/linear_image.h"
#include "renderer/image_io.h"
#include "scene/error.h"
#include "scene/loader.h"
#include "validate/closed_form_shading.h"
#include "validate/context.h"
#include "validate/coverage.h"

namespace shadecheck::validate {

namespace fs = std::filesystem;

namespace {

/// Method agreement: raster and raytrace evaluate one equation, so interior
/// pixels agree to float rounding (tests/renderer/methods_agree_test.cpp),
/// except where a pixel center lies on an edge shared by two triangles of one
/// mesh and the methods pick different triangles (flat shading shows it):
/// 0.05% of the interior. On the edge band a pixel center near a silhouette
/// may see another object: 5% of the band (measured on the built-in suite at
/// full size: none).
GatePlan method_plan(const SubjectMaps& m) {
    return plan_uniform(1e-5, 1e-5, 0.05, 5.0, m, "method agreement (raster = raytrace)");
}

/// Shadow maps against shadow rays: a declared approximation. Texel-sized
/// offsets of the shadow boundary (edge band pixels) and bias-sized light
/// leaks; texel-sized boundary offsets reach interior pixels too: 0.5% of them.
/// The band: 5% of it (measured on the built-in suite at full size: at most
/// 0.5%, shadow-overlapping-lights).
GatePlan shadow_map_plan(const SubjectMaps& m) {
    return plan_uniform(1e-3, 0, 0.5, 5.0, m, "shadow map vs shadow rays (approximate)");
}

bool casts_shadows(const scene::Scene& s) {
    if (s.render.shadows == scene::ShadowMode::none) return false;
    return std::any_of(s.lights.begin(), s.lights.end(),
                       [](const scene::Light& l) { return l.shadows; });
}

struct Variant {
    std::string id;
    renderer::RenderOptions options;
};

/// raytrace (the reference method), raster, and raster with shadow maps when
/// the scene casts shadows; all with the scene's own shading.
std::vector<Variant> native_variants(const scene::Scene& s) {
    const scene::ShadowMode traced =
        s.render.shadows == scene::ShadowMode::map ? scene::ShadowMode::ray : s.render.shadows;
    std::vector<Variant> v;
    renderer::RenderOptions o;
    o.method = scene::Method::raytrace, o.shadows = traced;
    v.push_back({"native.raytrace", o});
    o.method = scene::Method::raster;
    v.push_back({"native.raster", o});
    if (casts_shadows(s)) {
        o.shadows = scene::ShadowMode::map;
        v.push_back({"native.raster-map", o});
    }
    return v;
}

std::string fidelity_reasons(const exporters::FidelityTable& t, exporters::Fidelity status) {
    std::string out;
    for (const auto* e : t.with(status))
        out += fmt::format("{}{}{}: {}", out.empty() ? "" : "; ", e->feature,
                           e->subject.empty() ? "" : " (" + e->subject + ")", e->why);
    return out;
}

Json fidelity_json(const exporters::FidelityTable& t, const std::string& scene) {
    return Json::parse(exporters::to_json(t, scene));
}

/// The scene with every Gouraud-shaded mesh shaded with Phong instead (what a
/// reference without Gouraud renders).
scene::Scene gouraud_as_phong(scene::Scene s) {
    for (scene::Object& o : s.objects)
        if (!scene::is_analytic(o.shape) &&
            o.shading.value_or(s.render.shading) == scene::Shading::gouraud)
            o.shading = scene::Shading::phong;
    return s;
}

double since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

void shrink(scene::Scene& s, int height) {
    if (height <= 0 || s.image.height <= height) return;
    const double f = double(height) / s.image.height;
    s.image.width = std::max(1, int(std::lround(s.image.width * f)));
    s.image.height = height;
}

ReferenceOutcome reference_render(Context& c, ReferenceState& r, const scene::Scene& s) {
    ReferenceOutcome out;
    if (!r.available) {
        out.status = "skipped", out.reason = r.ref->label() + " not available: " + r.reason;
        return out;
    }
    const auto t0 = std::chrono::steady_clock::now();
    try {
        Prepared p = r.ref->prepare(s);
        out.fidelity = p.fidelity;
        const auto unsupported = p.fidelity.with(exporters::Fidelity::unsupported);
        out.gouraud_as_phong =
            !unsupported.empty() &&
            std::all_of(unsupported.begin(), unsupported.end(),
                        [](const auto* e) { return e->feature == "shading.gouraud"; });
        if (!unsupported.empty() && !out.gouraud_as_phong) {
            out.status = "skipped";
            out.reason = "unsupported in " + r.ref->label() + ": " +
                         fidelity_reasons(p.fidelity, exporters::Fidelity::unsupported);
            return out;
        }
        if (out.gouraud_as_phong) {
            // What stands in for Gouraud is the reference's export of the meshes
            // shaded Phong: render that, and take the thresholds from its table.
            out.gouraud_reason = fidelity_reasons(p.fidelity, exporters::Fidelity::unsupported);
            p = r.ref->prepare(gouraud_as_phong(s));
        }
        // The export's fidelity table is hashed with its content: a cached render
        // is only used with the table it was judged by.
        const std::string hashed =
            p.content + "\n--fidelity--\n" + exporters::to_json(p.fidelity, s.name);
        const CacheKeyInputs key{r.ref->name(),
                                 r.version,
                                 r.ref->settings(),
                                 s.name,
                                 r.ref->exporter_version(),
                                 compare::sha256_bytes(hashed)};
        CacheLookup hit = c.cache.find(key);
        out.cache = hit.state;
        if (hit.state.rfind("corrupted", 0) == 0)
            c.warn(fmt::format("{}: {} cache entry {}", s.name, r.ref->label(), hit.state));
        if (hit.render) {
            out.render = std::move(hit.render);
        } else {
            c.progress(fmt::format("{}: rendering with {}", s.name, r.ref->label()));
            out.render = r.ref->render(p);
            try {
                c.cache.store(key, *out.render);
            } catch (const std::exception& e) {
                c.warn(fmt::format("{}: could not store the {} render in the cache: {}", s.name,
                                   r.ref->label(), e.what()));
            }
        }
        out.fidelity = out.render->fidelity;
        out.status = "ok";
    } catch (const std::exception& e) {
        out.status = "error";
        out.reason = r.ref->label() + " failed: " + e.what();
    }
    out.seconds = since(t0);
    return out;
}

namespace {

/// One scene's run: its steps share the renders made so far and the records.
struct SceneRun {
    SceneRun(Context& context, const scene::Scene& scene)
        : c(context), s(scene), dir("scenes/" + scene.name) {}
    Context& c;
    const scene::Scene& s;
    std::string dir;  ///< "scenes/NAME", relative to OUT
    Json renders = Json::array(), comparisons = Json::array();
    std::vector<std::pair<std::string, renderer::Render>> natives;
    const renderer::Render* raytrace = nullptr;  ///< natives' "native.raytrace", when it rendered
    std::string raytrace_error;                  ///< why it did not
    std::vector<float> ids;                      ///< object ids with edges marked
    SubjectMaps subjects;
    std::vector<int> reached;                    ///< lights whose reach is in subjects.reach
    std::vector<std::string> features;           ///< scene_features(s): what the scene exercises
    std::optional<renderer::Render> unshadowed;  ///< see unshadowed_native()

    /// The renderer under validation (options.native_render, else renderer::render).
    renderer::Render native(const scene::Scene& scene, const renderer::RenderOptions& o) const {
        return c.options.native_render ? c.options.native_render(scene, o)
                                       : renderer::render(scene, o);
    }
    void keep_exr(const renderer::Render& r, const std::string& id) const;
    void keep_exr(const reference::LinearImage& r, const std::string& id) const;
    void native_renders();
    void native_comparisons();
    void reference_comparison(ReferenceState& r, std::optional<renderer::Render>& as_phong,
                              std::vector<std::pair<std::string, ReferenceRender>>& refs);
    /// Native raytrace without shadows (rendered once, when the scene casts any).
    const renderer::Render* unshadowed_native();
    /// The closed-form flat and Gouraud checks of the modes the scene's meshes use.
    void closed_form_comparisons();
    void closed_form_comparison(ClosedFormShading& form, const renderer::Render& a,
                                const std::string& a_id);
    const SubjectMaps& subjects_for(const std::vector<const exporters::FidelityTable*>& tables);
    Json verdict() const;
};

void SceneRun::keep_exr(const renderer::Render& r, const std::string& id) const {
    if (!c.options.keep_exr) return;
    fs::create_directories(c.options.out / dir);
    renderer::write_exr(r, s.name, c.options.out / dir / (id + ".exr"));
}

void SceneRun::keep_exr(const reference::LinearImage& r, const std::string& id) const {
    if (!c.options.keep_exr) return;
    fs::create_directories(c.options.out / dir);
    reference::write_linear_exr(r, c.options.out / dir / (id + ".exr"));
}

void SceneRun::native_renders() {
    for (const Variant& v : native_variants(s)) {
        c.progress(fmt::format("{}: {}", s.name, v.id));
        Json r = {{"id", v.id},
                  {"renderer", "native"},
                  {"method", scene::to_string(*v.options.method)},
                  {"shading", scene::to_string(v.options.shading.value_or(s.render.shading))},
                  {"shadows", scene::to_string(*v.options.shadows)}};
        try {
            renderer::Render out = native(s, v.options);
            r["status"] = "ok";
            r["seconds"] = out.seconds;
            r["image"] = write_preview(c, to_image(out), dir + "/" + v.id + ".png");
            keep_exr(out, v.id);
            Json choices = Json::array();
            for (const auto& ch : out.choices)
                choices.push_back(ch.shape + ": " + scene::to_string(ch.used));
            r["shading_used"] = choices;
            r["warnings"] = out.warnings;
            natives.emplace_back(v.id, std::move(out));
        } catch (const std::exception& e) {
            r["status"] = "error";
            r["reason"] = e.what();
            if (v.id == "native.raytrace")
                raytrace_error = fmt::format("native.raytrace failed: {}", e.what());
            else
                comparisons.push_back(
                    skipped_comparison("native.raytrace--" + v.id, "native.raytrace", v.id, "ERROR",
                                       fmt::format("{} failed: {}", v.id, e.what())));
        }
        renders.push_back(r);
    }
    if (!natives.empty() && natives[0].first == "native.raytrace") raytrace = &natives[0].second;
    if (!raytrace) return;
    std::vector<std::uint32_t> shadowed;
    if (casts_shadows(s)) shadowed = shadow_signature(s);
    ids = edge_ids(*raytrace, shadowed.empty() ? nullptr : &shadowed);
    subjects.width = s.image.width, subjects.height = s.image.height;
    subjects.object_id.assign(raytrace->object_id.begin(), raytrace->object_id.end());
    subjects.materials_of_object = materials_of_objects(s);
    for (compare::Mask& m : compare::masks_from_object_id(ids, s.image.width, s.image.height))
        if (m.name == "silhouette") subjects.band = std::move(m.in);
}

const SubjectMaps& SceneRun::subjects_for(
    const std::vector<const exporters::FidelityTable*>& tables) {
    std::vector<int> missing;
    for (const int k : lights_named(tables))
        if (std::find(reached.begin(), reached.end(), k) == reached.end()) missing.push_back(k);
    if (!missing.empty()) {
        const std::vector<std::uint32_t> bits = light_reach(s, missing);
        if (subjects.reach.empty()) subjects.reach.assign(bits.size(), 0);
        for (std::size_t p = 0; p < bits.size(); ++p) subjects.reach[p] |= bits[p];
        reached.insert(reached.end(), missing.begin(), missing.end());
    }
    return subjects;
}

void SceneRun::native_comparisons() {
    for (std::size_t i = 0; raytrace && i < natives.size(); ++i) {
        const auto& [id, img] = natives[i];
        if (id == "native.raytrace") continue;
        const GatePlan plan =
            id == "native.raster-map" ? shadow_map_plan(subjects) : method_plan(subjects);
        Json rec =
            compare_record(c, "native.raytrace--" + id, "native.raytrace", to_image(*raytrace), id,
                           to_image(img), ids, plan, true, dir + "/native.raytrace--" + id);
        rec["features_checked"] = comparison_coverage(features, id, nullptr, false);
        comparisons.push_back(rec);
    }
    if (!raytrace)
        for (std::size_t i = 0; i < natives.size(); ++i)
            comparisons.push_back(skipped_comparison("native.raytrace--" + natives[i].first,
                                                     "native.raytrace", natives[i].first, "ERROR",
                                                     raytrace_error));
}

const renderer::Render* SceneRun::unshadowed_native() {
    if (!casts_shadows(s)) return raytrace;
    if (!unshadowed) {
        renderer::RenderOptions ro;
        ro.method = scene::Method::raytrace, ro.shadows = scene::ShadowMode::none;
        unshadowed = native(s, ro);
        renders.push_back({{"id", "native.raytrace-unshadowed"},
                           {"renderer", "native"},
                           {"method", "raytrace"},
                           {"shading", scene::to_string(s.render.shading)},
                           {"shadows", "none"},
                           {"status", "ok"},
                           {"seconds", unshadowed->seconds},
                           {"image", write_preview(c, to_image(*unshadowed),
                                                   dir + "/native.raytrace-unshadowed.png")}});
    }
    return &*unshadowed;
}

void SceneRun::closed_form_comparisons() {
    if (!raytrace) return;
    // The checks have no shadows: compare with a native render that has none either.
    const std::string a_id = casts_shadows(s) ? "native.raytrace-unshadowed" : "native.raytrace";
    std::vector<ClosedFormShading> forms;
    const renderer::Render* a = nullptr;
    try {
        forms = closed_form_shading(s);
        if (!forms.empty()) a = unshadowed_native();
    } catch (const std::exception& e) {
        comparisons.push_back(
            skipped_comparison("native.raytrace--closed-form", a_id, "closed-form", "ERROR",
                               fmt::format("the closed-form checks failed: {}", e.what())));
        return;
    }
    for (ClosedFormShading& g : forms) closed_form_comparison(g, *a, a_id);
}

void SceneRun::closed_form_comparison(ClosedFormShading& g, const renderer::Render& a,
                                      const std::string& a_id) {
    const std::string name = scene::to_string(g.mode),
                      Name = g.mode == scene::Shading::flat ? "Flat" : "Gouraud";
    const std::string id = "closed-form." + name, cid = "native.raytrace--" + id;
    std::size_t inside = 0;  // covered pixels off the edge band
    for (std::size_t p = 0; p < g.covered.size(); ++p) inside += g.covered[p] && !subjects.band[p];
    if (inside == 0) {
        comparisons.push_back(skipped_comparison(
            cid, a_id, id, "SKIPPED",
            g.pixels == 0
                ? fmt::format("no pixel of a {}-shaded mesh is visible: nothing to check", name)
                : fmt::format("all {} pixels of the {} meshes lie on the edge band: the image "
                              "is too small to check them",
                              g.pixels, name)));
        return;
    }
    fill_uncovered(g, a);
    renders.push_back({{"id", id},
                       {"renderer", "closed-form"},
                       {"method", "raytrace visibility"},
                       {"shading", name + " (from its definition)"},
                       {"status", "ok"},
                       {"pixels", g.pixels},
                       {"image", write_preview(c, g.image, dir + "/" + id + ".png")}});
    const GatePlan plan = plan_uniform(
        2e-5, 2e-5, 0, kBandPercentFidelity, subjects,
        fmt::format("closed-form {} (2e-5 absolute and relative on the {} meshes' pixels)", name,
                    name));
    Json rec = compare_record(c, cid, a_id, to_image(a), id, g.image, ids, plan, true,
                              dir + "/" + cid, &g.covered);
    rec["reason"] =
        fmt::format("{} meshes ({} pixels): ", Name, g.pixels) + rec.value("reason", "");
    // It checks how the mode places the equation (face centroid, vertex
    // normals, interpolation) and nothing else: the equation is the renderer's own.
    rec["features_checked"] = {{"shading." + name, "exact"}};
    comparisons.push_back(rec);
}

void SceneRun::reference_comparison(ReferenceState& r, std::optional<renderer::Render>& as_phong,
                                    std::vector<std::pair<std::string, ReferenceRender>>& refs) {
    const std::string id = r.ref->name();
    ReferenceOutcome o = reference_render(c, r, s);
    Json rr = {{"id", id}, {"renderer", id}, {"status", o.status}};
    if (!o.reason.empty()) rr["reason"] = o.reason;
    if (!o.cache.empty()) rr["cache"] = o.cache;
    if (!o.fidelity.entries.empty()) rr["fidelity"] = fidelity_json(o.fidelity, s.name);
    if (o.render) {
        rr["version"] = o.render->version;
        rr["seconds"] = o.render->seconds;
        rr["render_seconds"] = o.render->render_seconds;
        rr["image"] = write_preview(c, to_image(o.render->image), dir + "/" + id + ".png");
        keep_exr(o.render->image, id);
        Json terms = Json::array();
        for (std::size_t k = 0; k < o.render->terms.size(); ++k)
            terms.push_back(
                {{"name", o.render->terms[k].name},
                 {"image", write_preview(c, to_image(o.render->terms[k].image),
                                         fmt::format("{}/{}.term-{}.png", dir, id, k))}});
        rr["terms"] = terms;
    }
    renders.push_back(rr);
    const std::string cid = "native.raytrace--" + id;
    if (!o.render) {
        comparisons.push_back(skipped_comparison(
            cid, "native.raytrace", id, o.status == "error" ? "ERROR" : "SKIPPED", o.reason));
        return;
    }
    if (!raytrace) {
        comparisons.push_back(skipped_comparison(
            cid, "native.raytrace", id, c.native ? "ERROR" : "SKIPPED",
            c.native ? "no native raytrace render to compare with: " + raytrace_error
                     : "native is not in --renderers: nothing to compare with"));
        return;
    }
    if (o.render->image.width != s.image.width || o.render->image.height != s.image.height) {
        comparisons.push_back(skipped_comparison(
            cid, "native.raytrace", id, "ERROR",
            fmt::format("{} image is {}x{}, expected {}x{}", r.ref->label(), o.render->image.width,
                        o.render->image.height, s.image.width, s.image.height)));
        return;
    }
    // A = native (the subject; fidelity bounds are relative to native values), B = the reference.
    const renderer::Render* a = raytrace;
    std::string a_id = "native.raytrace", note;
    if (o.gouraud_as_phong) {
        if (!as_phong) {
            renderer::RenderOptions ro;
            ro.method = scene::Method::raytrace;
            ro.shadows = raytrace->shadows;
            as_phong = native(gouraud_as_phong(s), ro);
            Json nr = {{"id", "native.raytrace-as-phong"},
                       {"renderer", "native"},
                       {"method", "raytrace"},
                       {"shading", "phong (Gouraud meshes as Phong)"},
                       {"status", "ok"},
                       {"seconds", as_phong->seconds},
                       {"image", write_preview(c, to_image(*as_phong),
                                               dir + "/native.raytrace-as-phong.png")}};
            renders.insert(renders.begin() + std::ptrdiff_t(natives.size()), nr);
        }
        a = &*as_phong;
        a_id = "native.raytrace-as-phong";
        note = fmt::format(
            "Gouraud not checked by {} (it has no Gouraud: {}); its meshes are compared as Phong: ",
            r.ref->label(), o.gouraud_reason);
    }
    const std::vector<const exporters::FidelityTable*> tables = {&o.fidelity};
    const GatePlan plan = plan_from_fidelity(tables, subjects_for(tables), "fidelity: " + id);
    Json rec = compare_record(c, cid, a_id, to_image(*a), id, to_image(o.render->image), ids, plan,
                              true, dir + "/" + cid);
    if (!note.empty()) {
        rec["reason"] = note + rec.value("reason", "");
        rec["not_checked"] = Json::array({"shading.gouraud"});
    }
    rec["features_checked"] = comparison_coverage(features, id, &o.fidelity, o.gouraud_as_phong);
    comparisons.push_back(rec);
    refs.emplace_back(id, std::move(*o.render));
}

Json SceneRun::verdict() const {
    int failed = 0, errored = 0, passed = 0, skipped = 0;
    for (const Json& cmp : comparisons) {
        if (!cmp.value("gating", true)) continue;
        const std::string v = cmp.value("verdict", "");
        failed += v == "FAILURE", errored += v == "ERROR", skipped += v == "SKIPPED";
        passed += v == "PASS" || v == "WARNING";
    }
    return {{"verdict", errored  ? "ERROR"
                        : failed ? "FAILURE"
                        : passed ? "PASS"
                                 : "SKIPPED"},
            {"reason", fmt::format("{} passed, {} failed, {} errors, {} skipped", passed, failed,
                                   errored, skipped)}};
}

}  // namespace

Json run_scene(Context& c, const fs::path& file) {
    Json rec = {{"name", file.stem().string()}, {"file", file.filename().string()}};
    scene::Scene s;
    try {
        s = scene::load_scene(file);
        shrink(s, c.options.max_height);
    } catch (const std::exception& e) {
        rec["verdict"] = "ERROR";
        rec["reason"] = e.what();
        rec["renders"] = Json::array();
        rec["comparisons"] = Json::array();
        return rec;
    }
    rec["name"] = s.name;
    rec["validates"] = s.validates;
    rec["width"] = s.image.width, rec["height"] = s.image.height;
    rec["scene_sha256"] = compare::sha256_file(file);
    SceneRun run(c, s);
    try {
        run.features = scene_features(s);
    } catch (const std::exception& e) {
        c.warn(fmt::format("{}: could not tell the features it exercises: {}", s.name, e.what()));
    }
    rec["features"] = run.features;
    if (c.native) {
        run.native_renders();
        run.native_comparisons();
        run.closed_form_comparisons();
    }
    // References, each against native raytrace, then pairwise (informational).
    std::vector<std::pair<std::string, ReferenceRender>> refs;
    std::optional<renderer::Render> as_phong;
    for (ReferenceState& r : c.references) run.reference_comparison(r, as_phong, refs);
    for (std::size_t i = 0; i < refs.size(); ++i)
        for (std::size_t j = i + 1; j < refs.size(); ++j) {
            const std::vector<const exporters::FidelityTable*> tables = {&refs[i].second.fidelity,
                                                                         &refs[j].second.fidelity};
            const GatePlan plan = plan_from_fidelity(tables, run.subjects_for(tables),
                                                     "both references' bounds, per pixel");
            const std::string cid = refs[i].first + "--" + refs[j].first;
            run.comparisons.push_back(compare_record(
                c, cid, refs[i].first, to_image(refs[i].second.image), refs[j].first,
                to_image(refs[j].second.image), run.ids, plan, false, run.dir + "/" + cid));
        }
    rec["renders"] = run.renders;
    rec["comparisons"] = run.comparisons;
    rec.update(run.verdict());
    return rec;
}

}  // namespace shadecheck::validate
