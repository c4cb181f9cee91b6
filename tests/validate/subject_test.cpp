// validate with a user's renderer, the subject (docs/your-renderer.md):
// shadecheck render itself passes (it is native); a wrong image fails; a
// renderer that exits 3, hangs, writes the wrong size or wrong ids is an
// ERROR or FAILURE with the reason; a fidelity row marking a feature the
// scene exercises unsupported makes the comparison SKIPPED with its why; the
// renderer has its column in results.json, junit.xml, summary.txt and
// coverage.md.
#include <fmt/format.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "scene/loader.h"
#include "tests/reference/command_support.h"
#include "tests/validate/subject_support.h"
#include "validate/coverage.h"
#include "validate/renderers.h"
#include "validate/validate.h"

using namespace shadecheck;
namespace fs = std::filesystem;
using test::subject_options;
using validate::Json;

namespace {

/// The comparison `id` of scene `scene` in a results document (null when absent).
Json comparison(const Json& results, const std::string& scene, const std::string& id) {
    for (const Json& s : results["scenes"])
        if (s["name"] == scene)
            for (const Json& c : s["comparisons"])
                if (c["id"] == id) return c;
    return nullptr;
}

Json renderer_record(const Json& results, const std::string& name) {
    for (const Json& r : results["renderers"])
        if (r["name"] == name) return r;
    return nullptr;
}

std::string native_command() {
    return fmt::format("'{}' render --method raytrace {{scene}} -o {{out}} -q", SHADECHECK_BINARY);
}

std::string copy_command(const fs::path& exr) {
    return fmt::format("cp '{}' {{out}}", exr.string());
}

}  // namespace

TEST_CASE("validate subject: shadecheck render as the user's renderer passes, with its column") {
    const fs::path dir = test::scratch("validate-native");
    validate::ValidateOptions o = subject_options(dir / "out", {{"mine", native_command(), {}}});
    // Full-size built-in scenes shrunk by --max-height 48: the renderer reads a copy.
    o.scenes = {fs::path(SHADECHECK_SCENES) / "phong-m3.json",
                fs::path(SHADECHECK_SCENES) / "teapot-gouraud.json"};
    const Json results = validate::run_validate(o);
    for (const char* scene : {"phong-m3", "teapot-gouraud"}) {
        INFO(scene);
        const Json c = comparison(results, scene, "native.raytrace--mine");
        REQUIRE(c.is_object());
        CHECK(c["verdict"] == "PASS");
        const Json ids = comparison(results, scene, "native.raytrace--mine.objectId");
        REQUIRE(ids.is_object());
        CHECK(ids["verdict"] == "PASS");
        CHECK_THAT(ids["reason"].get<std::string>(), Catch::Contains("equals native's"));
        // Not a reference pair: no informational comparison with the user's renderer.
        for (const Json& s : results["scenes"])
            for (const Json& x : s["comparisons"]) CHECK(x["gating"].get<bool>());
    }
    CHECK(validate::exit_code(results) == 0);
    const Json r = renderer_record(results, "mine");
    REQUIRE(r.is_object());
    CHECK(r["status"] == "available");
    CHECK_THAT(r["version"].get<std::string>(), Catch::Contains("shadecheck"));
    CHECK(r["seconds"].get<double>() > 0);
    // The render is recorded, never cached.
    for (const Json& s : results["scenes"])
        for (const Json& x : s["renders"])
            if (x["id"] == "mine") CHECK_FALSE(x.contains("cache"));
    // Its column in the summary, the JUnit file and the coverage table.
    const std::string summary = test::slurp(dir / "out" / "summary.txt");
    CHECK_THAT(summary, Catch::Contains("mine"));
    const std::string junit = test::slurp(dir / "out" / "junit.xml");
    CHECK_THAT(junit, Catch::Contains("native.raytrace--mine"));
    CHECK_THAT(junit, Catch::Contains("native.raytrace--mine.objectId"));
    const std::string coverage = test::slurp(dir / "out" / "coverage.md");
    CHECK_THAT(coverage, Catch::Contains(" mine |"));
    const std::string html = test::slurp(dir / "out" / "index.html");
    CHECK_THAT(html, Catch::Contains("mine"));
}

TEST_CASE("validate subject: a renderer with ks doubled fails, naming the comparison") {
    const fs::path dir = test::scratch("validate-wrong");
    const fs::path scene = test::small_scene(dir, "phong-m3", 64, 48);
    const fs::path wrong = test::small_scene(
        dir, "phong-m3", 64, 48,
        [](auto& j) {
            for (auto& [k, m] : j["materials"].items())
                m["ks"] = 2 * m["ks"].template get<double>();
        },
        "phong-m3-ks-doubled");
    validate::ValidateOptions o = subject_options(
        dir / "out", {{"wrong",
                       fmt::format("'{}' render --method raytrace '{}' -o {{out}} -q",
                                   SHADECHECK_BINARY, wrong.string()),
                       {}}});
    o.scenes = {scene};
    o.renderers = {"native", "wrong"};  // naming it in --renderers too is allowed
    const Json results = validate::run_validate(o);
    const Json c = comparison(results, "phong-m3", "native.raytrace--wrong");
    REQUIRE(c.is_object());
    CHECK(c["verdict"] == "FAILURE");
    CHECK(results["scenes"][0]["verdict"] == "FAILURE");
    // The geometry is right: the ids still agree.
    CHECK(comparison(results, "phong-m3", "native.raytrace--wrong.objectId")["verdict"] == "PASS");
    CHECK(validate::exit_code(results) == 2);
    CHECK_THAT(test::slurp(dir / "out" / "summary.txt"), Catch::Contains("fail"));
}

TEST_CASE("validate subject: a renderer that exits 3, hangs or writes the wrong size is an ERROR") {
    const fs::path dir = test::scratch("validate-errors");
    const fs::path scene = test::small_scene(dir, "phong-m3", 64, 48);
    scene::Scene other = scene::load_scene(scene);
    other.image.width = 32, other.image.height = 24;
    const fs::path small = test::prepared_exr(dir / "small.exr", other, test::Ids::native);
    validate::ValidateOptions o = subject_options(
        dir / "out", {{"exits", "sh -c 'echo \"cannot shade\" >&2; exit 3' sh {out}", {}},
                      {"hangs", "sh -c 'sleep 60' sh {out}", {}},
                      {"small", copy_command(small), {}}});
    o.timeout_seconds = 1;
    o.scenes = {scene};
    const Json results = validate::run_validate(o);
    const Json exits = comparison(results, "phong-m3", "native.raytrace--exits");
    CHECK(exits["verdict"] == "ERROR");
    CHECK_THAT(exits["reason"].get<std::string>(), Catch::Contains("exited with status 3"));
    CHECK_THAT(exits["reason"].get<std::string>(), Catch::Contains("cannot shade"));
    const Json hangs = comparison(results, "phong-m3", "native.raytrace--hangs");
    CHECK(hangs["verdict"] == "ERROR");
    CHECK_THAT(hangs["reason"].get<std::string>(), Catch::Contains("timed out after 1 s"));
    const Json size = comparison(results, "phong-m3", "native.raytrace--small");
    CHECK(size["verdict"] == "ERROR");
    CHECK_THAT(size["reason"].get<std::string>(),
               Catch::Contains("wrong size 32x24, expected 64x48"));
    CHECK(validate::exit_code(results) == 2);
}

TEST_CASE("validate subject: object ids are compared when given, and said unchecked when not") {
    const fs::path dir = test::scratch("validate-ids");
    const fs::path scene = test::small_scene(dir, "phong-m3", 64, 48);
    const scene::Scene s = scene::load_scene(scene);
    const fs::path rgb = test::prepared_exr(dir / "rgb.exr", s, test::Ids::none);
    const fs::path shifted = test::prepared_exr(dir / "shifted.exr", s, test::Ids::shifted);
    validate::ValidateOptions o = subject_options(
        dir / "out", {{"noids", copy_command(rgb), {}}, {"badids", copy_command(shifted), {}}});
    o.scenes = {scene};
    const Json results = validate::run_validate(o);
    const Json noids = comparison(results, "phong-m3", "native.raytrace--noids");
    CHECK(noids["verdict"] == "PASS");
    CHECK_THAT(noids["reason"].get<std::string>(), Catch::Contains("object ids not checked"));
    CHECK(comparison(results, "phong-m3", "native.raytrace--noids.objectId").is_null());
    CHECK(comparison(results, "phong-m3", "native.raytrace--badids")["verdict"] == "PASS");
    const Json bad = comparison(results, "phong-m3", "native.raytrace--badids.objectId");
    REQUIRE(bad.is_object());
    CHECK(bad["verdict"] == "FAILURE");
    // Every pixel off the band is off by one: the count and the first pixel (0, 0), background.
    CHECK_THAT(bad["reason"].get<std::string>(), Catch::Contains("first at pixel (0, 0)"));
    CHECK_THAT(bad["reason"].get<std::string>(), Catch::Contains("badids has 1, native 0"));
    CHECK(validate::exit_code(results) == 2);
}

TEST_CASE("validate subject: an unsupported fidelity row the scene exercises skips, with its why") {
    const fs::path dir = test::scratch("validate-fidelity");
    const fs::path scene = test::small_scene(dir, "phong-m3", 64, 48);
    const fs::path fidelity = dir / "fidelity.json";
    std::ofstream(fidelity) << R"({"format": "shadecheck-fidelity/1", "renderer": "mine",
      "entries": [
        {"feature": "ambient", "status": "unsupported", "why": "no ambient term yet"},
        {"feature": "shape.teapot", "status": "unsupported", "why": "no teapot"}]})";
    const fs::path teapot_only = dir / "teapot-only.json";
    std::ofstream(teapot_only) << R"({"format": "shadecheck-fidelity/1", "renderer": "mine",
      "entries": [{"feature": "shape.teapot", "status": "unsupported", "why": "no teapot"}]})";
    validate::ValidateOptions o = subject_options(
        dir / "out",
        {{"mine", native_command(), fidelity}, {"other", native_command(), teapot_only}});
    o.scenes = {scene};
    const Json results = validate::run_validate(o);
    const Json c = comparison(results, "phong-m3", "native.raytrace--mine");
    CHECK(c["verdict"] == "SKIPPED");
    CHECK_THAT(c["reason"].get<std::string>(), Catch::Contains("unsupported in mine"));
    CHECK_THAT(c["reason"].get<std::string>(), Catch::Contains("ambient: no ambient term yet"));
    // Rows apply per scene: this scene has no teapot.
    CHECK_THAT(c["reason"].get<std::string>(), !Catch::Contains("teapot"));
    CHECK(comparison(results, "phong-m3", "native.raytrace--other")["verdict"] == "PASS");
}

TEST_CASE("validate subject: a fidelity row naming no feature tag is refused before the run") {
    const fs::path dir = test::scratch("validate-bad-fidelity");
    const fs::path fidelity = dir / "fidelity.json";
    std::ofstream(fidelity) << R"({"format": "shadecheck-fidelity/1", "renderer": "mine",
      "entries": [{"feature": "specular.phnog", "status": "exact", "why": ""}]})";
    validate::ValidateOptions o =
        subject_options(dir / "out", {{"mine", native_command(), fidelity}});
    o.scenes = {test::small_scene(dir, "phong-m3", 8, 8)};
    try {
        validate::run_validate(o);
        FAIL("expected an Error");
    } catch (const std::exception& e) {
        CHECK_THAT(e.what(), Catch::Contains("entries[0]: feature 'specular.phnog'"));
        CHECK_THAT(e.what(), Catch::Contains("did you mean 'specular.phong'"));
    }
    CHECK_FALSE(fs::exists(dir / "out"));
}

TEST_CASE("validate subject: a renderer not found is an ERROR, or SKIPPED with --allow-missing") {
    const fs::path dir = test::scratch("validate-missing");
    validate::ValidateOptions o =
        subject_options(dir / "out", {{"gone", "no-such-renderer-xyz {scene} {out}", {}}});
    o.scenes = {test::small_scene(dir, "phong-m3", 32, 24)};
    Json results = validate::run_validate(o);
    Json c = comparison(results, "phong-m3", "native.raytrace--gone");
    CHECK(c["verdict"] == "ERROR");
    CHECK_THAT(c["reason"].get<std::string>(), Catch::Contains("no-such-renderer-xyz"));
    CHECK(renderer_record(results, "gone")["status"] == "missing");
    CHECK(validate::exit_code(results) == 2);
    o.allow_missing = true;
    o.out = dir / "out2";
    results = validate::run_validate(o);
    c = comparison(results, "phong-m3", "native.raytrace--gone");
    CHECK(c["verdict"] == "SKIPPED");
    CHECK(validate::exit_code(results) == 0);
}

TEST_CASE("validate subject: fidelity rows apply only to scenes that exercise their feature") {
    exporters::FidelityTable t{"mine", {}};
    for (const char* f : {"shape.teapot", "shape.mesh", "shape.tessellated_sphere", "shape.sphere",
                          "specular.phong", "specular.blinn", "shading.gouraud", "shadows"})
        t.add({f, "", exporters::Fidelity::unsupported, "no", std::nullopt});
    const auto applying = [&](const char* name) {
        const scene::Scene s =
            scene::load_scene(fs::path(SHADECHECK_SCENES) / (name + std::string(".json")));
        std::vector<std::string> out;
        for (const auto& e :
             validate::subject_fidelity_for(t, s, validate::scene_features(s)).entries)
            out.push_back(e.feature);
        return out;
    };
    using V = std::vector<std::string>;
    CHECK(applying("tessellated-sphere-gouraud") ==
          V{"shape.tessellated_sphere", "specular.phong", "shading.gouraud"});
    CHECK(applying("teapot-phong") == V{"shape.teapot", "specular.phong"});
    CHECK(applying("phong-m3") == V{"shape.sphere", "specular.phong"});
    const V shadow = applying("shadow-sphere-on-plane");
    CHECK(std::find(shadow.begin(), shadow.end(), "shadows") != shadow.end());
}

TEST_CASE("validate subject: Gouraud or R·V alone unsupported is compared through the twins") {
    const fs::path dir = test::scratch("validate-twins");
    const auto rows = [&](const char* file, const char* feature) {
        std::ofstream(dir / file) << fmt::format(
            R"({{"format": "shadecheck-fidelity/1", "renderer": "x",
               "entries": [{{"feature": "{}", "status": "unsupported", "why": "not yet"}}]}})",
            feature);
        return dir / file;
    };
    validate::ValidateOptions o = subject_options(
        dir / "out", {{"nogouraud", native_command(), rows("gouraud.json", "shading.gouraud")},
                      {"norv", native_command(), rows("rv.json", "specular.phong")}});
    // The renderer is given the twin's scene file: a copy with the meshes shaded Phong, or
    // with every highlight Blinn; rendered as it is, it would not match native's twin.
    o.scenes = {fs::path(SHADECHECK_SCENES) / "tessellated-sphere-gouraud.json"};
    const Json results = validate::run_validate(o);
    const Json g = comparison(results, "tessellated-sphere-gouraud", "native.raytrace--nogouraud");
    CHECK(g["verdict"] == "PASS");
    CHECK(g["a"] == "native.raytrace-as-phong");
    CHECK_THAT(g["reason"].get<std::string>(), Catch::Contains("Gouraud not checked by nogouraud"));
    const Json b = comparison(results, "tessellated-sphere-gouraud", "native.raytrace--norv");
    CHECK(b["verdict"] == "PASS");
    CHECK(b["a"] == "native.raytrace-as-blinn");
    CHECK_THAT(b["reason"].get<std::string>(), Catch::Contains("R·V not checked by norv"));
}
