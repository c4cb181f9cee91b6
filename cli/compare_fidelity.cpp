#include "cli/compare_fidelity.h"

#include <fmt/format.h>

#include <algorithm>

#include "compare/masks.h"
#include "exporters/fidelity.h"
#include "renderer/render.h"
#include "scene/loader.h"
#include "util/error.h"
#include "util/read_file.h"
#include "validate/run_context.h"

namespace shadecheck::cli {

namespace {

namespace cmp = shadecheck::compare;

constexpr std::uintmax_t kMaxTableBytes = 16u << 20;

bool casts_shadows(const scene::Scene& s) {
    return s.render.shadows != scene::ShadowMode::none &&
           std::any_of(s.lights.begin(), s.lights.end(),
                       [](const scene::Light& l) { return l.shadows; });
}

/// validate's subject maps (validate/scene_job.cpp, SceneRun::subject_maps):
/// the native raytrace's ids with creases and shadow edges marked, the
/// scene's materials per object, each named light's reach.
void from_scene(const std::string& file, const exporters::FidelityTable& table, const cmp::Image& a,
                validate::SubjectMaps& m, FidelityGate& g) {
    const scene::Scene s = scene::load_scene(file);
    if (s.image.width != a.width || s.image.height != a.height)
        throw Error(ErrorKind::mismatch,
                    fmt::format("--scene {} renders {}x{}, the images are {}x{}", file,
                                s.image.width, s.image.height, a.width, a.height));
    renderer::RenderOptions o;
    o.method = scene::Method::raytrace;
    o.shadows =
        s.render.shadows == scene::ShadowMode::map ? scene::ShadowMode::ray : s.render.shadows;
    const renderer::Render r = renderer::render(s, o);
    std::vector<std::uint32_t> shadowed;
    if (casts_shadows(s)) shadowed = validate::shadow_signature(s);
    g.ids = validate::edge_ids(r, shadowed.empty() ? nullptr : &shadowed);
    g.ids_source =
        "native raytrace of --scene " + file + ", with shadow edges and creases as edges";
    m.object_id.assign(r.object_id.begin(), r.object_id.end());
    m.materials_of_object = validate::materials_of_objects(s);
    if (const auto lights = validate::lights_named({&table}); !lights.empty())
        m.reach = validate::light_reach(s, lights);
}

/// The material indices the table's rows name ("materials[2]" -> 2).
std::vector<int> materials_named(const exporters::FidelityTable& t) {
    std::vector<int> out;
    for (const auto& e : t.entries)
        if (e.subject.rfind("materials[", 0) == 0 && e.subject.back() == ']') try {
                out.push_back(std::stoi(e.subject.substr(10)));
            } catch (const std::exception&) {
            }
    return out;
}

/// Without the scene: A's object ids (or --object-id), creases from A's
/// normals when it has them; no shadow edges. A light's row applies at every
/// pixel and a material's row on every object, since which pixels they cover
/// is not known: never stricter than validate there.
void from_images(const FidelityInputs& in, const exporters::FidelityTable& table,
                 const cmp::Image& a, validate::SubjectMaps& m, FidelityGate& g) {
    renderer::Render r;
    r.width = a.width, r.height = a.height;
    const std::vector<float>* ids = in.object_id  ? in.object_id
                                    : a.object_id ? &*a.object_id
                                                  : nullptr;
    if (!ids) {
        m.object_id.assign(a.pixel_count(), 0.0f);
        return;
    }
    r.object_id.assign(ids->begin(), ids->end());
    static const char* const names[3] = {"N.X", "N.Y", "N.Z"};
    const auto& have = a.info.file_channels;
    const bool normals = std::all_of(std::begin(names), std::end(names), [&](const char* c) {
        return std::find(have.begin(), have.end(), c) != have.end();
    });
    r.normal.assign(a.pixel_count() * 3, 0.0f);
    if (normals && !in.object_id) {
        for (int k = 0; k < 3; ++k) {
            int w = 0, h = 0;
            const std::vector<float> n = cmp::load_plane(in.a_file, names[k], w, h, in.max_pixels);
            for (std::size_t p = 0; p < n.size(); ++p) r.normal[3 * p + std::size_t(k)] = n[p];
        }
    }
    g.ids = validate::edge_ids(r, nullptr);
    g.ids_source = (in.object_id ? std::string("--object-id") : "A's objectId channel") +
                   (normals && !in.object_id ? ", with creases from A's normals as edges" : "");
    m.object_id.assign(ids->begin(), ids->end());
    int most = 0;
    for (const float v : *ids) most = std::max(most, int(v));
    m.materials_of_object.assign(std::size_t(std::max(most, 0)), materials_named(table));
    m.reach.assign(a.pixel_count(), ~std::uint32_t(0));
}

bool has_scoped_rows(const exporters::FidelityTable& t) {
    return std::any_of(t.entries.begin(), t.entries.end(), [](const exporters::FidelityEntry& e) {
        return e.bound && e.status != exporters::Fidelity::unsupported &&
               (e.subject.rfind("objects[", 0) == 0 || e.subject.rfind("materials[", 0) == 0);
    });
}

}  // namespace

FidelityGate fidelity_gate(const FidelityInputs& in, const cmp::Image& a) {
    const exporters::FidelityTable table = exporters::fidelity_from_json(
        read_regular_file(in.table, "fidelity table", kMaxTableBytes), in.table);
    FidelityGate g;
    validate::SubjectMaps m;
    m.width = a.width, m.height = a.height;
    if (!in.scene.empty())
        from_scene(in.scene, table, a, m, g);
    else
        from_images(in, table, a, m, g);
    if (g.ids.empty() && has_scoped_rows(table))
        throw Error(ErrorKind::io,
                    fmt::format("--fidelity {}: the table bounds objects or materials, which "
                                "needs object ids: A has no objectId channel; give --object-id "
                                "FILE or --scene FILE",
                                in.table));
    if (!g.ids.empty())
        for (cmp::Mask& mask : cmp::masks_from_object_id(g.ids, a.width, a.height))
            if (mask.name == "silhouette") m.band = std::move(mask.in);
    g.plan = validate::plan_from_fidelity({&table}, m, "fidelity: " + in.table);
    return g;
}

void add_fidelity_checks(const FidelityGate& gate, const cmp::Image& a, const cmp::Image& b,
                         cmp::CompareResult& result) {
    const validate::PlanOutcome out = validate::evaluate_plan(gate.plan, a, b);
    auto& ev = result.evaluation;
    for (const validate::RegionOutcome& r : out.regions)
        if (r.pixels > 0)
            ev.checks.push_back(
                {"fidelity", "region", r.verdict, double(r.over), r.abs, r.message});
    const double cap = gate.plan.band_percent / 100.0 * double(out.band_pixels);
    const cmp::Verdict band = double(out.band_over) > cap       ? cmp::Verdict::fail
                              : double(out.band_over) > cap / 2 ? cmp::Verdict::warn
                                                                : cmp::Verdict::pass;
    ev.checks.push_back({"fidelity", "band", band, double(out.band_over), cap,
                         fmt::format("edge band: {} of {} pixels over their thresholds ({:g}% "
                                     "allowed)",
                                     out.band_over, out.band_pixels, gate.plan.band_percent)});
    // The plan's own verdict where it is worse (it fails a comparison of no pixels).
    cmp::Verdict listed = band;
    for (const auto& r : out.regions) listed = std::max(listed, r.verdict);
    if (out.verdict > listed)
        ev.checks.push_back({"fidelity", "plan", out.verdict, 0, 0, "fidelity: " + out.reason});
    for (const auto& c : ev.checks) ev.verdict = std::max(ev.verdict, c.outcome);
}

}  // namespace shadecheck::cli
