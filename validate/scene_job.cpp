// One scene of the suite: the native renders it validates, the references,
// the comparisons and the verdict of each renderer with its reason.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <tuple>

#include "compare/sha256.h"
#include "reference/linear_image.h"
#include "renderer/image_io.h"
#include "scene/error.h"
#include "scene/loader.h"
#include "validate/closed_form_shading.h"
#include "validate/coverage.h"
#include "validate/diagnose.h"
#include "validate/records.h"
#include "validate/run_context.h"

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

/// The native methods a scene is validated with. Raytrace is the reference
/// method: the other two, the closed-form checks and the references are
/// compared with it.
enum class NativeMethod { raytrace, raster, raster_map };

/// The render's id in the results ("native.raytrace", ...).
std::string native_id(NativeMethod m) {
    switch (m) {
        case NativeMethod::raytrace:
            return "native.raytrace";
        case NativeMethod::raster:
            return "native.raster";
        case NativeMethod::raster_map:
            return "native.raster-map";
    }
    return "native.?";
}

/// The renders made beside the methods: native raytrace without shadows (for
/// the closed-form checks) and with Gouraud meshes as Phong (for a reference
/// without Gouraud).
constexpr const char* kUnshadowedId = "native.raytrace-unshadowed";
constexpr const char* kAsPhongId = "native.raytrace-as-phong";
constexpr const char* kAsBlinnId = "native.raytrace-as-blinn";

struct Variant {
    NativeMethod method;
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
    v.push_back({NativeMethod::raytrace, o});
    o.method = scene::Method::raster;
    v.push_back({NativeMethod::raster, o});
    if (casts_shadows(s)) {
        o.shadows = scene::ShadowMode::map;
        v.push_back({NativeMethod::raster_map, o});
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

/// The scene with every Phong (R·V) highlight made Blinn (N·H): what a
/// reference without R·V renders (GL), compared with native's render of it.
scene::Scene phong_as_blinn(scene::Scene s) {
    for (scene::Material& m : s.materials) m.highlight = scene::Highlight::blinn;
    return s;
}

bool only_feature(const std::vector<const exporters::FidelityEntry*>& rows, const char* feature) {
    return !rows.empty() && std::all_of(rows.begin(), rows.end(),
                                        [&](const auto* e) { return e->feature == feature; });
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

ReferencePlan plan_reference(const ReferenceState& r, const scene::Scene& s) {
    ReferencePlan plan;
    ReferenceOutcome& out = plan.out;
    Prepared p = r.ref->prepare(s);
    out.fidelity = p.fidelity;
    const auto unsupported = p.fidelity.with(exporters::Fidelity::unsupported);
    out.gouraud_as_phong = !unsupported.empty() &&
                           std::all_of(unsupported.begin(), unsupported.end(), [](const auto* e) {
                               return e->feature == "shading.gouraud";
                           });
    out.phong_as_blinn = only_feature(unsupported, "specular.phong");
    if (!unsupported.empty() && !out.gouraud_as_phong && !out.phong_as_blinn) {
        out.status = RenderStatus::skipped;
        out.reason = "unsupported in " + r.ref->label() + ": " +
                     fidelity_reasons(p.fidelity, exporters::Fidelity::unsupported);
        return plan;
    }
    if (out.gouraud_as_phong) {
        // What stands in for Gouraud is the reference's export of the meshes
        // shaded Phong: render that, and take the thresholds from its table.
        out.gouraud_reason = fidelity_reasons(p.fidelity, exporters::Fidelity::unsupported);
        p = r.ref->prepare(gouraud_as_phong(s));
    }
    if (out.phong_as_blinn) {
        // R·V is all the reference lacks: it renders the scene's Blinn twin,
        // compared against native's render of the same twin.
        out.blinn_reason = fidelity_reasons(p.fidelity, exporters::Fidelity::unsupported);
        p = r.ref->prepare(phong_as_blinn(s));
    }
    // The export's fidelity table is hashed with its content: a cached render
    // is only used with the table it was judged by.
    const std::string hashed =
        p.content + "\n--fidelity--\n" + exporters::to_json(p.fidelity, s.name);
    plan.key = {r.ref->name(),
                r.version,
                r.ref->settings(),
                s.name,
                r.ref->exporter_version(),
                compare::sha256_bytes(hashed)};
    plan.prepared = std::move(p);
    return plan;
}

std::string batch_key(const CacheKeyInputs& key) {
    return key.renderer + ":" + key.content_sha256;
}

ReferenceOutcome reference_render(Context& c, ReferenceState& r, const scene::Scene& s) {
    ReferenceOutcome out;
    if (!r.available) {
        out.status = RenderStatus::skipped,
        out.reason = r.ref->label() + " not available: " + r.reason;
        return out;
    }
    const auto t0 = std::chrono::steady_clock::now();
    try {
        ReferencePlan plan = plan_reference(r, s);
        out = std::move(plan.out);
        if (!plan.prepared) return out;
        if (r.ref->subject()) {
            // The user's renderer is what is under test: never cached, never
            // batched; rendered every run.
            c.progress(fmt::format("{}: rendering with {}", s.name, r.ref->label()));
            out.render = r.ref->render(*plan.prepared);
            c.spent(r.ref->name(), out.render->processes, out.render->seconds);
            out.fidelity = out.render->fidelity;
            out.status = RenderStatus::ok;
            out.seconds = since(t0);
            return out;
        }
        const CacheKeyInputs& key = plan.key;
        CacheLookup hit = c.cache.find(key);
        out.cache = hit.state;
        if (hit.state.rfind("corrupted", 0) == 0)
            c.warn(fmt::format("{}: {} cache entry {}", s.name, r.ref->label(), hit.state));
        const auto batched = c.batched.find(batch_key(key));
        bool store = true;
        if (hit.render) {
            out.render = std::move(hit.render);
            store = false;
        } else if (batched != c.batched.end()) {
            // Rendered ahead by the run's batch: its result, or the error that
            // scene met there (the same text render() would throw).
            const BatchItem& item = batched->second->item.get();
            if (!item.render) throw Error(item.error);
            out.render = *item.render;
            store = false;
            std::call_once(batched->second->stored, [&] { store = true; });
        } else {
            c.progress(fmt::format("{}: rendering with {}", s.name, r.ref->label()));
            out.render = r.ref->render(*plan.prepared);
            c.spent(r.ref->name(), out.render->processes, out.render->seconds);
        }
        if (store && !hit.render) try {
                c.cache.store(key, *out.render);
            } catch (const std::exception& e) {
                c.warn(fmt::format("{}: could not store the {} render in the cache: {}", s.name,
                                   r.ref->label(), e.what()));
            }
        if (c.cache.enabled()) c.used_reference(c.cache.entry(key));
        out.fidelity = out.render->fidelity;
        out.status = RenderStatus::ok;
    } catch (const std::exception& e) {
        out.status = RenderStatus::error;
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
    std::vector<RenderRecord> renders;
    std::vector<ComparisonRecord> comparisons;
    struct NativeRender {
        NativeMethod method;
        std::string id;  ///< native_id(method)
        renderer::Render render;
    };
    std::vector<NativeRender> natives;           ///< the methods that rendered
    const renderer::Render* raytrace = nullptr;  ///< the raytrace among natives, when it rendered
    std::string raytrace_error;                  ///< why it did not
    std::vector<float> ids;                      ///< object ids with edges marked
    SubjectMaps subjects;
    std::vector<int> reached;                    ///< lights whose reach is in subjects.reach
    std::vector<std::string> features;           ///< scene_features(s): what the scene exercises
    std::optional<renderer::Render> unshadowed;  ///< see unshadowed_native()
    std::optional<renderer::Render> as_phong;    ///< see as_phong_native()
    std::optional<renderer::Render> as_blinn;    ///< see as_blinn_native()
    /// The references that rendered, for the pairwise comparisons.
    std::vector<std::pair<std::string, ReferenceRender>> refs;

    /// The renderer under validation (options.native_render, else renderer::render).
    renderer::Render native(const scene::Scene& scene, renderer::RenderOptions o) const {
        o.time_limit = c.options.time_limit;
        return c.options.native_render ? c.options.native_render(scene, o)
                                       : renderer::render(scene, o);
    }
    void keep_exr(const renderer::Render& r, const std::string& id) const;
    void keep_exr(const reference::LinearImage& r, const std::string& id) const;
    /// A native render's record (its preview written): the method, shading
    /// and shadows it was asked for, as recorded.
    RenderRecord native_record(const std::string& id, const renderer::Render& r,
                               scene::Method method, const std::string& shading,
                               std::optional<scene::ShadowMode> shadows) const;
    void native_renders();
    /// The edge-marked ids and the subject maps, from the raytrace.
    void subject_maps();
    void native_comparisons();
    /// Native raytrace without shadows (rendered once, when the scene casts any).
    const renderer::Render* unshadowed_native();
    /// Native raytrace of the scene with Gouraud meshes as Phong (rendered once).
    const renderer::Render& as_phong_native();
    /// Native raytrace of the scene's Blinn twin (rendered once).
    const renderer::Render& as_blinn_native();
    /// The closed-form flat and Gouraud checks of the modes the scene's meshes use.
    void closed_form_comparisons();
    void closed_form_comparison(ClosedFormShading& form, const renderer::Render& a,
                                const std::string& a_id);
    RenderRecord reference_record(const std::string& id, const ReferenceOutcome& o) const;
    void reference_comparison(ReferenceState& r);
    /// The diagnosis (diagnose.h) of a failing subject renderer's image `b` against
    /// native's `a`, rendered from `scene`; an error is recorded in it.
    Json diagnosis(const renderer::Render& a, const scene::Scene& scene,
                   const std::vector<float>& b);
    /// A user's objectId against native raytrace's, off the edge band (gating).
    ComparisonRecord object_id_comparison(const std::string& id,
                                          const std::vector<float>& theirs) const;
    /// Each pair of references that rendered (informational, not gated).
    void reference_pairs();
    const SubjectMaps& subjects_for(const std::vector<const exporters::FidelityTable*>& tables);
    /// The scene's verdict and its "P passed, F failed, E errors, S skipped".
    std::pair<Verdict, std::string> verdict() const;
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

RenderRecord SceneRun::native_record(const std::string& id, const renderer::Render& r,
                                     scene::Method method, const std::string& shading,
                                     std::optional<scene::ShadowMode> shadows) const {
    RenderRecord rec;
    rec.id = id, rec.renderer = "native";
    rec.method = scene::to_string(method);
    rec.shading = shading;
    if (shadows) rec.shadows = scene::to_string(*shadows);
    rec.seconds = r.seconds;
    rec.image = write_preview(c, to_image(r), dir + "/" + id + ".png");
    return rec;
}

void SceneRun::native_renders() {
    for (const Variant& v : native_variants(s)) {
        const std::string id = native_id(v.method);
        c.progress(fmt::format("{}: {}", s.name, id));
        const std::string shading = scene::to_string(v.options.shading.value_or(s.render.shading));
        try {
            renderer::Render out = native(s, v.options);
            RenderRecord r = native_record(id, out, *v.options.method, shading, v.options.shadows);
            keep_exr(out, id);
            r.shading_used.emplace();
            for (const auto& ch : out.choices)
                r.shading_used->push_back(ch.shape + ": " + scene::to_string(ch.used));
            r.warnings = out.warnings;
            renders.push_back(std::move(r));
            natives.push_back({v.method, id, std::move(out)});
        } catch (const std::exception& e) {
            RenderRecord r;
            r.id = id, r.renderer = "native";
            r.method = scene::to_string(*v.options.method);
            r.shading = shading;
            r.shadows = scene::to_string(*v.options.shadows);
            r.status = RenderStatus::error;
            r.reason = e.what();
            renders.push_back(std::move(r));
            const std::string failed = fmt::format("{} failed: {}", id, e.what());
            if (v.method == NativeMethod::raytrace)
                raytrace_error = failed;
            else
                comparisons.push_back(skipped_comparison(
                    native_id(NativeMethod::raytrace) + "--" + id,
                    native_id(NativeMethod::raytrace), id, Verdict::error, failed));
        }
    }
    for (const NativeRender& n : natives)
        if (n.method == NativeMethod::raytrace) raytrace = &n.render;
    if (raytrace) subject_maps();
}

void SceneRun::subject_maps() {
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
    const std::string rt = native_id(NativeMethod::raytrace);
    for (const NativeRender& n : natives) {
        if (n.method == NativeMethod::raytrace) continue;
        const std::string cid = rt + "--" + n.id;
        if (!raytrace) {
            comparisons.push_back(
                skipped_comparison(cid, rt, n.id, Verdict::error, raytrace_error));
            continue;
        }
        const GatePlan plan = n.method == NativeMethod::raster_map ? shadow_map_plan(subjects)
                                                                   : method_plan(subjects);
        ComparisonRecord rec = compare_record(c, cid, rt, to_image(*raytrace), n.id,
                                              to_image(n.render), ids, plan, true, dir + "/" + cid);
        rec.features_checked = comparison_coverage(features, n.id, nullptr, false);
        comparisons.push_back(std::move(rec));
    }
}

const renderer::Render* SceneRun::unshadowed_native() {
    if (!casts_shadows(s)) return raytrace;
    if (!unshadowed) {
        renderer::RenderOptions ro;
        ro.method = scene::Method::raytrace, ro.shadows = scene::ShadowMode::none;
        unshadowed = native(s, ro);
        renders.push_back(native_record(kUnshadowedId, *unshadowed, scene::Method::raytrace,
                                        scene::to_string(s.render.shading),
                                        scene::ShadowMode::none));
    }
    return &*unshadowed;
}

const renderer::Render& SceneRun::as_phong_native() {
    if (!as_phong) {
        renderer::RenderOptions ro;
        ro.method = scene::Method::raytrace;
        ro.shadows = raytrace->shadows;
        as_phong = native(gouraud_as_phong(s), ro);
        // Listed after the native methods' renders, before the references'.
        renders.insert(renders.begin() + std::ptrdiff_t(natives.size()),
                       native_record(kAsPhongId, *as_phong, scene::Method::raytrace,
                                     "phong (Gouraud meshes as Phong)", std::nullopt));
    }
    return *as_phong;
}

const renderer::Render& SceneRun::as_blinn_native() {
    if (!as_blinn) {
        renderer::RenderOptions ro;
        ro.method = scene::Method::raytrace;
        ro.shadows = raytrace->shadows;
        as_blinn = native(phong_as_blinn(s), ro);
        renders.insert(renders.begin() + std::ptrdiff_t(natives.size()),
                       native_record(kAsBlinnId, *as_blinn, scene::Method::raytrace,
                                     "the Blinn twin (Phong highlights as Blinn)", std::nullopt));
    }
    return *as_blinn;
}

void SceneRun::closed_form_comparisons() {
    if (!raytrace) return;
    // The checks have no shadows: compare with a native render that has none either.
    const std::string a_id = casts_shadows(s) ? kUnshadowedId : native_id(NativeMethod::raytrace);
    std::vector<ClosedFormShading> forms;
    const renderer::Render* a = nullptr;
    try {
        forms = closed_form_shading(s);
        if (!forms.empty()) a = unshadowed_native();
    } catch (const std::exception& e) {
        comparisons.push_back(skipped_comparison(
            native_id(NativeMethod::raytrace) + "--closed-form", a_id, "closed-form",
            Verdict::error, fmt::format("the closed-form checks failed: {}", e.what())));
        return;
    }
    for (ClosedFormShading& g : forms) closed_form_comparison(g, *a, a_id);
}

void SceneRun::closed_form_comparison(ClosedFormShading& g, const renderer::Render& a,
                                      const std::string& a_id) {
    const std::string name = scene::to_string(g.mode),
                      Name = g.mode == scene::Shading::flat ? "Flat" : "Gouraud";
    const std::string id = "closed-form." + name,
                      cid = native_id(NativeMethod::raytrace) + "--" + id;
    std::size_t inside = 0;  // covered pixels off the edge band
    for (std::size_t p = 0; p < g.covered.size(); ++p) inside += g.covered[p] && !subjects.band[p];
    if (inside == 0) {
        comparisons.push_back(skipped_comparison(
            cid, a_id, id, Verdict::skipped,
            g.pixels == 0
                ? fmt::format("no pixel of a {}-shaded mesh is visible: nothing to check", name)
                : fmt::format("all {} pixels of the {} meshes lie on the edge band: the image "
                              "is too small to check them",
                              g.pixels, name)));
        return;
    }
    fill_uncovered(g, a);
    RenderRecord r;
    r.id = id, r.renderer = "closed-form";
    r.method = "raytrace visibility";
    r.shading = name + " (from its definition)";
    r.pixels = g.pixels;
    r.image = write_preview(c, g.image, dir + "/" + id + ".png");
    renders.push_back(std::move(r));
    const GatePlan plan = plan_uniform(
        2e-5, 2e-5, 0, kBandPercentFidelity, subjects,
        fmt::format("closed-form {} (2e-5 absolute and relative on the {} meshes' pixels)", name,
                    name));
    ComparisonRecord rec = compare_record(c, cid, a_id, to_image(a), id, g.image, ids, plan, true,
                                          dir + "/" + cid, &g.covered);
    rec.reason = fmt::format("{} meshes ({} pixels): ", Name, g.pixels) + rec.reason;
    // It checks how the mode places the equation (face centroid, vertex
    // normals, interpolation) and nothing else: the equation is the renderer's own.
    rec.features_checked = {{"shading." + name, "exact"}};
    comparisons.push_back(std::move(rec));
}

RenderRecord SceneRun::reference_record(const std::string& id, const ReferenceOutcome& o) const {
    RenderRecord rr;
    rr.id = id, rr.renderer = id, rr.status = o.status;
    if (!o.reason.empty()) rr.reason = o.reason;
    if (!o.cache.empty()) rr.cache = o.cache;
    if (!o.fidelity.entries.empty()) rr.fidelity = fidelity_json(o.fidelity, s.name);
    if (!o.render) return rr;
    rr.version = o.render->version;
    rr.seconds = o.render->seconds;
    rr.render_seconds = o.render->render_seconds;
    rr.image = write_preview(c, to_image(o.render->image), dir + "/" + id + ".png");
    rr.terms.emplace();
    for (std::size_t k = 0; k < o.render->terms.size(); ++k)
        rr.terms->push_back(
            {o.render->terms[k].name, write_preview(c, to_image(o.render->terms[k].image),
                                                    fmt::format("{}/{}.term-{}.png", dir, id, k))});
    return rr;
}

void SceneRun::reference_comparison(ReferenceState& r) {
    const std::string id = r.ref->name(), rt = native_id(NativeMethod::raytrace);
    ReferenceOutcome o = reference_render(c, r, s);
    renders.push_back(reference_record(id, o));
    if (o.render) keep_exr(o.render->image, id);
    const std::string cid = rt + "--" + id;
    if (!o.render) {
        comparisons.push_back(skipped_comparison(
            cid, rt, id, o.status == RenderStatus::error ? Verdict::error : Verdict::skipped,
            o.reason));
        return;
    }
    if (!raytrace) {
        comparisons.push_back(skipped_comparison(
            cid, rt, id, c.native ? Verdict::error : Verdict::skipped,
            c.native ? "no native raytrace render to compare with: " + raytrace_error
                     : "native is not in --renderers: nothing to compare with"));
        return;
    }
    if (o.render->image.width != s.image.width || o.render->image.height != s.image.height) {
        comparisons.push_back(skipped_comparison(
            cid, rt, id, Verdict::error,
            fmt::format("{} image is {}x{}, expected {}x{}", r.ref->label(), o.render->image.width,
                        o.render->image.height, s.image.width, s.image.height)));
        return;
    }
    // A = native (the subject; fidelity bounds are relative to native values), B = the reference.
    const renderer::Render* a = raytrace;
    std::string a_id = rt, note;
    if (o.gouraud_as_phong) {
        a = &as_phong_native();
        a_id = kAsPhongId;
        note = fmt::format(
            "Gouraud not checked by {} (it has no Gouraud: {}); its meshes are compared as Phong: ",
            r.ref->label(), o.gouraud_reason);
    }
    if (o.phong_as_blinn) {
        a = &as_blinn_native();
        a_id = kAsBlinnId;
        note = fmt::format(
            "R·V not checked by {} (it has only Blinn: {}); compared with native's Blinn twin of "
            "the scene: ",
            r.ref->label(), o.blinn_reason);
    }
    const std::vector<const exporters::FidelityTable*> tables = {&o.fidelity};
    const GatePlan plan = plan_from_fidelity(tables, subjects_for(tables), "fidelity: " + id);
    ComparisonRecord rec = compare_record(c, cid, a_id, to_image(*a), id, to_image(o.render->image),
                                          ids, plan, true, dir + "/" + cid);
    if (!note.empty()) {
        rec.reason = note + rec.reason;
        rec.not_checked = {o.phong_as_blinn ? "specular.phong" : "shading.gouraud"};
    }
    rec.features_checked = comparison_coverage(features, id, &o.fidelity, o.gouraud_as_phong);
    if (r.ref->subject()) {
        // A user's renderer is held exact on every feature its fidelity rows do not name.
        for (auto& [feature, how] : rec.features_checked.items())
            if (how.get<std::string>().rfind("not checked: no fidelity row of ", 0) == 0)
                how = "exact";
        if (rec.verdict == Verdict::failure)
            rec.diagnosis = diagnosis(*a,
                                      o.gouraud_as_phong ? gouraud_as_phong(s)
                                      : o.phong_as_blinn ? phong_as_blinn(s)
                                                         : s,
                                      o.render->image.rgb);
        if (!o.render->object_id)
            rec.reason += "; object ids not checked: the image has no objectId channel";
        comparisons.push_back(std::move(rec));
        if (o.render->object_id)
            comparisons.push_back(object_id_comparison(id, *o.render->object_id));
        return;  // the user's renderer is not one of the informational reference pairs
    }
    comparisons.push_back(std::move(rec));
    refs.emplace_back(id, std::move(*o.render));
}

Json SceneRun::diagnosis(const renderer::Render& a, const scene::Scene& scene,
                         const std::vector<float>& b) {
    c.progress(fmt::format("{}: diagnosing the failing comparison", s.name));
    try {
        DiagnosisInput in;
        in.scene = &scene;
        in.options.method = scene::Method::raytrace;
        in.options.shadows = a.shadows;
        in.a = &a;
        in.b = &b;
        in.interior.resize(a.object_id.size());
        for (std::size_t p = 0; p < in.interior.size(); ++p)
            in.interior[p] = a.object_id[p] > 0 && !(p < subjects.band.size() && subjects.band[p]);
        return to_json(diagnose(in));
    } catch (const std::exception& e) {
        return Json{{"error", e.what()},
                    {"summary", fmt::format("diagnosis failed: {}", e.what())}};
    }
}

ComparisonRecord SceneRun::object_id_comparison(const std::string& id,
                                                const std::vector<float>& theirs) const {
    const std::string rt = native_id(NativeMethod::raytrace);
    ComparisonRecord rec;
    rec.id = rt + "--" + id + ".objectId";
    rec.a = rt, rec.b = id, rec.gating = true;
    const std::size_t w = std::size_t(s.image.width), n = w * std::size_t(s.image.height);
    std::size_t off = 0, checked = 0, first = 0;
    for (std::size_t p = 0; p < n && p < theirs.size(); ++p) {
        if (!subjects.band.empty() && subjects.band[p]) continue;
        ++checked;
        if (theirs[p] == float(raytrace->object_id[p])) continue;
        if (off++ == 0) first = p;
    }
    if (off == 0) {
        rec.verdict = Verdict::pass;
        rec.reason = fmt::format(
            "objectId equals native's on all {} pixels off the edge band (object index + 1, 0 "
            "for the background)",
            checked);
    } else {
        rec.verdict = Verdict::failure;
        rec.reason = fmt::format(
            "objectId differs from native's on {} of {} pixels off the edge band; first at pixel "
            "({}, {}): {} has {:g}, native {:g} (object index + 1, 0 for the background)",
            off, checked, first % w, first / w, id, double(theirs[first]),
            double(raytrace->object_id[first]));
    }
    // Object ids check visibility: which object each pixel shows.
    Json f = Json::object();
    for (const std::string& x : features)
        if (x == "vsd.raytrace" || x.rfind("shape.", 0) == 0 || x.rfind("camera.", 0) == 0 ||
            x == "transform")
            f[x] = "exact";
    rec.features_checked = f;
    return rec;
}

void SceneRun::reference_pairs() {
    for (std::size_t i = 0; i < refs.size(); ++i)
        for (std::size_t j = i + 1; j < refs.size(); ++j) {
            const std::vector<const exporters::FidelityTable*> tables = {&refs[i].second.fidelity,
                                                                         &refs[j].second.fidelity};
            const GatePlan plan = plan_from_fidelity(tables, subjects_for(tables),
                                                     "both references' bounds, per pixel");
            const std::string cid = refs[i].first + "--" + refs[j].first;
            comparisons.push_back(
                compare_record(c, cid, refs[i].first, to_image(refs[i].second.image), refs[j].first,
                               to_image(refs[j].second.image), ids, plan, false, dir + "/" + cid));
        }
}

std::pair<Verdict, std::string> SceneRun::verdict() const {
    int failed = 0, errored = 0, passed = 0, skipped = 0;
    for (const ComparisonRecord& cmp : comparisons) {
        if (!cmp.gating) continue;
        failed += cmp.verdict == Verdict::failure, errored += cmp.verdict == Verdict::error;
        skipped += cmp.verdict == Verdict::skipped;
        passed += cmp.verdict == Verdict::pass || cmp.verdict == Verdict::warning;
    }
    const Verdict v = errored  ? Verdict::error
                      : failed ? Verdict::failure
                      : passed ? Verdict::pass
                               : Verdict::skipped;
    return {v, fmt::format("{} passed, {} failed, {} errors, {} skipped", passed, failed, errored,
                           skipped)};
}

}  // namespace

ItemRecord run_scene(Context& c, const fs::path& file) {
    ItemRecord rec;
    rec.name = file.stem().string();
    rec.file = file.filename().string();
    scene::Scene s;
    try {
        s = scene::load_scene(file, c.options.limits);
        shrink(s, c.options.max_height);
        // The loader checked the scene's own shadow mode; validate also renders
        // with shadow maps when the scene casts shadows.
        if (casts_shadows(s))
            scene::check_render_limits(s, scene::ShadowMode::map, c.options.limits);
    } catch (const std::exception& e) {
        rec.verdict = Verdict::error;
        rec.reason = e.what();
        return rec;
    }
    rec.name = s.name;
    rec.validates = s.validates;
    rec.width = s.image.width, rec.height = s.image.height;
    rec.scene_sha256 = compare::sha256_file(file);
    SceneRun run(c, s);
    try {
        run.features = scene_features(s);
    } catch (const std::exception& e) {
        c.warn(fmt::format("{}: could not tell the features it exercises: {}", s.name, e.what()));
    }
    rec.features = run.features;
    if (c.native) {
        run.native_renders();
        run.native_comparisons();
        run.closed_form_comparisons();
    }
    // References, each against native raytrace, then pairwise (informational).
    for (ReferenceState& r : c.references) run.reference_comparison(r);
    run.reference_pairs();
    std::tie(rec.verdict, rec.reason) = run.verdict();
    rec.renders = std::move(run.renders);
    rec.comparisons = std::move(run.comparisons);
    return rec;
}

}  // namespace shadecheck::validate
