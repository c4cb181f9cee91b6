// The comparison step of validate: thresholds from fidelity tables, masks
// that know about shadow edges, error maps and the comparison's record.
#include <fmt/format.h>

#include <cmath>

#include "compare/error_maps.h"
#include "compare/reports.h"
#include "validate/context.h"

namespace shadecheck::validate {

namespace fs = std::filesystem;

namespace {

/// The cosine below which two neighbours' shading normals mark a crease or an
/// internal silhouette inside one object (as the POV-Ray agreement tests do).
constexpr float kCreaseCosine = 0.8f;

/// Tight threshold for exact features: single-precision arithmetic on both sides.
constexpr double kExact = 2e-5;

bool crease(const renderer::Render& r, std::size_t p, std::size_t q) {
    if (r.object_id[p] == 0 || r.object_id[q] == 0) return false;
    float dot = 0;
    for (std::size_t k = 0; k < 3; ++k) dot += r.normal[3 * p + k] * r.normal[3 * q + k];
    return dot < kCreaseCosine;
}

compare::GateSet gates_for(const Tolerance& t) {
    compare::Gate all;
    all.fail = all.warn = t.abs;
    all.fail_relative = all.warn_relative = t.rel;
    all.fail_percent = t.edge_percent;
    all.warn_percent = t.edge_percent / 2;
    compare::Gate interior = all;
    interior.fail_percent = t.interior_percent;
    interior.warn_percent = t.interior_percent / 2;
    compare::GateSet g;
    g.masks["all"] = all;
    g.masks["interior"] = interior;
    return g;
}

}  // namespace

Tolerance tolerance_from_fidelity(const exporters::FidelityTable& table) {
    Tolerance t;
    // Single precision on both sides: 2e-5 absolute, and for values above 1
    // (a gate's value exceeds only when it is over both) 2e-5 relative.
    t.abs = kExact;
    t.rel = kExact;
    bool approximate = false;
    for (const auto& e : table.entries) {
        if (e.status == exporters::Fidelity::unsupported) continue;
        approximate |= e.status == exporters::Fidelity::approximate;
        if (!e.bound) continue;
        (e.bound->kind == exporters::BoundKind::absolute ? t.abs : t.rel) += e.bound->value;
    }
    // A relative bound is a maximum found by sampling (the POV-Ray fade fit: 1025
    // distances) and meets the output quantisation on top: 1% of it as margin.
    t.rel *= 1.01;
    t.edge_percent = approximate ? 2.0 : 0.5;
    t.source = approximate ? "fidelity: approximate (declared bounds summed)"
                           : "fidelity: exact (2e-5 absolute and relative, plus the stated residuals)";
    return t;
}

compare::Image to_image(const renderer::Render& r) {
    return compare::make_image(r.width, r.height, {"R", "G", "B"},
                               std::vector<float>(r.rgb.begin(), r.rgb.end()));
}

compare::Image to_image(const reference::LinearImage& r) {
    return compare::make_image(r.width, r.height, {"R", "G", "B"}, r.rgb);
}

std::vector<std::uint32_t> shadow_signature(const scene::Scene& s) {
    std::vector<std::uint32_t> bits(std::size_t(s.image.width) * std::size_t(s.image.height), 0);
    renderer::RenderOptions on, off;
    on.method = off.method = scene::Method::raytrace;
    on.shadows = scene::ShadowMode::ray, off.shadows = scene::ShadowMode::none;
    for (std::size_t k = 0; k < s.lights.size(); ++k) {
        if (!s.lights[k].shadows) continue;
        scene::Scene one = s;
        one.lights = {s.lights[k]};
        const renderer::Render a = renderer::render(one, on), b = renderer::render(one, off);
        const std::uint32_t bit = std::uint32_t(1) << std::min<std::size_t>(k, 31);
        for (std::size_t p = 0; p < bits.size(); ++p)
            for (std::size_t c = 0; c < 3; ++c)
                if (a.rgb[3 * p + c] < b.rgb[3 * p + c] - 1e-6f) bits[p] |= bit;
    }
    return bits;
}

std::vector<float> edge_ids(const renderer::Render& r, const std::vector<std::uint32_t>* shadowed) {
    const int W = r.width, H = r.height;
    std::vector<float> ids(r.object_id.begin(), r.object_id.end());
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i) {
            const std::size_t p = std::size_t(j) * std::size_t(W) + std::size_t(i);
            bool edge = false;
            for (int dj = -1; dj <= 1 && !edge; ++dj)
                for (int di = -1; di <= 1 && !edge; ++di) {
                    const int x = i + di, y = j + dj;
                    if (x < 0 || y < 0 || x >= W || y >= H) continue;
                    const std::size_t q = std::size_t(y) * std::size_t(W) + std::size_t(x);
                    edge = crease(r, p, q) || (shadowed && (*shadowed)[p] != (*shadowed)[q]);
                }
            // A checkerboard of two ids no object has: every marked pixel sees a change.
            if (edge) ids[p] = -1.0f - float((i + j) & 1);
        }
    return ids;
}

std::string write_preview(const Context& c, const compare::Image& image, const std::string& rel) {
    const fs::path file = c.options.out / rel;
    fs::create_directories(file.parent_path());
    compare::write_png(file, compare::preview(image));
    return rel;
}

Json skipped_comparison(const std::string& id, const std::string& a, const std::string& b,
                        const std::string& verdict, const std::string& reason) {
    return Json{{"id", id}, {"a", a}, {"b", b}, {"gating", true}, {"verdict", verdict}, {"reason", reason}};
}

Json compare_record(Context& c, const std::string& id, const std::string& a_name,
                    const compare::Image& a, const std::string& b_name, const compare::Image& b,
                    const std::vector<float>& ids, const Tolerance& t, bool gating,
                    const std::string& rel_dir) {
    Json rec = {{"id", id}, {"a", a_name}, {"b", b_name}, {"gating", gating}};
    rec["tolerance"] = {{"abs", t.abs}, {"rel", t.rel}, {"edge_percent", t.edge_percent},
                        {"interior_percent", t.interior_percent},
                        {"source", t.source}};
    try {
        compare::CompareOptions o;
        o.object_id = ids;
        o.object_id_source = "native raytrace object ids, with shadow edges and creases as edges";
        const compare::GateSet gates = gates_for(t);
        const compare::CompareResult r = compare::compare_images(a, b, o, gates);
        const fs::path dir = c.options.out / rel_dir;
        fs::create_directories(dir);
        const double scale = compare::default_scale(r);
        compare::write_error_maps(r, dir, scale);
        rec["maps"] = {{"abs", rel_dir + "/abs.png"}, {"signed", rel_dir + "/signed.png"}};
        if (!r.flip.v.empty()) rec["maps"]["flip"] = rel_dir + "/flip.png";
        rec["map_scale"] = scale;
        const std::string verdict = compare::to_string(r.evaluation.verdict);
        rec["verdict"] = gating ? verdict : "INFO";
        rec["measured_verdict"] = verdict;
        std::string reason;
        for (const auto& check : r.evaluation.checks)
            if (check.outcome != compare::Verdict::pass) {
                reason = check.message;
                if (check.outcome == r.evaluation.verdict) break;
            }
        const compare::MaskResult* interior = compare::find_mask(r, "interior");
        const compare::MaskResult* all = compare::find_mask(r, "all");
        if (reason.empty() && all)
            reason = fmt::format("max |B-A| {:.3g} (interior {:.3g}) within {:.3g}{}",
                                 all->metrics.max_abs.error,
                                 interior ? interior->metrics.max_abs.error : 0.0, t.abs,
                                 t.rel > 0 ? fmt::format(" or {:.3g} relative", t.rel) : "");
        if (!gating) reason = "informational (not gated): " + reason;
        rec["reason"] = reason;
        rec["metrics"] = Json::parse(compare::to_json(r));
    } catch (const std::exception& e) {
        rec["verdict"] = "ERROR";
        rec["reason"] = std::string("could not compare: ") + e.what();
    }
    return rec;
}

}  // namespace shadecheck::validate
