// One scene of the suite: the native renders it validates, the references,
// the comparisons and the verdict of each renderer with its reason.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "compare/sha256.h"
#include "scene/error.h"
#include "scene/loader.h"
#include "validate/context.h"

namespace shadecheck::validate {

namespace fs = std::filesystem;

namespace {

/// Method agreement: raster and raytrace evaluate one equation, so interior
/// pixels agree to float rounding (tests/renderer/methods_agree_test.cpp),
/// except where a pixel center lies on an edge shared by two triangles of one
/// mesh and the methods pick different triangles (flat shading shows it):
/// 0.05% of the interior.
Tolerance method_tolerance() { return {1e-5, 1e-5, 1.0, 0.05, "method agreement (raster = raytrace)"}; }

/// Shadow maps against shadow rays: a declared approximation. Texel-sized
/// offsets of the shadow boundary (edge pixels) and bias-sized light leaks.
/// Texel-sized shadow boundary offsets reach interior pixels too: 0.5% of them.
Tolerance shadow_map_tolerance() { return {1e-3, 0, 3.0, 0.5, "shadow map vs shadow rays (approximate)"}; }

bool casts_shadows(const scene::Scene& s) {
    if (s.render.shadows == scene::ShadowMode::none) return false;
    return std::any_of(s.lights.begin(), s.lights.end(), [](const scene::Light& l) { return l.shadows; });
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
        if (!scene::is_analytic(o.shape) && o.shading.value_or(s.render.shading) == scene::Shading::gouraud)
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
            !unsupported.empty() && std::all_of(unsupported.begin(), unsupported.end(), [](const auto* e) {
                return e->feature == "shading.gouraud";
            });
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
        const std::string hashed = p.content + "\n--fidelity--\n" + exporters::to_json(p.fidelity, s.name);
        const CacheKeyInputs key{r.ref->name(), r.version, r.ref->settings(), s.name,
                                 r.ref->exporter_version(), compare::sha256_bytes(hashed)};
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
    const std::string dir = "scenes/" + s.name;
    Json renders = Json::array(), comparisons = Json::array();

    // Native renders: the subject.
    std::vector<std::pair<std::string, renderer::Render>> natives;
    std::vector<std::uint32_t> shadowed;
    if (c.native) {
        for (const Variant& v : native_variants(s)) {
            c.progress(fmt::format("{}: {}", s.name, v.id));
            Json r = {{"id", v.id}, {"renderer", "native"},
                      {"method", scene::to_string(*v.options.method)},
                      {"shading", scene::to_string(v.options.shading.value_or(s.render.shading))},
                      {"shadows", scene::to_string(*v.options.shadows)}};
            try {
                renderer::Render out = renderer::render(s, v.options);
                r["status"] = "ok";
                r["seconds"] = out.seconds;
                r["image"] = write_preview(c, to_image(out), dir + "/" + v.id + ".png");
                Json choices = Json::array();
                for (const auto& ch : out.choices) choices.push_back(ch.shape + ": " + scene::to_string(ch.used));
                r["shading_used"] = choices;
                r["warnings"] = out.warnings;
                natives.emplace_back(v.id, std::move(out));
            } catch (const std::exception& e) {
                r["status"] = "error";
                r["reason"] = e.what();
            }
            renders.push_back(r);
        }
        if (casts_shadows(s) && !natives.empty() && natives[0].first == "native.raytrace") {
            shadowed = shadow_signature(s);
        }
    }
    const renderer::Render* reference_native =
        !natives.empty() && natives[0].first == "native.raytrace" ? &natives[0].second : nullptr;
    const std::vector<float> ids =
        reference_native ? edge_ids(*reference_native, shadowed.empty() ? nullptr : &shadowed)
                         : std::vector<float>();

    // Native methods against each other.
    for (std::size_t i = 1; reference_native && i < natives.size(); ++i) {
        const auto& [id, img] = natives[i];
        const Tolerance t = id == "native.raster-map" ? shadow_map_tolerance() : method_tolerance();
        comparisons.push_back(compare_record(c, "native.raytrace--" + id, "native.raytrace",
                                             to_image(*reference_native), id, to_image(img), ids, t,
                                             true, dir + "/native.raytrace--" + id));
    }

    // References, each against native raytrace, then pairwise.
    std::vector<std::pair<std::string, ReferenceRender>> refs;
    std::optional<renderer::Render> as_phong;
    for (ReferenceState& r : c.references) {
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
            Json terms = Json::array();
            for (std::size_t k = 0; k < o.render->terms.size(); ++k)
                terms.push_back({{"name", o.render->terms[k].name},
                                 {"image", write_preview(c, to_image(o.render->terms[k].image),
                                                         fmt::format("{}/{}.term-{}.png", dir, id, k))}});
            rr["terms"] = terms;
        }
        renders.push_back(rr);
        const std::string cid = "native.raytrace--" + id;
        if (!o.render) {
            comparisons.push_back(skipped_comparison(cid, "native.raytrace", id,
                                                     o.status == "error" ? "ERROR" : "SKIPPED", o.reason));
        } else if (!reference_native) {
            comparisons.push_back(skipped_comparison(cid, "native.raytrace", id, "SKIPPED",
                                                     "no native raytrace render to compare with"));
        } else if (o.render->image.width != s.image.width || o.render->image.height != s.image.height) {
            comparisons.push_back(skipped_comparison(
                cid, "native.raytrace", id, "ERROR",
                fmt::format("{} image is {}x{}, expected {}x{}", r.ref->label(), o.render->image.width,
                            o.render->image.height, s.image.width, s.image.height)));
        } else {
            // A = native (the subject; fidelity bounds are relative to native values), B = the reference.
            const renderer::Render* a = reference_native;
            std::string a_id = "native.raytrace", note;
            if (o.gouraud_as_phong) {
                if (!as_phong) {
                    renderer::RenderOptions ro;
                    ro.method = scene::Method::raytrace;
                    ro.shadows = natives[0].second.shadows;
                    as_phong = renderer::render(gouraud_as_phong(s), ro);
                    Json nr = {{"id", "native.raytrace-as-phong"}, {"renderer", "native"}, {"method", "raytrace"},
                               {"shading", "phong (Gouraud meshes as Phong)"}, {"status", "ok"},
                               {"seconds", as_phong->seconds},
                               {"image", write_preview(c, to_image(*as_phong), dir + "/native.raytrace-as-phong.png")}};
                    renders.insert(renders.begin() + std::ptrdiff_t(natives.size()), nr);
                }
                a = &*as_phong;
                a_id = "native.raytrace-as-phong";
                note = fmt::format("Gouraud is unsupported in {} ({}); its meshes are compared as Phong: ", r.ref->label(),
                                   o.gouraud_reason.substr(0, 160));
            }
            Json rec_cmp = compare_record(c, cid, a_id, to_image(*a), id, to_image(o.render->image), ids,
                                          tolerance_from_fidelity(o.fidelity), true, dir + "/" + cid);
            if (!note.empty()) rec_cmp["reason"] = note + rec_cmp.value("reason", "");
            comparisons.push_back(rec_cmp);
            refs.emplace_back(id, std::move(*o.render));
        }
    }
    for (std::size_t i = 0; i < refs.size(); ++i)
        for (std::size_t j = i + 1; j < refs.size(); ++j) {
            Tolerance t = tolerance_from_fidelity(refs[i].second.fidelity);
            const Tolerance u = tolerance_from_fidelity(refs[j].second.fidelity);
            t.abs += u.abs, t.rel += u.rel, t.edge_percent = std::max(t.edge_percent, u.edge_percent);
            t.source = "both references' bounds summed";
            const std::string cid = refs[i].first + "--" + refs[j].first;
            comparisons.push_back(compare_record(c, cid, refs[i].first, to_image(refs[i].second.image),
                                                 refs[j].first, to_image(refs[j].second.image), ids, t,
                                                 false, dir + "/" + cid));
        }

    // Verdicts: the scene fails when any gating comparison fails or errors.
    int failed = 0, errored = 0, passed = 0, skipped = 0;
    for (const Json& cmp : comparisons) {
        if (!cmp.value("gating", true)) continue;
        const std::string v = cmp.value("verdict", "");
        failed += v == "FAILURE", errored += v == "ERROR", skipped += v == "SKIPPED";
        passed += v == "PASS" || v == "WARNING";
    }
    rec["renders"] = renders;
    rec["comparisons"] = comparisons;
    rec["verdict"] = errored ? "ERROR" : failed ? "FAILURE" : passed ? "PASS" : "SKIPPED";
    rec["reason"] = fmt::format("{} passed, {} failed, {} errors, {} skipped", passed, failed, errored, skipped);
    return rec;
}

}  // namespace shadecheck::validate
