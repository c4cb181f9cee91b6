// The comparison step of validate: thresholds from fidelity tables, masks
// that know about shadow edges, error maps and the comparison's record.
#include <fmt/format.h>

#include <cmath>

#include "compare/error_maps.h"
#include "compare/reports.h"
#include "reference/linear_image.h"
#include "validate/gate_map.h"
#include "validate/run_context.h"

namespace shadecheck::validate {

namespace fs = std::filesystem;

namespace {

/// An RGB image of a comparison as 32-bit float EXR, so that a report's
/// failure can be measured again (shadecheck compare) from the artifact alone.
void write_input_exr(const compare::Image& image, const fs::path& file) {
    reference::LinearImage out{image.width, image.height, {}};
    out.rgb.reserve(image.pixel_count() * 3);
    const std::size_t nc = image.channels.size();
    for (std::size_t p = 0; p < image.pixel_count(); ++p)
        for (std::size_t k = 0; k < 3; ++k) out.rgb.push_back(image.pixels[p * nc + k]);
    reference::write_linear_exr(out, file);
}

}  // namespace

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
                    edge = renderer::normals_crease(r, p, q) ||
                           (shadowed && (*shadowed)[p] != (*shadowed)[q]);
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

ComparisonRecord skipped_comparison(const std::string& id, const std::string& a,
                                    const std::string& b, Verdict verdict,
                                    const std::string& reason) {
    ComparisonRecord rec;
    rec.id = id, rec.a = a, rec.b = b, rec.gating = true;
    rec.verdict = verdict, rec.reason = reason;
    return rec;
}

ComparisonRecord compare_record(Context& c, const std::string& id, const std::string& a_name,
                                const compare::Image& a, const std::string& b_name,
                                const compare::Image& b, const std::vector<float>& ids,
                                const GatePlan& plan, bool gating, const std::string& rel_dir,
                                const std::vector<std::uint8_t>* only) {
    ComparisonRecord rec;
    rec.id = id, rec.a = a_name, rec.b = b_name, rec.gating = gating;
    const GateRegion& exact = plan.regions.front();
    rec.tolerance =
        Tolerance{exact.abs, exact.rel, plan.band_percent, plan.interior_percent, plan.source};
    try {
        compare::CompareOptions o;
        o.object_id = ids;
        o.object_id_source = "native raytrace object ids, with shadow edges and creases as edges";
        if (only) o.user_mask = *only;
        const compare::CompareResult r = compare::compare_images(a, b, o, reporting_gates(plan));
        const PlanOutcome outcome = evaluate_plan(plan, a, b, only);
        const fs::path dir = c.options.out / rel_dir;
        fs::create_directories(dir);
        const double scale = compare::default_scale(r);
        // compare's own page of the pair (A/B flip, zoom, its maps), named by the renders.
        compare::CompareResult named = r;
        named.a.path = a_name, named.b.path = b_name;
        compare::write_html(dir, named, a, b, scale);
        rec.maps.emplace();
        rec.maps->abs = rel_dir + "/abs.png", rec.maps->signed_map = rel_dir + "/signed.png";
        if (!r.flip.v.empty()) rec.maps->flip = rel_dir + "/flip.png";
        rec.maps->viewer = rel_dir + "/index.html";
        compare::write_png(dir / "gate.png",
                           gate_map_image(gate_ratio(plan, a, b, only), a.width, a.height));
        rec.maps->gate = rel_dir + "/gate.png";
        rec.map_scale = scale;
        // NaN or Inf anywhere fails whatever the regions say.
        compare::Verdict measured = outcome.verdict;
        std::string reason = outcome.reason;
        for (const auto& check : r.evaluation.checks)
            if (check.test == "nonfinite" && check.outcome == compare::Verdict::fail)
                measured = compare::Verdict::fail, reason = check.message;
        rec.measured_verdict = verdict_from_compare(measured);
        if (c.options.keep_exr || measured == compare::Verdict::fail) {
            write_input_exr(a, dir / "a.exr"), write_input_exr(b, dir / "b.exr");
            rec.maps->a_exr = rel_dir + "/a.exr", rec.maps->b_exr = rel_dir + "/b.exr";
        }
        rec.verdict = gating ? *rec.measured_verdict : Verdict::info;
        if (!gating) reason = "informational (not gated): " + reason;
        rec.reason = reason;
        rec.gates = plan_json(plan, outcome);
        rec.metrics = Json::parse(compare::to_json(r));
    } catch (const std::exception& e) {
        rec.verdict = Verdict::error;
        rec.reason = std::string("could not compare: ") + e.what();
    }
    return rec;
}

}  // namespace shadecheck::validate
