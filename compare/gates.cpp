#include "compare/gates.h"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

#include "compare/compare.h"

namespace shadecheck::compare {

std::string to_string(Verdict v) {
    switch (v) {
        case Verdict::pass: return "PASS";
        case Verdict::warn: return "WARNING";
        case Verdict::fail: return "FAILURE";
    }
    return "?";
}

namespace {

double* field(Gate& g, const std::string& key) {
    if (key == "fail") return &g.fail;
    if (key == "warn") return &g.warn;
    if (key == "fail-percent") return &g.fail_percent;
    if (key == "warn-percent") return &g.warn_percent;
    if (key == "hard-fail") return &g.hard_fail;
    if (key == "hard-warn") return &g.hard_warn;
    if (key == "fail-relative") return &g.fail_relative;
    if (key == "warn-relative") return &g.warn_relative;
    if (key == "fail-flip") return &g.fail_flip;
    if (key == "warn-flip") return &g.warn_flip;
    return nullptr;
}

double parse_number(const std::string& text, const std::string& spec) {
    if (text == "inf" || text == "off") return Gate::off;
    std::size_t used = 0;
    double v = 0;
    try {
        v = std::stod(text, &used);
    } catch (...) {
        used = 0;
    }
    if (used != text.size() || text.empty() || v < 0)
        throw std::invalid_argument(fmt::format(
            "--mask-gate '{}': '{}' is not a non-negative number (or inf)", spec, text));
    return v;
}

/// compare_images() puts over_requests(gate) first in every mask's counts:
/// index 0 is the fail threshold, 1 the warn threshold.
const OverCount* find_over(const PixelMetrics& m, std::size_t index) {
    return index < m.over.size() ? &m.over[index] : nullptr;
}

struct Level {
    Verdict verdict;
    const char* name;
    std::size_t index;
    double threshold, percent, hard, relative, flip;
};

void check_level(Evaluation& ev, const MaskResult& m, const Level& l) {
    const std::string mask = m.name, lvl = l.name;
    if (const OverCount* o = find_over(m.metrics, l.index)) {
        const bool bad = o->percent > l.percent;
        ev.checks.push_back({mask, lvl, bad ? l.verdict : Verdict::pass, o->percent, l.percent,
                             fmt::format("{}: {} of {} pixels ({:.4g}%) have |B-A| > {:g}{} "
                                         "(--{}-percent {:g})",
                                         mask, o->pixels, m.metrics.pixels, o->percent,
                                         l.threshold,
                                         l.relative > 0 ? fmt::format(" and relative > {:g}", l.relative) : "",
                                         lvl, l.percent)});
    }
    if (l.hard < Gate::off) {
        const double v = m.metrics.max_abs.error;
        ev.checks.push_back({mask, "hard-" + lvl, v > l.hard ? l.verdict : Verdict::pass, v, l.hard,
                             fmt::format("{}: max |B-A| {:.6g} at ({}, {}) {} vs --hard-{} {:g}",
                                         mask, v, m.metrics.max_abs.x, m.metrics.max_abs.y,
                                         m.metrics.max_abs.channel, lvl, l.hard)});
    }
    if (l.flip < Gate::off && m.flip_mean) {
        const double v = *m.flip_mean;
        ev.checks.push_back({mask, lvl + "-flip", v > l.flip ? l.verdict : Verdict::pass, v, l.flip,
                             fmt::format("{}: mean FLIP {:.4g} vs --{}-flip {:g}", mask, v, lvl, l.flip)});
    }
}

}  // namespace

void apply_gate_spec(GateSet& gates, const std::string& spec) {
    const auto colon = spec.find(':');
    if (colon == std::string::npos || colon == 0)
        throw std::invalid_argument(
            fmt::format("--mask-gate '{}': expected MASK:KEY=VALUE[,KEY=VALUE...]", spec));
    const std::string mask = spec.substr(0, colon);
    Gate g = gates.masks.count(mask) ? gates.masks.at(mask) : gates.masks.at("all");
    std::string rest = spec.substr(colon + 1);
    while (!rest.empty()) {
        const auto comma = rest.find(',');
        const std::string item = rest.substr(0, comma);
        rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
        const auto eq = item.find('=');
        double* f = eq == std::string::npos ? nullptr : field(g, item.substr(0, eq));
        if (!f)
            throw std::invalid_argument(fmt::format(
                "--mask-gate '{}': '{}' is not KEY=VALUE with KEY one of fail, warn, fail-percent, "
                "warn-percent, hard-fail, hard-warn, fail-relative, warn-relative, fail-flip, "
                "warn-flip",
                spec, item));
        *f = parse_number(item.substr(eq + 1), spec);
    }
    gates.masks[mask] = g;
}

std::vector<OverRequest> over_requests(const Gate& gate) {
    return {{gate.fail, gate.fail_relative}, {gate.warn, gate.warn_relative}};
}

Evaluation evaluate(const CompareResult& result, const GateSet& gates) {
    Evaluation ev;
    for (const auto& [name, gate] : gates.masks) {
        const MaskResult* m = find_mask(result, name);
        if (!m) {
            ev.checks.push_back({name, "mask", Verdict::fail, 0, 0,
                                 fmt::format("{}: a gate is set but the mask is unavailable ({})",
                                             name, result.mask_source)});
            continue;
        }
        check_level(ev, *m, {Verdict::fail, "fail", 0, gate.fail, gate.fail_percent, gate.hard_fail,
                             gate.fail_relative, gate.fail_flip});
        check_level(ev, *m, {Verdict::warn, "warn", 1, gate.warn, gate.warn_percent, gate.hard_warn,
                             gate.warn_relative, gate.warn_flip});
    }
    if (const MaskResult* all = find_mask(result, "all")) {
        const std::size_t bad = all->metrics.nonfinite_a + all->metrics.nonfinite_b;
        ev.checks.push_back(
            {"all", "nonfinite", bad && !gates.allow_nonfinite ? Verdict::fail : Verdict::pass,
             double(bad), 0,
             fmt::format("all: NaN/Inf pixels: {} in A, {} in B{}", all->metrics.nonfinite_a,
                         all->metrics.nonfinite_b,
                         gates.allow_nonfinite ? " (allowed by --allow-nonfinite)" : "")});
    }
    for (const auto& c : ev.checks) ev.verdict = std::max(ev.verdict, c.outcome);
    return ev;
}

}  // namespace shadecheck::compare
