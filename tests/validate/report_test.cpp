// The validate report from the reader's side, on cheap runs (one small scene,
// native only, a planted fault) and planted results: failures first, full
// reasons, kept EXRs, a reproduce command, no dead links; JUnit read back by
// python3's xml.etree against the console's counts; the gate map's scale;
// -k, --last-failed and the per-item progress line.
#include <fmt/format.h>

#include <regex>
#include <set>

#include "tests/validate/validate_support.h"
#include "tests/validate/xml_check.h"
#include "util/escape.h"
#include "validate/gate_map.h"
#include "validate/report_writers.h"

using namespace shadecheck;
namespace fs = std::filesystem;
using validate::Json;

namespace {

/// ids of the page (id="...") and the in-page links (href="#...").
std::pair<std::set<std::string>, std::set<std::string>> anchors(const std::string& page) {
    std::set<std::string> ids, links;
    const std::regex id("id=\"([^\"]+)\""), link("href=\"#([^\"]+)\"");
    for (auto it = std::sregex_iterator(page.begin(), page.end(), id); it != std::sregex_iterator();
         ++it)
        ids.insert((*it)[1]);
    for (auto it = std::sregex_iterator(page.begin(), page.end(), link);
         it != std::sregex_iterator(); ++it)
        links.insert((*it)[1]);
    return {ids, links};
}

/// The verdicts of the comparison rows, top to bottom.
std::vector<std::string> row_verdicts(const std::string& page) {
    std::vector<std::string> out;
    const std::regex row("<tr class=\"cmp\" data-verdict=\"([A-Z]+)\"");
    for (auto it = std::sregex_iterator(page.begin(), page.end(), row);
         it != std::sregex_iterator(); ++it)
        out.push_back((*it)[1]);
    return out;
}

/// A renderer under test that is 0.02 too bright on every object pixel of
/// its rasterizer with ray shadows (so native.raster fails and
/// native.raster-map, with shadow maps, passes).
renderer::Render brighter_raster(const scene::Scene& s, const renderer::RenderOptions& ro) {
    renderer::Render r = renderer::render(s, ro);
    if (ro.method == scene::Method::raster && ro.shadows != scene::ShadowMode::map)
        for (std::size_t p = 0; p < r.object_id.size(); ++p)
            if (r.object_id[p] != 0)
                for (std::size_t c = 0; c < 3; ++c) r.rgb[3 * p + c] += 0.02f;
    return r;
}

const Json* comparison(const Json& results, const std::string& id) {
    for (const Json& s : results["scenes"])
        for (const Json& c : s["comparisons"])
            if (c["id"] == id) return &c;
    return nullptr;
}

}  // namespace

TEST_CASE(
    "report: a failing comparison is listed first with its full reason, kept EXRs, compare's "
    "page, a reproduce command, and JUnit that agrees with the console") {
    const auto dir = test::scratch("report-failing");
    // The file's stem is not the scene's name: progress and report name the scene.
    fs::create_directories(dir / "suite");
    fs::copy_file(fs::path(SHADECHECK_SCENES) / "shadow-sphere-on-plane.json",
                  dir / "suite" / "stem-of-the-file.json");
    auto o = test::small_options(dir / "out", dir / "cache");
    o.renderers = {"native"};
    o.scenes = {dir / "suite" / "stem-of-the-file.json"};
    o.native_render = brighter_raster;
    std::vector<std::string> finished;
    o.finished = [&](const std::string& line) { finished.push_back(line); };
    // An atlas page of an earlier run must not survive a run without regimes.
    fs::create_directories(o.out);
    std::ofstream(o.out / "atlas.html") << "stale";
    const Json r = validate::run_validate(o);
    REQUIRE(validate::exit_code(r) == 2);

    // One plain line per finished item, naming the scene, its verdict and time.
    REQUIRE(finished.size() == 1);
    CHECK_THAT(finished[0],
               Catch::Matches(R"(\[1/1\] scene shadow-sphere-on-plane: FAILURE \([0-9.]+ s\))"));

    const Json* failing = comparison(r, "native.raytrace--native.raster");
    const Json* passing = comparison(r, "native.raytrace--native.raster-map");
    REQUIRE(failing);
    REQUIRE(passing);
    CHECK((*failing)["verdict"] == "FAILURE");
    CHECK((*passing)["verdict"] != "FAILURE");
    // The failing pair's inputs are kept as EXR (a passing pair's only with --keep-exr),
    // with compare's page of the pair and the gate map.
    for (const char* key : {"a_exr", "b_exr", "viewer", "gate"}) {
        INFO(key);
        REQUIRE((*failing)["maps"].contains(key));
        CHECK(fs::is_regular_file(o.out / (*failing)["maps"][key].get<std::string>()));
    }
    CHECK(!(*passing)["maps"].contains("a_exr"));
    CHECK(fs::is_regular_file(o.out / (*passing)["maps"]["viewer"].get<std::string>()));

    const std::string page = test::slurp(o.out / "index.html");
    // Failures first, then warnings, then passes.
    const std::vector<std::string> rows = row_verdicts(page);
    REQUIRE(rows.size() == 2);
    CHECK(rows.front() == "FAILURE");
    // The whole reason, never cut.
    const std::string reason = (*failing)["reason"].get<std::string>();
    CHECK(reason.size() > 60);
    CHECK_THAT(page, Catch::Contains(html_escape(reason)));
    // How to run it again, and re-measure the kept images.
    CHECK_THAT(page,
               Catch::Contains("shadecheck validate -k " +
                               html_escape("'^shadow-sphere-on-plane$'") + " --renderers native"));
    CHECK_THAT(page, Catch::Contains("shadecheck compare " +
                                     (*failing)["maps"]["a_exr"].get<std::string>()));
    // No atlas page for a run without regimes, no link to one, no dead anchor.
    CHECK(!fs::exists(o.out / "atlas.html"));
    CHECK_THAT(page, !Catch::Contains("atlas.html") && !Catch::Contains("#charts"));
    const auto [ids, links] = anchors(page);
    CHECK(!links.empty());
    for (const std::string& l : links) {
        INFO(l);
        CHECK(ids.count(l));
    }

    // junit.xml read back by a real XML parser, against summary.txt's counts.
    const int py = std::system(("python3 '" SHADECHECK_TESTS_DIR "/validate/check_junit.py' '" +
                                (o.out / "junit.xml").string() + "' '" +
                                (o.out / "summary.txt").string() + "'")
                                   .c_str());
    CHECK(py == 0);
    const std::string junit = test::slurp(o.out / "junit.xml");
    CHECK_THAT(junit, Catch::Contains("<failure message=") && Catch::Contains("gate.png"));

    // The Markdown summary lists the failure with its whole reason.
    const std::string md = validate::summary_markdown(r);
    CHECK_THAT(md,
               Catch::StartsWith("## shadecheck validate: FAILURE") &&
                   Catch::Contains("| shadow-sphere-on-plane | `native.raytrace--native.raster` "
                                   "| FAILURE |") &&
                   Catch::Contains("junit: 2 tests, 1 failures"));
    // --last-failed reads it back.
    CHECK(validate::failed_items(r) == std::vector<std::string>{"shadow-sphere-on-plane"});
}

TEST_CASE(
    "report: an informational comparison is a JUnit property, not a passing case, and the "
    "console counts what junit.xml counts") {
    const auto dir = test::scratch("report-planted");
    validate::Results res;
    res.suite_size = 1;
    validate::ItemRecord scene;
    scene.name = "planted";
    scene.verdict = validate::Verdict::pass;
    auto cmp = [](const std::string& id, validate::Verdict v, const std::string& why) {
        validate::ComparisonRecord c;
        c.id = id, c.a = id.substr(0, id.find("--")), c.b = id.substr(id.find("--") + 2);
        c.verdict = v, c.reason = why, c.gating = v != validate::Verdict::info;
        return c;
    };
    scene.comparisons = {cmp("native.raytrace--povray", validate::Verdict::pass, "fine"),
                         cmp("native.raytrace--blender", validate::Verdict::skipped, "no Blender"),
                         cmp("povray--blender", validate::Verdict::info, "informational: x")};
    res.scenes.push_back(scene);
    const test::XmlNode root = test::parse_xml(validate::junit_document(res));
    CHECK(root.attributes.at("tests") == "2");
    CHECK(root.attributes.at("skipped") == "1");
    REQUIRE(root.children.size() == 1);
    bool property = false;
    for (const test::XmlNode& x : root.children[0].children) {
        if (x.name == "testcase") CHECK(x.attributes.at("name") != "povray--blender");
        if (x.name == "properties")
            for (const test::XmlNode& p : x.children)
                property |= p.attributes.at("name") == "povray--blender" &&
                            p.attributes.at("value") == "INFO: informational: x";
    }
    CHECK(property);
    CHECK_THAT(validate::summary_table(res),
               Catch::Contains("junit: 2 tests, 0 failures, 0 errors, 1 skipped"));
    // A page with no chart and no atlas links to neither.
    validate::write_html_pages(res, dir);
    CHECK_THAT(test::slurp(dir / "index.html"),
               !Catch::Contains("#charts") && !Catch::Contains("atlas.html"));
}

TEST_CASE(
    "report: the gate map's top is each pixel's own gate, and only over-gate pixels are outlined") {
    const int W = 4, H = 1;
    validate::SubjectMaps m;
    m.width = W, m.height = H, m.band.assign(W * H, 0);
    const validate::GatePlan plan = validate::plan_uniform(1e-3, 0, 0, 0, m, "test");
    std::vector<float> a(W * H * 3, 0.5f), b = a;
    // |B-A| = 0, half the gate, just over it, ten times it.
    const float d[W] = {0.0f, 5e-4f, 1.01e-3f, 1e-2f};
    for (int p = 0; p < W; ++p) b[3 * p + 1] += d[p];
    const compare::Image A = compare::make_image(W, H, {"R", "G", "B"}, a),
                         B = compare::make_image(W, H, {"R", "G", "B"}, b);
    const std::vector<float> ratio = validate::gate_ratio(plan, A, B);
    CHECK(ratio[0] == Approx(0.0));
    CHECK(ratio[1] == Approx(0.5).epsilon(1e-3));
    CHECK(ratio[3] == Approx(10.0).epsilon(1e-3));
    // Over the gate exactly where evaluate_plan counts a pixel over.
    const validate::PlanOutcome outcome = validate::evaluate_plan(plan, A, B);
    CHECK(std::count_if(ratio.begin(), ratio.end(), [](float r) { return r > 1.0f; }) ==
          long(outcome.regions[0].over));
    CHECK(outcome.regions[0].over == 2);
    const compare::Rgb8Image img = validate::gate_map_image(ratio, W, H);
    const int k = validate::gate_map_zoom(W);
    CHECK(img.width == W * k);
    auto pixel = [&](int x, int y) {
        const std::uint8_t* p = &img.rgb[(std::size_t(y) * std::size_t(img.width) + x) * 3];
        return std::array<int, 3>{p[0], p[1], p[2]};
    };
    const std::array<int, 3> cyan{0, 200, 255};
    CHECK(pixel(0, 0) != cyan);                  // no error
    CHECK(pixel(k + k / 2, k / 2) != cyan);      // half the gate, inside its block
    CHECK(pixel(1 * k, 0) != cyan);              // ... and on its border
    CHECK(pixel(2 * k, 0) == cyan);              // over: the left side of its block outlined
    CHECK(pixel(2 * k + k / 2, k / 2) != cyan);  // ... its inside filled, not outlined
    CHECK(pixel(3 * k - 1, k / 2) != cyan);      // the side it shares with the next over pixel
}

TEST_CASE("validate: -k selects items by name (the scene's or its file's), --last-failed by list") {
    const auto dir = test::scratch("select");
    const fs::path suite = test::small_suite(dir / "suite", {"phong-m1", "phong-m11", "phong-m3"});
    fs::copy_file(fs::path(SHADECHECK_SCENES) / "ambient-only.json", suite / "other-stem.json");
    auto o = test::small_options(dir / "out", dir / "cache");
    o.scenes_dir = suite;
    auto names = [&](std::vector<std::string> k) {
        o.select = std::move(k);
        return validate::list_items(o);
    };
    CHECK(names({"^phong-m1$"}).size() == 1);
    CHECK(names({"phong-m1"}).size() == 2);
    CHECK(names({"m3", "m11"}).size() == 2);
    CHECK(names({}).size() == 4);
    // By the scene's own name and by its file's stem.
    REQUIRE(names({"^ambient-only$"}).size() == 1);
    CHECK_THAT(names({"^ambient-only$"})[0], Catch::StartsWith("scene ambient-only ("));
    CHECK(names({"^other-stem$"}).size() == 1);
    CHECK_THROWS_WITH(names({"("}), Catch::Contains("-k '(': expected a regular expression"));
    CHECK_THROWS_WITH(names({"no-such"}), Catch::Contains("selected none"));
    o.select.clear();
    o.only_names = std::vector<std::string>{"phong-m3", "ambient-only"};
    CHECK(validate::list_items(o).size() == 2);
    // A run of the selection writes only those.
    o.only_names.reset();
    o.select = {"^phong-m3$"};
    o.renderers = {"native"};
    const Json r = validate::run_validate(o);
    REQUIRE(r["scenes"].size() == 1);
    CHECK(r["scenes"][0]["name"] == "phong-m3");
}
