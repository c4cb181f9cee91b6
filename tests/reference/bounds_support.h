#pragma once
// Shared by the bounds tests (tests/reference/bounds_test.cpp for POV-Ray,
// tests/blender/bounds_test.cpp for Blender): every fidelity row of a
// built-in scene that states a bound is measured on the pixels of its
// subject, as validate gates it, and held both ways: the worst error must lie
// within the bound, and the bound within kTightFactor of that worst error
// unless the row's `why` says why not after kNotTightMarker.
#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <string>

#include "tests/reference/povray_support.h"

namespace shadecheck::test {

/// What validate allows on exact pixels; a bound no larger is below what any
/// comparison can resolve, so it needs no measurement to be tight.
inline constexpr double kExactGate = 2e-5;
/// A bound may be at most this many times its measured worst error...
inline constexpr double kTightFactor = 3;
/// ...unless its row's `why` holds this text followed by the reason.
inline constexpr const char* kNotTightMarker = "not tight:";
/// The floor of |native| in relative errors (as validate's relative gates).
inline constexpr double kRelativeFloor = 0.01;

/// "objects[3]" → 3, "lights[1]" → 1 for the given prefix; -1 otherwise.
inline int subject_index(const std::string& subject, const std::string& prefix) {
    if (subject.rfind(prefix + "[", 0) != 0 || subject.back() != ']') return -1;
    return std::stoi(subject.substr(prefix.size() + 1));
}

/// The rows with a bound: approximate ones, and exact ones stating a residual.
inline std::vector<const exporters::FidelityEntry*> bounded_rows(
    const exporters::FidelityTable& t) {
    std::vector<const exporters::FidelityEntry*> out;
    for (const exporters::FidelityEntry& e : t.entries)
        if (e.bound && e.status != exporters::Fidelity::unsupported) out.push_back(&e);
    return out;
}

/// The scene with light k alone: no ambient, background or depth cue, so a
/// pixel is non-zero exactly where that light reaches it.
inline scene::Scene light_only(const scene::Scene& s, int k) {
    scene::Scene out = s;
    out.name = fmt::format("{}-light{}", s.name, k);
    out.lights = {s.lights[std::size_t(k)]};
    out.ambient = Color::Zero();
    out.background = Color::Zero();
    out.depth_cue.reset();
    return out;
}

/// Pixels of a light-only native render that the light reaches.
inline std::vector<bool> lit_mask(const renderer::Render& light_only_native) {
    std::vector<bool> m(light_only_native.object_id.size());
    for (std::size_t p = 0; p < m.size(); ++p)
        for (std::size_t c = 0; c < 3; ++c) m[p] = m[p] || light_only_native.rgb[3 * p + c] > 0;
    return m;
}

/// Interior pixels of `row`'s subject (an object's own pixels, a material's
/// objects' pixels, the pixels a light reaches given `lit`, else every pixel)
/// less the pixels of other objects (or materials) whose own row is
/// approximate or unsupported: their errors are those rows' to answer for.
inline std::vector<bool> row_region(const scene::Scene& s, const exporters::FidelityTable& t,
                                    const exporters::FidelityEntry& row,
                                    const renderer::Render& native,
                                    const std::vector<bool>& interior,
                                    const std::vector<bool>* lit) {
    // By object id (object i is id i + 1).
    const auto objects_of = [&](const exporters::FidelityEntry& e) {
        std::vector<bool> ids(s.objects.size() + 1);
        const int o = subject_index(e.subject, "objects"),
                  m = subject_index(e.subject, "materials");
        for (std::size_t i = 0; i < s.objects.size(); ++i)
            ids[i + 1] = int(i) == o || (m >= 0 && s.objects[i].material == m);
        return ids;
    };
    std::vector<bool> owned_elsewhere(s.objects.size() + 1);
    for (const exporters::FidelityEntry& e : t.entries) {
        if (&e == &row || e.status == exporters::Fidelity::exact) continue;
        const std::vector<bool> ids = objects_of(e);
        for (std::size_t i = 0; i < ids.size(); ++i)
            owned_elsewhere[i] = owned_elsewhere[i] || ids[i];
    }
    const std::vector<bool> own = objects_of(row);
    const bool restricted = std::find(own.begin(), own.end(), true) != own.end();
    std::vector<bool> region(interior.size());
    for (std::size_t p = 0; p < region.size(); ++p) {
        const auto id = std::size_t(native.object_id[p]);
        const bool mine = id < own.size() && own[id];
        bool in = interior[p] && (!restricted || mine);
        if (lit) in = in && (*lit)[p];
        if (id < owned_elsewhere.size() && owned_elsewhere[id] && !mine) in = false;
        region[p] = in;
    }
    return region;
}

struct RowMeasurement {
    double measured = 0;  ///< worst |ref − native| (absolute rows) or that / max(|native|, floor)
    double native_max = 0;  ///< largest |native| in the region
    std::size_t pixels = 0;
    int worst_i = 0, worst_j = 0;
    double native_at_worst = 0, ref_at_worst = 0;
    /// The largest |ref − native| − bound·scale over the pixels (scale 1, or
    /// max(|native|, floor) for relative rows): what a per-pixel gate of the
    /// bound leaves to the exact gate and the output precision.
    double excess = -1e300;
};

inline RowMeasurement measure(const exporters::Bound& bound, const renderer::Render& native,
                              const reference::LinearImage& ref, const std::vector<bool>& region) {
    REQUIRE(ref.width == native.width);
    REQUIRE(ref.height == native.height);
    RowMeasurement m;
    for (std::size_t p = 0; p < region.size(); ++p) {
        if (!region[p]) continue;
        ++m.pixels;
        for (std::size_t c = 0; c < 3; ++c) {
            const double n = native.rgb[3 * p + c], r = ref.rgb[3 * p + c];
            m.native_max = std::max(m.native_max, std::abs(n));
            double e = std::abs(r - n);
            const double scale = bound.kind == exporters::BoundKind::relative
                                     ? std::max(std::abs(n), kRelativeFloor)
                                     : 1.0;
            m.excess = std::max(m.excess, e - bound.value * scale);
            e /= scale;
            if (e > m.measured) {
                m.measured = e;
                m.worst_i = int(p % std::size_t(native.width));
                m.worst_j = int(p / std::size_t(native.width));
                m.native_at_worst = n;
                m.ref_at_worst = r;
            }
        }
    }
    return m;
}

/// The bound in absolute image units over the region (a relative bound
/// times the largest native value there).
inline double absolute_size(const exporters::Bound& b, const RowMeasurement& m) {
    return b.kind == exporters::BoundKind::absolute
               ? b.value
               : b.value * std::max(m.native_max, kRelativeFloor);
}

/// One line of the bounds table: scene, renderer, row, bound, measured, ratio.
inline std::string table_line(const std::string& scene, const std::string& renderer,
                              const exporters::FidelityEntry& row, const RowMeasurement& m) {
    return fmt::format(
        "| {} | {} | {} {} | {} | {:.3g} {} | {:.3g} | {} | {} px |", scene, renderer, row.feature,
        row.subject, exporters::to_string(row.status), row.bound->value,
        exporters::to_string(row.bound->kind), m.measured,
        m.measured > 0 ? fmt::format("{:.2f}", row.bound->value / m.measured) : std::string("-"),
        m.pixels);
}

/// Holds one row both ways. Per pixel the error may exceed the bound only by
/// the exact gate and the reference's output precision (`precision`,
/// absolute), as validate allows on top of it; the bound may exceed
/// kTightFactor × the worst error only when the row says why, or when the
/// bound is no larger than the exact gate (nothing finer can be resolved).
inline void check_row(const std::string& scene, const exporters::FidelityEntry& row,
                      const RowMeasurement& m, double precision) {
    const exporters::Bound& b = *row.bound;
    INFO(fmt::format(
        "{}: {} {} bound {:.4g} {}, measured {:.4g} at ({}, {}) (native {:.7g}, "
        "reference {:.7g}) over {} pixels, {:.3g} beyond the bound; why: {}",
        scene, row.feature, row.subject, b.value, exporters::to_string(b.kind), m.measured,
        m.worst_i, m.worst_j, m.native_at_worst, m.ref_at_worst, m.pixels, m.excess, row.why));
    CHECK(m.excess <= kExactGate + precision);
    const bool below_gate = absolute_size(b, m) <= kExactGate;
    const bool says_why = row.why.find(kNotTightMarker) != std::string::npos;
    if (!below_gate && !says_why) {
        CHECK(m.pixels > 0);
        CHECK(b.value <= kTightFactor * m.measured);
    }
}

/// The light rows whose bound is above the exact gate: each is measured on
/// its own light-only render (so the error is relative to that light's term).
inline std::vector<int> lights_to_isolate(const exporters::FidelityTable& t) {
    std::vector<int> out;
    for (const exporters::FidelityEntry* row : bounded_rows(t)) {
        const int k = subject_index(row->subject, "lights");
        if (k >= 0 && row->status == exporters::Fidelity::approximate) out.push_back(k);
    }
    return out;
}

/// A reference render and its output precision (absolute; 0 for float).
struct Reference {
    reference::LinearImage image;
    double precision = 0;
};

/// Measures and checks every bounded row of one scene's table: `ref` is the
/// reference render of `s`; `light_refs[k]` that of light_only(s, k) for
/// each k of lights_to_isolate. Returns the table lines.
inline std::vector<std::string> check_scene_bounds(const scene::Scene& s,
                                                   const exporters::FidelityTable& t,
                                                   const Reference& ref,
                                                   const std::map<int, Reference>& light_refs) {
    const renderer::Render native = render_native(s, std::nullopt, scene::Method::raytrace);
    const std::vector<bool> shadowed = shadow_mask(s, scene::Method::raytrace);
    const std::vector<bool> interior = interior_mask(native, &shadowed);
    // Pixels that an isolated (approximate) light reaches: its row's, not the scene-wide rows'.
    std::vector<bool> isolated(interior.size());
    std::map<int, std::pair<renderer::Render, std::vector<bool>>> light_natives;
    for (const auto& [k, img] : light_refs) {
        renderer::Render n = render_native(light_only(s, k), std::nullopt, scene::Method::raytrace);
        std::vector<bool> lit = lit_mask(n);
        for (std::size_t p = 0; p < lit.size(); ++p) isolated[p] = isolated[p] || lit[p];
        light_natives.emplace(k, std::make_pair(std::move(n), std::move(lit)));
    }
    std::vector<std::string> lines;
    for (const exporters::FidelityEntry* row : bounded_rows(t)) {
        const int k = subject_index(row->subject, "lights");
        RowMeasurement m;
        double precision = ref.precision;
        if (const auto it = light_natives.find(k); it != light_natives.end()) {
            const auto& [n, lit] = it->second;
            m = measure(*row->bound, n, light_refs.at(k).image,
                        row_region(s, t, *row, n, interior, &lit));
            precision = light_refs.at(k).precision;
        } else if (k >= 0) {
            const std::vector<bool> lit =
                lit_mask(render_native(light_only(s, k), std::nullopt, scene::Method::raytrace));
            m = measure(*row->bound, native, ref.image,
                        row_region(s, t, *row, native, interior, &lit));
        } else {
            std::vector<bool> region = row_region(s, t, *row, native, interior, nullptr);
            if (subject_index(row->subject, "objects") < 0 &&
                subject_index(row->subject, "materials") < 0)
                for (std::size_t p = 0; p < region.size(); ++p)
                    region[p] = region[p] && !isolated[p];
            m = measure(*row->bound, native, ref.image, region);
        }
        lines.push_back(table_line(s.name, t.renderer, *row, m));
        check_row(s.name, *row, m, precision);
    }
    return lines;
}

}  // namespace shadecheck::test
