// Shadows in POV-Ray: the 1e-3 shadow-ray tolerance, and per-light shadow
// flags through two summed passes (no_shadow is per object).
#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "tests/reference/povray_support.h"

using namespace shadecheck;

namespace {

constexpr double kTol = 2e-5;

/// A wall z = 0 seen orthographically (16x16 px over 2x2 units) under a
/// directional light from L = (sin 60°, 0, cos 60°), with a sphere of radius
/// 1e-4 centred `t` along L from the point P seen at pixel (8, 8). The
/// camera ray to P passes 0.87·t from the sphere's centre: P stays visible.
double wall_pixel_with_occluder_at(double t) {
    const Vec3 P(0.0625, -0.0625, 0),
        L(std::sin(std::numbers::pi / 3), 0, std::cos(std::numbers::pi / 3));
    const Vec3 C = P + t * L;
    const scene::Scene s =
        scene::parse_scene(fmt::format(R"({{"format": "shadecheck-scene/1", "name": "tolerance",
        "image": {{"width": 16, "height": 16}},
        "camera": {{"type": "orthographic", "position": [0, 0, 5], "look_at": [0, 0, 0],
                   "up": [0, 1, 0], "height": 2}},
        "ambient": [1, 1, 1],
        "lights": [{{"type": "directional", "direction": [{}, 0, {}], "intensity": [1, 1, 1]}}],
        "materials": {{"wall": {{"ka": 0.2, "kd": 0.8, "ks": 0, "m": 1}}}},
        "objects": [{{"shape": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "size": 4, "material": "wall"}},
                    {{"shape": "sphere", "center": [{:.17g}, {:.17g}, {:.17g}], "radius": 1e-4, "material": "wall"}}]}})",
                                       -L.x(), -L.z(), C.x(), C.y(), C.z()),
                           "tolerance.json", ".");
    const reference::PovrayResult r = test::render_pov(s);
    CHECK(r.image.at(7, 8, 0) == Approx(0.6).margin(1e-4));  // a neighbour: lit either way
    return r.image.at(8, 8, 0);
}

}  // namespace

TEST_CASE("povray fact: an occluder closer than 1e-3 along L does not shadow") {
    // Lit: 0.2 + 0.8·cos 60° = 0.6; shadowed: the ambient 0.2. POV-Ray counts
    // any crossing of the occluder's surface beyond 1e-3, entering or leaving.
    CHECK(wall_pixel_with_occluder_at(8e-4) ==
          Approx(0.6).margin(1e-4));  // crossings at 0.7e-3, 0.9e-3
    CHECK(wall_pixel_with_occluder_at(1.2e-3) == Approx(0.2).margin(1e-4));  // at 1.1e-3, 1.3e-3
}

namespace {

/// Floor y = 0 seen from above; a sphere over it; light A (left) casts
/// shadows, light B (right) does not.
const char* kMixed = R"({"format": "shadecheck-scene/1", "name": "mixed-shadows",
    "image": {"width": 32, "height": 32},
    "camera": {"type": "orthographic", "position": [0, 5, 0], "look_at": [0, 0, 0],
               "up": [0, 0, -1], "height": 4},
    "ambient": [0.2, 0.2, 0.2],
    "lights": [{"type": "point", "position": [-1.5, 4, 0], "intensity": [0.5, 0.5, 0.5], "shadows": true},
               {"type": "point", "position": [1.5, 4, 0], "intensity": [0.4, 0.4, 0.4], "shadows": false}],
    "materials": {"m": {"ka": 0.5, "kd": 0.7, "ks": 0.3, "m": 5}},
    "objects": [{"shape": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "size": 4, "material": "m"},
                {"shape": "sphere", "center": [0, 1.5, 0], "radius": 0.4, "material": "m"}]})";

/// The floor at pixel (i, j) in closed form, lit by A and/or B.
double floor_closed_form(int i, int j, bool a, bool b) {
    const Vec3 P((i + 0.5) / 8 - 2, 0, -(2 - (j + 0.5) / 8)), N(0, 1, 0), V(0, 1, 0);
    const auto term = [&](const Vec3& pos, double Ip) {
        const Vec3 L = (pos - P).normalized();
        const double rv = (2 * N.dot(L) * N - L).dot(V);
        return Ip * (0.7 * N.dot(L) + 0.3 * std::pow(std::max(rv, 0.0), 5));
    };
    return 0.2 * 0.5 + (a ? term({-1.5, 4, 0}, 0.5) : 0) + (b ? term({1.5, 4, 0}, 0.4) : 0);
}

}  // namespace

TEST_CASE("povray fact: mixed shadow flags are exact as two passes summed, highlights kept") {
    const scene::Scene s = scene::parse_scene(kMixed, "mixed.json", ".");
    const exporters::povray::Export e = exporters::povray::export_scene(s);
    REQUIRE(e.passes.size() == 2);
    test::require_povray();
    const reference::PovrayResult r = reference::render_povray(e, test::test_options());
    const double tol = kTol + r.precision_bound;
    // (23, 15): in A's shadow, so ambient and B only. (8, 15): where B would
    // cast the sphere's shadow, but B has none. (16, 2): in no shadow.
    CHECK(std::abs(r.image.at(23, 15, 0) - floor_closed_form(23, 15, false, true)) <= tol);
    CHECK(std::abs(r.image.at(8, 15, 0) - floor_closed_form(8, 15, true, true)) <= tol);
    CHECK(std::abs(r.image.at(16, 2, 0) - floor_closed_form(16, 2, true, true)) <= tol);
    const renderer::Render native = test::render_native(s);
    const std::vector<bool> shadowed = test::shadow_mask(s);
    const test::Agreement a =
        test::agreement(native, r.image, test::interior_mask(native, &shadowed), tol);
    INFO("interior max |error| " << a.max_interior << ", differing edge pixels "
                                 << a.differing_edges);
    CHECK(a.interior_over == 0);
    CHECK(double(a.differing_edges) <= 0.005 * double(a.pixels));
}
