// The output precision POV-Ray's files allow, as the runner states it:
// exposure-scaled 16-bit PNG (absolute k/131070) and half-float OpenEXR
// (relative 2^-11), both against a closed form.
#include <fmt/format.h>

#include <cmath>

#include "tests/reference/povray_support.h"

using namespace shadecheck;

namespace {

/// A plane z = 0 under an unattenuated point light of intensity 20 at
/// (0, 0, 1.5): I = kd·Ip·cos θ, up to 16, far above PNG's [0, 1].
const char* kBright = R"({"format": "shadecheck-scene/1", "name": "bright",
    "image": {"width": 32, "height": 32},
    "camera": {"type": "orthographic", "position": [0, 0, 5], "look_at": [0, 0, 0],
               "up": [0, 1, 0], "height": 4},
    "lights": [{"type": "point", "position": [0, 0, 1.5], "intensity": [20, 20, 20], "shadows": false}],
    "materials": {"wall": {"ka": 0, "kd": 0.8, "ks": 0}},
    "objects": [{"shape": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "size": 8, "material": "wall"}]})";

double closed_form(int i, int j) {
    const Vec3 P((i + 0.5) / 8 - 2, 2 - (j + 0.5) / 8, 0), light(0, 0, 1.5);
    return 0.8 * 20 * light.z() / (light - P).norm();
}

struct Errors {
    double max_abs = 0, max_rel = 0, max_value = 0;
};

Errors errors(const reference::PovrayResult& r) {
    Errors e;
    for (int j = 0; j < 32; ++j)
        for (int i = 0; i < 32; ++i) {
            const double expect = closed_form(i, j), got = r.image.at(i, j, 0);
            e.max_abs = std::max(e.max_abs, std::abs(got - expect));
            e.max_rel = std::max(e.max_rel, std::abs(got - expect) / expect);
            e.max_value = std::max(e.max_value, got);
        }
    return e;
}

}  // namespace

TEST_CASE(
    "povray precision: exposure-scaled 16-bit PNG keeps values above 1 to k/131070, and "
    "reaches a third of it") {
    const scene::Scene s = scene::parse_scene(kBright, "bright.json", ".");
    const reference::PovrayResult r = test::render_pov(s);
    const Errors e = errors(r);
    INFO(fmt::format("max {:.6g}, max |error| {:.3g}, stated {:.3g}", e.max_value, e.max_abs,
                     r.precision_bound));
    CHECK(e.max_value > 15);  // not clipped at 1
    CHECK_FALSE(r.precision_relative);
    // k is the half-float probe's maximum (1 + 2^-9), rounded up to 6 digits.
    CHECK(r.precision_bound ==
          Approx(e.max_value * (1 + std::ldexp(1.0, -9)) / 131070).epsilon(1e-3));
    CHECK(e.max_abs <= r.precision_bound + 1e-6 * e.max_value);  // float colours inside POV-Ray
    // The quantisation is real, and the stated bound within 3x of it (the rule
    // tests/reference/bounds_test.cpp holds every bounded row to).
    CHECK(e.max_abs >= r.precision_bound / 3);
    const auto& row = r.fidelity.entries.back();
    CHECK(row.feature == "output.precision");
    CHECK(row.bound->value == r.precision_bound);
}

TEST_CASE("povray precision: +FE writes half floats, relative error up to 2^-11") {
    const scene::Scene s = scene::parse_scene(kBright, "bright.json", ".");
    reference::PovrayOptions o = test::test_options();
    o.precision = reference::Precision::half;
    const reference::PovrayResult r = test::render_pov(s, {}, o);
    const Errors e = errors(r);
    INFO(fmt::format("max relative error {:.3g}", e.max_rel));
    CHECK(r.precision_relative);
    CHECK(r.precision_bound == std::ldexp(1.0, -11));
    CHECK(e.max_rel <= std::ldexp(1.0, -11) * (1 + 1e-3) + 1e-6);
    CHECK(e.max_rel >= std::ldexp(1.0, -13));  // half, not float
    CHECK(r.runs.size() == 1);                 // no exposure probe
}

TEST_CASE(
    "povray precision: a given exposure skips the probe, and an image brighter than it is "
    "re-rendered") {
    const scene::Scene s = scene::parse_scene(kBright, "bright.json", ".");
    reference::PovrayOptions o = test::test_options();
    o.exposure = 4;  // the image reaches 16: the first 16-bit render clips
    const reference::PovrayResult r = test::render_pov(s, {}, o);
    REQUIRE(r.runs.size() >= 2);
    for (const auto& run : r.runs) CHECK_FALSE(run.probe);
    CHECK(r.runs.back().exposure >= 16);
    CHECK(errors(r).max_abs <= r.precision_bound + 1e-5);
}
