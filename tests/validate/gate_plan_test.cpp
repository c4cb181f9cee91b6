// Gates per region (validate/gate_plan.h): a bound applies only where its
// subject is, bounds are never summed across objects, the edge band is
// counted apart with a cap; and the closed-form Gouraud check
// (validate/closed_form_shading.h) agree with native flat and Gouraud and
// see a wrong one.
#include <catch2/catch.hpp>

#include "compare/masks.h"
#include "exporters/blender/exporter.h"
#include "renderer/render.h"
#include "scene/loader.h"
#include "validate/closed_form_shading.h"
#include "validate/gate_plan.h"

using namespace shadecheck;
using namespace shadecheck::validate;

namespace {

/// A W x H image whose left half is object 1 and right half object 2, no band.
SubjectMaps halves(int W, int H) {
    SubjectMaps m;
    m.width = W, m.height = H;
    m.object_id.resize(std::size_t(W) * std::size_t(H));
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i) m.object_id[std::size_t(j * W + i)] = i < W / 2 ? 1.0f : 2.0f;
    m.band.assign(m.object_id.size(), 0);
    return m;
}

compare::Image grey(int W, int H, float v) {
    return compare::make_image(W, H, {"R", "G", "B"},
                               std::vector<float>(std::size_t(3 * W * H), v));
}

/// Adds `delta` to every value of object `id`'s pixels.
compare::Image shifted(const compare::Image& a, const SubjectMaps& m, int id, float delta) {
    compare::Image b = a;
    for (std::size_t p = 0; p < m.object_id.size(); ++p)
        if (int(m.object_id[p]) == id)
            for (int c = 0; c < 3; ++c) b.pixels[3 * p + std::size_t(c)] += delta;
    return b;
}

exporters::FidelityTable table_with(std::vector<exporters::FidelityEntry> rows) {
    exporters::FidelityTable t;
    t.renderer = "test";
    t.entries = std::move(rows);
    return t;
}

exporters::FidelityEntry approx(const std::string& subject, double bound,
                                exporters::BoundKind kind = exporters::BoundKind::absolute) {
    return {"shape.sphere", subject, exporters::Fidelity::approximate, "test row",
            exporters::Bound{bound, kind}};
}

/// The largest |closed form − render| over the pixels the closed form covers.
double worst_on_covered(const ClosedFormShading& g, const renderer::Render& r) {
    double worst = 0;
    for (std::size_t p = 0; p < g.covered.size(); ++p)
        if (g.covered[p])
            for (std::size_t c = 0; c < 3; ++c)
                worst =
                    std::max(worst, double(std::abs(g.image.pixels[3 * p + c] - r.rgb[3 * p + c])));
    return worst;
}

}  // namespace

TEST_CASE("gates per region: an object's bound applies only to its own pixels") {
    const SubjectMaps m = halves(16, 8);
    const auto t = table_with({approx("objects[0]", 0.05)});
    const GatePlan plan = plan_from_fidelity({&t}, m, "test");
    REQUIRE(plan.regions.size() == 2);
    const compare::Image a = grey(16, 8, 0.5f);
    // Within the sphere's bound on the sphere: pass.
    CHECK(evaluate_plan(plan, a, shifted(a, m, 1, 0.04f)).verdict == compare::Verdict::pass);
    // The same error on the exactly rendered floor: fail, naming the exact region.
    const PlanOutcome floor = evaluate_plan(plan, a, shifted(a, m, 2, 0.04f));
    CHECK(floor.verdict == compare::Verdict::fail);
    CHECK_THAT(floor.reason, Catch::StartsWith("exact: 64 of 64 pixels"));
    // Beyond the bound on the sphere: fail, naming the sphere's region.
    const PlanOutcome sphere = evaluate_plan(plan, a, shifted(a, m, 1, 0.06f));
    CHECK(sphere.verdict == compare::Verdict::fail);
    CHECK_THAT(sphere.reason, Catch::StartsWith("objects[0]: 64 of 64"));
}

TEST_CASE("gates per region: two objects' bounds are never summed") {
    const SubjectMaps m = halves(16, 8);
    const auto t = table_with({approx("objects[0]", 0.03), approx("objects[1]", 0.03)});
    const GatePlan plan = plan_from_fidelity({&t}, m, "test");
    const compare::Image a = grey(16, 8, 0.5f);
    // 0.05 is within the sum (0.06) but beyond each object's own 0.03.
    CHECK(evaluate_plan(plan, a, shifted(a, m, 2, 0.05f)).verdict == compare::Verdict::fail);
    CHECK(evaluate_plan(plan, a, shifted(a, m, 2, 0.025f)).verdict == compare::Verdict::pass);
}

TEST_CASE("gates per region: a light's bound applies only where the light reaches") {
    SubjectMaps m = halves(16, 8);
    m.reach.assign(m.object_id.size(), 0);
    for (std::size_t p = 0; p < m.reach.size(); ++p)
        if (int(m.object_id[p]) == 2) m.reach[p] = 1u << 1;  // light 1 reaches the right half
    const auto t = table_with({approx("lights[1]", 0.1, exporters::BoundKind::relative)});
    CHECK(lights_named({&t}) == std::vector<int>{1});
    const GatePlan plan = plan_from_fidelity({&t}, m, "test");
    const compare::Image a = grey(16, 8, 0.5f);
    // 8% relative is within the light's 10% where it reaches, and fails elsewhere.
    CHECK(evaluate_plan(plan, a, shifted(a, m, 2, 0.04f)).verdict == compare::Verdict::pass);
    CHECK(evaluate_plan(plan, a, shifted(a, m, 1, 0.04f)).verdict == compare::Verdict::fail);
}

TEST_CASE(
    "gates per region: scene-wide residuals apply everywhere, exact rows without bounds add "
    "nothing") {
    const SubjectMaps m = halves(16, 8);
    auto t = table_with({{"output.precision", "", exporters::Fidelity::exact, "quantisation",
                          exporters::Bound{1e-3, exporters::BoundKind::absolute}},
                         {"diffuse", "", exporters::Fidelity::exact, "exact", std::nullopt}});
    const GatePlan plan = plan_from_fidelity({&t}, m, "test");
    REQUIRE(plan.regions.size() == 1);
    CHECK(plan.regions[0].abs == Approx(1e-3 + 2e-5));
    const compare::Image a = grey(16, 8, 0.5f);
    CHECK(evaluate_plan(plan, a, shifted(a, m, 2, 9e-4f)).verdict == compare::Verdict::pass);
    CHECK(evaluate_plan(plan, a, shifted(a, m, 2, 2e-3f)).verdict == compare::Verdict::fail);
}

TEST_CASE("gates per region: the edge band is counted apart, up to its cap") {
    SubjectMaps m = halves(16, 8);
    for (int j = 0; j < 8; ++j)
        m.band[std::size_t(j * 16 + 7)] = m.band[std::size_t(j * 16 + 8)] = 1;  // 16 band pixels
    const GatePlan plan = plan_uniform(1e-5, 1e-5, 0, 25.0, m, "test");
    const compare::Image a = grey(16, 8, 0.5f);
    compare::Image b = a;
    for (int j = 0; j < 3; ++j)
        b.pixels[3 * std::size_t(j * 16 + 7)] += 0.5f;  // 3 of 16 band pixels: under 25%
    PlanOutcome o = evaluate_plan(plan, a, b);
    CHECK(o.verdict == compare::Verdict::warn);  // over half the cap
    CHECK(o.band_pixels == 16);
    CHECK(o.band_over == 3);
    for (int j = 3; j < 5; ++j)
        b.pixels[3 * std::size_t(j * 16 + 7)] += 0.5f;  // 5 of 16: over the cap
    o = evaluate_plan(plan, a, b);
    CHECK(o.verdict == compare::Verdict::fail);
    CHECK_THAT(o.reason, Catch::StartsWith("edge band: 5 of 16"));
    // A band pixel never counts in its region's interior.
    CHECK(o.regions[0].over == 0);
}

TEST_CASE("gates per region: a comparison that compared no pixels fails") {
    SubjectMaps m = halves(4, 2);
    m.band.assign(m.object_id.size(), 1);  // every pixel on the band
    const GatePlan plan = plan_uniform(1e-5, 1e-5, 0, 100.0, m, "test");
    const compare::Image a = grey(4, 2, 0.5f);
    const PlanOutcome o = evaluate_plan(plan, a, a);
    CHECK(o.verdict == compare::Verdict::fail);
    CHECK_THAT(o.reason, Catch::StartsWith("compared no pixels"));
    const std::vector<std::uint8_t> none(m.object_id.size(), 0);
    CHECK(evaluate_plan(plan_uniform(1e-5, 1e-5, 0, 5.0, halves(4, 2), "test"), a, a, &none)
              .verdict == compare::Verdict::fail);
}

TEST_CASE("gates per region: NaN in B is over everywhere") {
    const SubjectMaps m = halves(4, 2);
    const GatePlan plan = plan_uniform(1e-5, 1e-5, 0, 25.0, m, "test");
    const compare::Image a = grey(4, 2, 0.5f);
    compare::Image b = a;
    b.pixels[0] = std::numeric_limits<float>::quiet_NaN();
    CHECK(evaluate_plan(plan, a, b).verdict == compare::Verdict::fail);
}

TEST_CASE("gates per region: Blender's floor 15% too dark beside a tessellated sphere fails") {
    // The case that passed when bounds were summed over the image: the sphere
    // is approximate in Blender, the plane exact.
    scene::Scene s =
        scene::load_scene(std::string(SHADECHECK_SCENES) + "/shadow-sphere-on-plane.json");
    s.image.width = 96, s.image.height = 72;
    const auto e = exporters::blender::export_scene(s);
    renderer::RenderOptions o;
    o.method = scene::Method::raytrace;
    const renderer::Render native = renderer::render(s, o);
    SubjectMaps m;
    m.width = s.image.width, m.height = s.image.height;
    m.object_id.assign(native.object_id.begin(), native.object_id.end());
    for (compare::Mask& mask : compare::masks_from_object_id(m.object_id, m.width, m.height))
        if (mask.name == "silhouette") m.band = std::move(mask.in);
    const GatePlan plan = plan_from_fidelity({&e.fidelity}, m, "blender");
    bool sphere_region = false;
    for (const GateRegion& g : plan.regions) sphere_region |= g.name.find("objects[") == 0;
    CHECK(sphere_region);
    const compare::Image a =
        compare::make_image(m.width, m.height, {"R", "G", "B"},
                            std::vector<float>(native.rgb.begin(), native.rgb.end()));
    CHECK(evaluate_plan(plan, a, a).verdict == compare::Verdict::pass);
    // The floor: the object whose id covers most pixels.
    std::map<int, int> count;
    for (float id : m.object_id) ++count[int(id)];
    count.erase(0);
    const int floor = std::max_element(count.begin(), count.end(), [](auto x, auto y) {
                          return x.second < y.second;
                      })->first;
    compare::Image b = a;
    for (std::size_t p = 0; p < m.object_id.size(); ++p)
        if (int(m.object_id[p]) == floor)
            for (int c = 0; c < 3; ++c) b.pixels[3 * p + std::size_t(c)] *= 0.85f;
    const PlanOutcome out = evaluate_plan(plan, a, b);
    CHECK(out.verdict == compare::Verdict::fail);
    CHECK_THAT(out.reason, Catch::StartsWith("exact:"));
}

namespace {

/// The closed form of `s`'s meshes shaded `mode`: it must be the only mode there.
ClosedFormShading closed_form_of(const scene::Scene& s, scene::Shading mode) {
    std::vector<ClosedFormShading> forms = closed_form_shading(s);
    REQUIRE(forms.size() == 1);
    REQUIRE(forms[0].mode == mode);
    return std::move(forms[0]);
}

/// A built-in scene at 128x96, its native raytrace without shadows, and the
/// closed form of its `mode` meshes, which must equal native there.
scene::Scene check_closed_form(const char* name, scene::Shading mode, renderer::RenderOptions& o) {
    INFO(name);
    scene::Scene s = scene::load_scene(std::string(SHADECHECK_SCENES) + "/" + name + ".json");
    s.image.width = 128, s.image.height = 96;
    o.method = scene::Method::raytrace;
    o.shadows = scene::ShadowMode::none;
    const renderer::Render native = renderer::render(s, o);
    const ClosedFormShading g = closed_form_of(s, mode);
    CHECK(g.pixels > 1000);
    CHECK(worst_on_covered(g, native) <= 2e-5);
    return s;
}

}  // namespace

TEST_CASE("closed-form Gouraud: equals native Gouraud on the Gouraud scenes' meshes") {
    for (const char* name : {"tessellated-sphere-gouraud", "teapot-gouraud"}) {
        renderer::RenderOptions o;
        check_closed_form(name, scene::Shading::gouraud, o);
    }
}

TEST_CASE(
    "closed-form Gouraud: differs from Phong shading of the same mesh, so it sees shading mode "
    "bugs") {
    scene::Scene s =
        scene::load_scene(std::string(SHADECHECK_SCENES) + "/tessellated-sphere-gouraud.json");
    s.image.width = 128, s.image.height = 96;
    renderer::RenderOptions o;
    o.method = scene::Method::raytrace;
    o.shadows = scene::ShadowMode::none;
    o.shading = scene::Shading::phong;
    for (auto& obj : s.objects) obj.shading.reset();
    scene::Scene g_scene = s;
    g_scene.render.shading = scene::Shading::gouraud;
    const renderer::Render phong = renderer::render(s, o);
    const ClosedFormShading g = closed_form_of(g_scene, scene::Shading::gouraud);
    REQUIRE(g.pixels > 1000);
    CHECK(worst_on_covered(g, phong) > 1e-3);
}

TEST_CASE("closed-form Gouraud: a scene without Gouraud meshes has nothing to check") {
    const scene::Scene s = scene::load_scene(std::string(SHADECHECK_SCENES) + "/phong-m3.json");
    CHECK(closed_form_shading(s).empty());
}

TEST_CASE(
    "closed-form flat: equals native flat on the flat scenes' meshes, and differs from Gouraud") {
    for (const char* name : {"tessellated-sphere-flat", "teapot-flat"}) {
        INFO(name);
        renderer::RenderOptions o;
        scene::Scene s = check_closed_form(name, scene::Shading::flat, o);
        const ClosedFormShading g = closed_form_of(s, scene::Shading::flat);
        o.shading = scene::Shading::gouraud;
        for (auto& obj : s.objects) obj.shading.reset();
        CHECK(worst_on_covered(g, renderer::render(s, o)) > 1e-3);
    }
}
