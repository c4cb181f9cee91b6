// Gates per region: which fidelity rows apply at each pixel, and the count of
// pixels over their own thresholds, region by region and on the edge band.
#include "validate/gate_plan.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

namespace shadecheck::validate {

namespace {

/// Tight threshold for exact features: single-precision arithmetic on both sides.
constexpr double kExact = 2e-5;
/// The floor under |A| in the relative test (compare's relative_floor).
constexpr double kRelativeFloor = 0.01;

/// "objects[3]" -> 3 when `text` is exactly PREFIX[N]; −1 otherwise.
int indexed(const std::string& text, const std::string& prefix) {
    if (text.size() < prefix.size() + 3 || text.compare(0, prefix.size(), prefix) != 0 ||
        text[prefix.size()] != '[' || text.back() != ']')
        return -1;
    const std::string digits = text.substr(prefix.size() + 1, text.size() - prefix.size() - 2);
    if (digits.empty() || digits.size() > 6 ||
        !std::all_of(digits.begin(), digits.end(), [](char ch) { return ch >= '0' && ch <= '9'; }))
        return -1;
    return std::stoi(digits);
}

GateRow gate_row(const std::string& renderer, const exporters::FidelityEntry& e) {
    GateRow r{renderer, e};
    if (const int i = indexed(e.subject, "objects"); i >= 0)
        r.scope = GateRow::Scope::object, r.index = i;
    else if (const int k = indexed(e.subject, "lights"); k >= 0)
        r.scope = GateRow::Scope::light, r.index = k;
    else if (const int m = indexed(e.subject, "materials"); m >= 0)
        r.scope = GateRow::Scope::material, r.index = m;
    return r;
}

std::uint32_t light_bit(int k) {
    return std::uint32_t(1) << std::min(k, 31);
}

bool applies(const GateRow& row, std::size_t p, const SubjectMaps& s) {
    switch (row.scope) {
        case GateRow::Scope::scene:
            return true;
        case GateRow::Scope::object:
            return std::lround(s.object_id[p]) == row.index + 1;
        case GateRow::Scope::light:
            return !s.reach.empty() && (s.reach[p] & light_bit(row.index));
        case GateRow::Scope::material: {
            const long id = std::lround(s.object_id[p]);
            if (id <= 0 || std::size_t(id) > s.materials_of_object.size()) return false;
            const auto& used = s.materials_of_object[std::size_t(id - 1)];
            return std::find(used.begin(), used.end(), row.index) != used.end();
        }
    }
    return false;
}

void add_bound(double& abs, double& rel, const exporters::Bound& b) {
    (b.kind == exporters::BoundKind::absolute ? abs : rel) += b.value;
}

std::size_t pixel_count(const SubjectMaps& s) {
    return std::size_t(s.width) * std::size_t(s.height);
}

}  // namespace

std::vector<std::vector<int>> materials_of_objects(const scene::Scene& s) {
    std::vector<std::vector<int>> out;
    for (const scene::Object& o : s.objects) {
        std::vector<int> used = {o.material};
        for (const int m : o.mesh.material_ids)
            if (std::find(used.begin(), used.end(), m) == used.end()) used.push_back(m);
        out.push_back(std::move(used));
    }
    return out;
}

std::vector<int> lights_named(const std::vector<const exporters::FidelityTable*>& tables) {
    std::vector<int> out;
    for (const auto* t : tables)
        for (const auto& e : t->entries)
            if (const int k = indexed(e.subject, "lights");
                k >= 0 && e.bound && e.status != exporters::Fidelity::unsupported &&
                std::find(out.begin(), out.end(), k) == out.end())
                out.push_back(k);
    return out;
}

std::vector<std::uint32_t> light_reach(const scene::Scene& s, const std::vector<int>& lights) {
    std::vector<std::uint32_t> bits(std::size_t(s.image.width) * std::size_t(s.image.height), 0);
    renderer::RenderOptions o;
    o.method = scene::Method::raytrace;
    o.shadows = s.render.shadows == scene::ShadowMode::none ? scene::ShadowMode::none
                                                            : scene::ShadowMode::ray;
    for (const int k : lights) {
        if (k < 0 || std::size_t(k) >= s.lights.size()) continue;
        scene::Scene one = s;
        one.lights = {s.lights[std::size_t(k)]};
        one.ambient = Color::Zero();
        one.background = Color::Zero();
        if (one.depth_cue) one.depth_cue->color = Color::Zero();
        const renderer::Render r = renderer::render(one, o);
        for (std::size_t p = 0; p < bits.size(); ++p)
            if (r.rgb[3 * p] > 0 || r.rgb[3 * p + 1] > 0 || r.rgb[3 * p + 2] > 0)
                bits[p] |= light_bit(k);
    }
    return bits;
}

GatePlan plan_from_fidelity(const std::vector<const exporters::FidelityTable*>& tables,
                            const SubjectMaps& subjects, const std::string& source) {
    GatePlan plan;
    plan.source = source;
    plan.band = subjects.band;
    plan.band_percent = kBandPercentFidelity;
    double abs = kExact, rel = kExact;
    for (const auto* t : tables)
        for (const auto& e : t->entries) {
            if (e.status == exporters::Fidelity::unsupported || !e.bound) continue;
            plan.rows.push_back(gate_row(t->renderer, e));
            if (plan.rows.back().scope == GateRow::Scope::scene) add_bound(abs, rel, *e.bound);
        }
    // Pixels are classed by the set of scoped rows that apply to them.
    std::map<std::vector<std::size_t>, std::uint16_t> classes;
    const auto region_for = [&](const std::vector<std::size_t>& rows) -> std::uint16_t {
        if (auto it = classes.find(rows); it != classes.end()) return it->second;
        GateRegion g;
        g.rows = rows;
        g.abs = abs, g.rel = rel;
        std::vector<std::string> names;
        for (const std::size_t i : rows) {
            add_bound(g.abs, g.rel, *plan.rows[i].entry.bound);
            const std::string& subject = plan.rows[i].entry.subject;
            if (std::find(names.begin(), names.end(), subject) == names.end())
                names.push_back(subject);
        }
        g.name = rows.empty() ? "exact" : fmt::format("{}", fmt::join(names, " + "));
        // A relative bound is a maximum found by sampling (the POV-Ray fade fit:
        // 1025 distances) and meets the output quantisation on top: 1% of it as margin.
        g.rel *= 1.01;
        if (plan.regions.size() > std::numeric_limits<std::uint16_t>::max())
            throw std::length_error(
                fmt::format("more than {} combinations of fidelity rows in one image: too many to "
                            "gate per region",
                            std::numeric_limits<std::uint16_t>::max()));
        plan.regions.push_back(std::move(g));
        const auto id = std::uint16_t(plan.regions.size() - 1);
        classes.emplace(rows, id);
        return id;
    };
    region_for({});
    const std::size_t n = pixel_count(subjects);
    plan.region_of.assign(n, 0);
    std::vector<std::size_t> rows;
    for (std::size_t p = 0; p < n; ++p) {
        rows.clear();
        for (std::size_t i = 0; i < plan.rows.size(); ++i)
            if (plan.rows[i].scope != GateRow::Scope::scene && applies(plan.rows[i], p, subjects))
                rows.push_back(i);
        plan.region_of[p] = region_for(rows);
    }
    return plan;
}

GatePlan plan_uniform(double abs, double rel, double interior_percent, double band_percent,
                      const SubjectMaps& subjects, const std::string& source) {
    GatePlan plan;
    plan.source = source;
    plan.band = subjects.band;
    plan.interior_percent = interior_percent;
    plan.band_percent = band_percent;
    plan.regions.push_back({"exact", {}, abs, rel});
    plan.region_of.assign(pixel_count(subjects), 0);
    return plan;
}

compare::GateSet reporting_gates(const GatePlan& plan) {
    compare::Gate all;
    all.fail = all.warn = plan.regions.front().abs;
    all.fail_relative = all.warn_relative = plan.regions.front().rel;
    all.fail_percent = all.warn_percent = 100.0;
    compare::GateSet g;
    g.masks["all"] = all;
    return g;
}

PlanOutcome evaluate_plan(const GatePlan& plan, const compare::Image& a, const compare::Image& b,
                          const std::vector<std::uint8_t>* only) {
    PlanOutcome out;
    const std::size_t nc = a.channels.size(), n = a.pixel_count();
    out.regions.reserve(plan.regions.size());
    for (const GateRegion& g : plan.regions) {
        RegionOutcome r;
        r.name = g.name, r.rows = g.rows, r.abs = g.abs, r.rel = g.rel;
        out.regions.push_back(std::move(r));
    }
    for (std::size_t p = 0; p < n; ++p) {
        if (only && !(*only)[p]) continue;
        RegionOutcome& r = out.regions[plan.region_of[p]];
        const bool band = !plan.band.empty() && plan.band[p];
        bool over = false;
        double worst = 0, worst_rel = 0;
        for (std::size_t c = 0; c < nc; ++c) {
            const double va = a.pixels[p * nc + c], vb = b.pixels[p * nc + c];
            const double d = std::abs(vb - va);
            if (!std::isfinite(d)) {
                over = true;
                continue;
            }
            const double rel = d / std::max(std::abs(va), kRelativeFloor);
            over |= d > r.abs && rel > r.rel;
            worst = std::max(worst, d), worst_rel = std::max(worst_rel, rel);
        }
        if (band) {
            ++r.band_pixels, r.band_over += over;
            continue;
        }
        ++r.pixels, r.over += over;
        if (worst > r.max_abs || r.max_x < 0)
            r.max_abs = worst, r.max_x = int(p % std::size_t(a.width)),
            r.max_y = int(p / std::size_t(a.width));
        r.max_rel = std::max(r.max_rel, worst_rel);
    }
    // The checks: every region's non-band pixels, then the band as a whole.
    std::string pass_summary;
    for (RegionOutcome& r : out.regions) {
        out.band_pixels += r.band_pixels, out.band_over += r.band_over;
        const double allowed = plan.interior_percent / 100.0 * double(r.pixels);
        const std::string what = fmt::format(
            "{}: {} of {} pixels have |B-A| > {:.3g} and relative > {:.3g} (max {:.3g} at ({}, "
            "{}))",
            r.name, r.over, r.pixels, r.abs, r.rel, r.max_abs, r.max_x, r.max_y);
        if (double(r.over) > allowed) {
            r.verdict = compare::Verdict::fail;
            r.message =
                what + (plan.interior_percent > 0 ? fmt::format("; {:g}% ({:.0f} pixels) allowed",
                                                                plan.interior_percent, allowed)
                                                  : "; none allowed");
        } else if (plan.interior_percent > 0 && double(r.over) > allowed / 2) {
            r.verdict = compare::Verdict::warn;
            r.message =
                what + fmt::format("; over half of the {:g}% allowed", plan.interior_percent);
        } else {
            r.message = what;
        }
        if (r.pixels > 0)
            pass_summary += fmt::format("{}{} max {:.3g} within {:.3g}",
                                        pass_summary.empty() ? "" : "; ", r.name, r.max_abs, r.abs);
    }
    const double band_allowed = plan.band_percent / 100.0 * double(out.band_pixels);
    const std::string band_what =
        fmt::format("edge band: {} of {} pixels over their thresholds ({:g}% allowed)",
                    out.band_over, out.band_pixels, plan.band_percent);
    compare::Verdict band_verdict = compare::Verdict::pass;
    if (double(out.band_over) > band_allowed)
        band_verdict = compare::Verdict::fail;
    else if (double(out.band_over) > band_allowed / 2)
        band_verdict = compare::Verdict::warn;
    // The reason: the first failing region, else the band, else the first warning.
    for (const compare::Verdict level : {compare::Verdict::fail, compare::Verdict::warn}) {
        for (const RegionOutcome& r : out.regions)
            if (r.verdict == level && out.reason.empty()) out.reason = r.message;
        if (out.reason.empty() && band_verdict == level) out.reason = band_what;
        if (!out.reason.empty()) {
            out.verdict = level;
            break;
        }
    }
    if (out.reason.empty()) out.reason = pass_summary + "; " + band_what;
    // A comparison that compared nothing has shown nothing: never a pass.
    std::size_t compared = 0;
    for (const RegionOutcome& r : out.regions) compared += r.pixels;
    if (compared == 0) {
        out.verdict = compare::Verdict::fail;
        out.reason = fmt::format("compared no pixels outside the edge band ({} band pixels)",
                                 out.band_pixels);
    }
    return out;
}

Json plan_json(const GatePlan& plan, const PlanOutcome& outcome) {
    Json rows = Json::array();
    for (std::size_t i = 0; i < plan.rows.size(); ++i) {
        const GateRow& r = plan.rows[i];
        // The worst error (of the row's kind) over the non-band pixels where it applies.
        const bool absolute = r.entry.bound->kind == exporters::BoundKind::absolute;
        double measured = 0;
        std::size_t pixels = 0;
        for (const RegionOutcome& g : outcome.regions)
            if (r.scope == GateRow::Scope::scene ||
                std::find(g.rows.begin(), g.rows.end(), i) != g.rows.end()) {
                measured = std::max(measured, absolute ? g.max_abs : g.max_rel);
                pixels += g.pixels;
            }
        rows.push_back({{"renderer", r.renderer},
                        {"feature", r.entry.feature},
                        {"subject", r.entry.subject},
                        {"status", exporters::to_string(r.entry.status)},
                        {"bound", r.entry.bound->value},
                        {"kind", exporters::to_string(r.entry.bound->kind)},
                        {"pixels", pixels},
                        {"measured", measured}});
    }
    Json regions = Json::array();
    for (const RegionOutcome& r : outcome.regions)
        regions.push_back({{"name", r.name},
                           {"rows", r.rows},
                           {"abs", r.abs},
                           {"rel", r.rel},
                           {"pixels", r.pixels},
                           {"over", r.over},
                           {"band_pixels", r.band_pixels},
                           {"band_over", r.band_over},
                           {"max_abs", r.max_abs},
                           {"max_relative", r.max_rel},
                           {"max_at", {r.max_x, r.max_y}},
                           {"verdict", compare::to_string(r.verdict)},
                           {"message", r.message}});
    return {{"source", plan.source},
            {"rows", rows},
            {"regions", regions},
            {"band",
             {{"pixels", outcome.band_pixels},
              {"over", outcome.band_over},
              {"cap_percent", plan.band_percent}}},
            {"interior_percent", plan.interior_percent}};
}

}  // namespace shadecheck::validate
