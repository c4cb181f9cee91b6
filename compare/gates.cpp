#include "compare/gates.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "compare/compare.h"

namespace shadecheck::compare {

std::string to_string(Verdict v) {
    switch (v) {
        case Verdict::pass:
            return "PASS";
        case Verdict::warn:
            return "WARNING";
        case Verdict::fail:
            return "FAILURE";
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
    if (key == "allow-failures") return &g.allow_failures;
    return nullptr;
}

const std::vector<std::string>& gate_keys() {
    static const std::vector<std::string> keys = {"fail",          "warn",          "fail-percent",
                                                  "warn-percent",  "hard-fail",     "hard-warn",
                                                  "fail-relative", "warn-relative", "fail-flip",
                                                  "warn-flip",     "allow-failures"};
    return keys;
}

bool off_is_infinite(const std::string& key) {
    return key == "hard-fail" || key == "hard-warn" || key == "fail-flip" || key == "warn-flip";
}

bool is_relative(const std::string& key) {
    return key == "fail-relative" || key == "warn-relative";
}

bool is_count(const std::string& key) {
    return key == "allow-failures";
}

bool is_percent(const std::string& key) {
    return key == "fail-percent" || key == "warn-percent";
}

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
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
    double allow = 0;  ///< --allow-failures (fail level only)
};

/// idiff's -allowfailures: true when the count over the fail threshold is
/// within the allowance, which then overrides the fail and hard-fail tests.
bool allowed(const Level& l, const PixelMetrics& m) {
    const OverCount* o = find_over(m, l.index);
    return l.allow > 0 && o && double(o->pixels) <= l.allow;
}

void check_level(Evaluation& ev, const MaskResult& m, const Level& l) {
    const std::string mask = m.name, lvl = l.name;
    const bool allow = allowed(l, m.metrics);
    const std::string allowance =
        allow ? fmt::format(" (passes: within --allow-failures {:g})", l.allow) : "";
    if (const OverCount* o = find_over(m.metrics, l.index)) {
        const bool bad = o->percent > l.percent && !allow;
        ev.checks.push_back(
            {mask, lvl, bad ? l.verdict : Verdict::pass, o->percent, l.percent,
             fmt::format("{}: {} of {} pixels ({:.4g}%) have |B-A| > {:g}{} "
                         "(--{}-percent {:g}){}",
                         mask, o->pixels, m.metrics.pixels, o->percent, l.threshold,
                         l.relative > 0 ? fmt::format(" and relative > {:g}", l.relative) : "", lvl,
                         l.percent, allowance)});
    }
    if (l.hard < Gate::off) {
        const double v = m.metrics.max_abs.error;
        ev.checks.push_back({mask, "hard-" + lvl, v > l.hard && !allow ? l.verdict : Verdict::pass,
                             v, l.hard,
                             fmt::format("{}: max |B-A| {:.6g} at ({}, {}) {} vs --hard-{} {:g}{}",
                                         mask, v, m.metrics.max_abs.x, m.metrics.max_abs.y,
                                         m.metrics.max_abs.channel, lvl, l.hard, allowance)});
    }
    if (l.flip < Gate::off && m.flip_mean) {
        const double v = *m.flip_mean;
        ev.checks.push_back(
            {mask, lvl + "-flip", v > l.flip ? l.verdict : Verdict::pass, v, l.flip,
             fmt::format("{}: mean FLIP {:.4g} vs --{}-flip {:g}", mask, v, lvl, l.flip)});
    }
}

/// A gate that could pass by default fails instead: one holding a NaN
/// threshold (set through the library; the parsers refuse it), and one whose
/// mask compared no pixels. False when the mask's tests would mean nothing.
bool usable(Evaluation& ev, const std::string& name, Gate gate, const MaskResult& m) {
    bool ok = true;
    for (const std::string& key : gate_keys())
        if (std::isnan(*field(gate, key))) {
            ev.checks.push_back(
                {name, "gate", Verdict::fail, 0, 0,
                 fmt::format("{}: the gate's {} is NaN: no value is ever over a NaN "
                             "threshold, so the gate could never fail",
                             name, key)});
            ok = false;
        }
    if (m.metrics.pixels == 0) {
        const std::string why =
            m.metrics.mask_pixels == 0
                ? fmt::format("the mask is empty: {}", m.description)
                : fmt::format("none of its {} pixels is finite in both images; {}",
                              m.metrics.mask_pixels, m.description);
        ev.checks.push_back({name, "mask", Verdict::fail, 0, 0,
                             fmt::format("{}: compared no pixels ({})", name, why)});
        ok = false;
    }
    return ok;
}

}  // namespace

double parse_gate_value(const std::string& key, const std::string& text) {
    const std::string word = lower(text);
    if (word == "off" && (is_relative(key) || is_count(key))) return 0.0;
    if ((word == "off" || word == "inf") && off_is_infinite(key)) return Gate::off;
    char* end = nullptr;
    const double v = text.empty() ? 0.0 : std::strtod(text.c_str(), &end);
    const std::string expected =
        off_is_infinite(key) ? "a number >= 0, or inf/off to switch the test off"
        : is_relative(key)   ? "a finite number >= 0, or off (0: no relative test)"
        : is_percent(key)    ? "a percentage from 0 to 100"
        : is_count(key)      ? "a whole number of pixels >= 0, or off (0)"
                             : "a finite number >= 0";
    if (text.empty() || end != text.c_str() + text.size())
        throw std::invalid_argument(fmt::format("{}: expected {}, got '{}'", key, expected, text));
    if (std::isnan(v))
        throw std::invalid_argument(
            fmt::format("{}: expected {}, got '{}': no value is ever over a NaN threshold, so the "
                        "gate could never fail",
                        key, expected, text));
    if (std::isinf(v) && v > 0 && !off_is_infinite(key))
        throw std::invalid_argument(fmt::format(
            "{}: expected {}, got '{}': an infinite {} makes a gate that can never fail", key,
            expected, text, is_percent(key) ? "percentage" : "threshold"));
    if (v < 0)
        throw std::invalid_argument(fmt::format("{}: expected {}, got '{}'", key, expected, text));
    if (is_count(key) && v != std::floor(v))
        throw std::invalid_argument(fmt::format("{}: expected {}, got '{}'", key, expected, text));
    if (is_percent(key) && v > 100)
        throw std::invalid_argument(
            fmt::format("{}: expected {}, got '{}': more than 100% of the pixels can never be over",
                        key, expected, text));
    return v;
}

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
                "warn-flip, allow-failures",
                spec, item));
        try {
            *f = parse_gate_value(item.substr(0, eq), item.substr(eq + 1));
        } catch (const std::invalid_argument& e) {
            throw std::invalid_argument(fmt::format("--mask-gate '{}': {}", spec, e.what()));
        }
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
        if (!usable(ev, name, gate, *m)) continue;
        check_level(ev, *m,
                    {Verdict::fail, "fail", 0, gate.fail, gate.fail_percent, gate.hard_fail,
                     gate.fail_relative, gate.fail_flip, gate.allow_failures});
        check_level(ev, *m,
                    {Verdict::warn, "warn", 1, gate.warn, gate.warn_percent, gate.hard_warn,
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
