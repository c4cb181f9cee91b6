// shadecheck validate on small suites (32 rows, native and POV-Ray, a private
// cache): what results.json and junit.xml carry, shards merged equal one run,
// exit codes, a missing renderer is an ERROR, or a loud skip with --allow-missing.
#include <fmt/format.h>

#include <regex>
#include <set>

#include "compare/sha256.h"
#include "reference/linear_image.h"
#include "tests/validate/validate_support.h"
#include "tests/validate/xml_check.h"
#include "validate/records.h"

using namespace shadecheck;
namespace fs = std::filesystem;
using validate::Json;

namespace {

const std::vector<std::string> kSuite = {"ambient-only", "attenuation-quadratic", "phong-m3",
                                         "shadow-sphere-on-plane", "teapot-gouraud"};

const std::set<std::string> kVerdicts = {"PASS", "WARNING", "FAILURE", "SKIPPED", "ERROR", "INFO"};

}  // namespace

TEST_CASE(
    "validate: results.json carries every metric and verdict, and each renderer has a verdict with "
    "a reason") {
    if (!test::have_povray()) return;
    const auto dir = test::scratch("results");
    auto o = test::small_options(dir / "out", dir / "cache");
    o.scenes_dir = test::small_suite(dir / "suite", kSuite);
    const Json r = validate::run_validate(o);
    CHECK(validate::exit_code(r) == 0);
    const Json file = test::read_json(dir / "out" / "results.json");
    CHECK(file == Json::parse(r.dump()));
    CHECK(file["format"] == "shadecheck-validate/1");
    REQUIRE(file["scenes"].size() == kSuite.size());
    for (const Json& s : file["scenes"]) {
        INFO(s["name"]);
        CHECK(kVerdicts.count(s["verdict"].get<std::string>()));
        std::set<std::string> compared;
        for (const Json& c : s["comparisons"]) {
            INFO(c["id"]);
            CHECK(kVerdicts.count(c["verdict"].get<std::string>()));
            CHECK(!c["reason"].get<std::string>().empty());
            compared.insert(c["id"].get<std::string>());
            if (c["verdict"] == "SKIPPED" || c["verdict"] == "ERROR") continue;
            // What the comparison checked, feature by feature (the coverage table's source).
            if (c["gating"] == true) CHECK(c.contains("features_checked"));
            for (const char* k : {"abs", "rel", "band_percent", "interior_percent", "source"})
                CHECK(c["tolerance"].contains(k));
            // Gates per region: every region says its thresholds, its pixels and its worst error.
            REQUIRE(c.contains("gates"));
            CHECK(c["gates"]["regions"][0]["name"] == "exact");
            for (const Json& g : c["gates"]["regions"])
                for (const char* k : {"name", "abs", "rel", "pixels", "over", "band_pixels",
                                      "band_over", "max_abs", "max_relative", "verdict"})
                    CHECK(g.contains(k));
            std::set<std::string> masks;
            for (const Json& m : c["metrics"]["masks"]) {
                masks.insert(m["name"].get<std::string>());
                for (const char* k :
                     {"mae", "rmse", "psnr_db", "max_abs", "mean_relative", "max_relative", "over",
                      "ssim", "flip", "mean_signed", "pixels"})
                    CHECK(m.contains(k));
            }
            CHECK(masks == std::set<std::string>{"all", "interior", "silhouette", "background"});
            CHECK(c["metrics"].contains("checks"));
            CHECK(c["metrics"].contains("diagnostics"));
            for (const char* k : {"abs", "signed"})
                CHECK(fs::exists(dir / "out" / c["maps"][k].get<std::string>()));
        }
        CHECK(compared.count("native.raytrace--native.raster"));
        CHECK(compared.count("native.raytrace--povray"));
    }
    // Gouraud is POV-Ray's only gap in teapot-gouraud: compared as Phong, and said so.
    const Json& tg = file["scenes"][4];
    REQUIRE(tg["name"] == "teapot-gouraud");
    for (const Json& c : tg["comparisons"])
        if (c["id"] == "native.raytrace--povray") {
            CHECK(c["a"] == "native.raytrace-as-phong");
            CHECK_THAT(c["reason"].get<std::string>(),
                       Catch::StartsWith("Gouraud not checked by POV-Ray"));
            CHECK(c["not_checked"] == Json::array({"shading.gouraud"}));
        } else if (c["id"] == "native.raytrace--closed-form.gouraud") {
            // ... and checked by the closed form instead.
            CHECK(c["verdict"] == "PASS");
            CHECK(c["gates"]["regions"][0]["pixels"].get<int>() > 50);
        }
    for (const Json& s : file["scenes"]) CHECK(!s["features"].empty());
    CHECK_THAT(test::slurp(dir / "out" / "coverage.md"), Catch::Contains("| `term.lambert` |"));
    // The summary has one row per scene and the verdict.
    const std::string summary = test::slurp(dir / "out" / "summary.txt");
    for (const auto& n : kSuite) CHECK_THAT(summary, Catch::Contains(n));
    CHECK_THAT(summary, Catch::Contains("-> PASS"));
    // The Gouraud row against POV-Ray is never a plain pass.
    CHECK_THAT(summary, Catch::Contains("pass*") &&
                            Catch::Contains("a feature of the scene was not checked by that "
                                            "renderer:\n       Gouraud (it has none"));
}

TEST_CASE(
    "validate: junit.xml parses as JUnit, with one testcase per comparison and skips as "
    "<skipped>") {
    if (!test::have_povray()) return;
    const auto dir = test::scratch("junit");
    auto o = test::small_options(dir / "out", dir / "cache");
    o.scenes = {fs::path(SHADECHECK_SCENES) / "ambient-only.json",
                fs::path(SHADECHECK_SCENES) / "phong-m3.json"};
    o.renderers = {"native", "povray", "blender"};
    o.blender = dir / "no-such-blender";  // a missing renderer: with --allow-missing, a loud skip
    o.allow_missing = true;
    const Json r = validate::run_validate(o);
    const test::XmlNode root = test::parse_xml(test::slurp(dir / "out" / "junit.xml"));
    CHECK(root.name == "testsuites");
    std::size_t cases = 0, skipped = 0, comparisons = 0;
    for (const Json& s : r["scenes"]) comparisons += s["comparisons"].size();
    for (const test::XmlNode& suite : root.children) {
        CHECK(suite.name == "testsuite");
        std::size_t n = 0, sk = 0, f = 0;
        for (const test::XmlNode& tc : suite.children) {
            // The render times (and any informational comparison) are <properties>.
            if (tc.name == "properties") {
                for (const test::XmlNode& p : tc.children) CHECK(p.name == "property");
                continue;
            }
            CHECK(tc.name == "testcase");
            CHECK(tc.attributes.count("classname"));
            CHECK(tc.attributes.count("name"));
            CHECK(tc.attributes.count("time"));
            ++n;
            for (const test::XmlNode& x : tc.children) {
                sk += x.name == "skipped", f += x.name == "failure";
                if (x.name == "skipped")
                    CHECK_THAT(x.attributes.at("message"), Catch::Contains("Blender"));
            }
        }
        CHECK(suite.attributes.at("tests") == std::to_string(n));
        CHECK(suite.attributes.at("skipped") == std::to_string(sk));
        CHECK(suite.attributes.at("failures") == std::to_string(f));
        cases += n, skipped += sk;
    }
    CHECK(cases == comparisons);
    CHECK(skipped == 2);  // Blender, once per scene
    CHECK(root.attributes.at("tests") == std::to_string(cases));
    // Loud: the renderer is listed as skipped with the reason, the summary says so, and the exit is
    // not a failure.
    bool listed = false;
    for (const Json& x : r["renderers"])
        if (x["name"] == "blender")
            listed = x["status"] == "skipped" && !x["reason"].get<std::string>().empty();
    CHECK(listed);
    CHECK_THAT(validate::summary_table(r), Catch::Contains("SKIPPED blender"));
    CHECK(validate::exit_code(r) == 0);

    // Without --allow-missing the run asked for Blender: each comparison with it
    // is an <error> with the same reason, POV-Ray's still pass, and the run exits 2.
    o.allow_missing = false;
    o.out = dir / "required";
    const Json req = validate::run_validate(o);
    CHECK(validate::exit_code(req) == 2);
    for (const Json& x : req["renderers"])
        if (x["name"] == "blender") {
            CHECK(x["status"] == "missing");
            CHECK_THAT(x["reason"].get<std::string>(), Catch::Contains("required"));
        }
    for (const Json& s : req["scenes"]) {
        INFO(s["name"]);
        CHECK(s["verdict"] == "ERROR");
        for (const Json& c : s["comparisons"]) {
            if (c["b"] == "blender") CHECK(c["verdict"] == "ERROR");
            if (c["b"] == "povray") CHECK((c["verdict"] == "PASS" || c["verdict"] == "WARNING"));
        }
    }
    const test::XmlNode required = test::parse_xml(test::slurp(dir / "required" / "junit.xml"));
    CHECK(required.attributes.at("errors") == "2");
    CHECK(required.attributes.at("skipped") == "0");
}

TEST_CASE("validate: shards 1/3, 2/3 and 3/3 merged give the same results as one run") {
    if (!test::have_povray()) return;
    const auto dir = test::scratch("shards");
    const fs::path suite = test::small_suite(dir / "suite", kSuite);
    auto o = test::small_options(dir / "whole", dir / "cache");
    o.scenes_dir = suite;
    const Json whole = validate::run_validate(o);
    std::vector<fs::path> parts;
    std::set<std::string> seen;
    for (int k = 1; k <= 3; ++k) {
        o.out = dir / fmt::format("shard{}", k);
        o.shard = {k, 3};
        const Json part = validate::run_validate(o);
        for (const Json& s : part["scenes"]) {
            INFO(s["name"]);
            CHECK(seen.insert(s["name"].get<std::string>()).second);  // disjoint
        }
        parts.push_back(o.out);
    }
    CHECK(seen.size() == kSuite.size());  // and complete
    const Json merged = validate::merge_results(parts, dir / "merged");
    CHECK(validate::without_run_details(merged) == validate::without_run_details(whole));
    CHECK(test::slurp(dir / "merged" / "summary.txt").find("-> PASS") != std::string::npos);
    for (const Json& s : merged["scenes"])
        for (const Json& c : s["comparisons"])
            if (c.contains("maps"))
                CHECK(fs::exists(dir / "merged" / c["maps"]["abs"].get<std::string>()));
    // The same shard twice is refused.
    CHECK_THROWS_WITH(validate::merge_results({parts[0], parts[0]}, dir / "twice"),
                      Catch::Contains("also in another shard"));
    CHECK_THROWS(validate::parse_shard("4/3"));
    CHECK_THROWS(validate::parse_shard("0/3"));
    CHECK_THROWS(validate::parse_shard("1-3"));
}

TEST_CASE("validate: a reference that disagrees fails the scene and the run exits 2") {
    if (!test::have_povray()) return;
    const auto dir = test::scratch("disagree");
    auto o = test::small_options(dir / "out", dir / "cache");
    o.scenes = {fs::path(SHADECHECK_SCENES) / "lambert-sphere.json"};
    REQUIRE(validate::exit_code(validate::run_validate(o)) == 0);
    // Make the cached POV-Ray image 1% brighter and keep its provenance consistent:
    // the cache trusts it, the comparison must not.
    fs::path entry;
    for (const auto& e : fs::directory_iterator(dir / "cache" / "povray")) entry = e.path();
    REQUIRE(!entry.empty());
    reference::LinearImage img = reference::read_linear_rgb(entry / "image.exr");
    for (float& v : img.rgb) v *= 1.01f;
    reference::write_linear_exr(img, entry / "image.exr");
    Json prov = test::read_json(entry / "provenance.json");
    prov["files"]["image.exr"] = compare::sha256_file(entry / "image.exr");
    std::ofstream(entry / "provenance.json") << prov.dump(2);
    const Json r = validate::run_validate(o);
    CHECK(validate::exit_code(r) == 2);
    CHECK(r["scenes"][0]["verdict"] == "FAILURE");
    for (const Json& c : r["scenes"][0]["comparisons"])
        if (c["id"] == "native.raytrace--povray") {
            CHECK(c["verdict"] == "FAILURE");
            CHECK_THAT(c["reason"].get<std::string>(), Catch::Contains("have |B-A| >"));
        }
    CHECK_THAT(test::slurp(dir / "out" / "junit.xml"), Catch::Contains("<failure"));
}

TEST_CASE(
    "validate: a scene file named like markup is reported under its stem as text, with ids and "
    "links made of [A-Za-z0-9._-] only") {
    const auto dir = test::scratch("markup-name");
    const std::string stem = "x\"><svg onload=alert(1)>";
    const fs::path file = dir / (stem + ".json");
    std::ofstream(file) << "{ not a scene";
    auto o = test::small_options(dir / "out", dir / "cache");
    o.renderers = {"native"};
    o.scenes = {file, fs::path(SHADECHECK_SCENES) / "ambient-only.json"};
    const Json r = validate::run_validate(o);
    CHECK(validate::exit_code(r) == 2);
    REQUIRE(r["scenes"][0]["name"] == stem);
    CHECK(r["scenes"][0]["verdict"] == "ERROR");
    const std::string page = test::slurp(dir / "out" / "index.html");
    CHECK(page.find("<svg") == std::string::npos);
    CHECK_THAT(page, Catch::Contains("x&quot;&gt;&lt;svg onload=alert(1)&gt;"));
    // Its anchor: every byte outside [A-Za-z0-9.-] as _XX, the link to it the same.
    const std::string anchor = "scene-x_22_3e_3csvg_20onload_3dalert_281_29_3e";
    CHECK_THAT(page, Catch::Contains("id=\"" + anchor + "\"") &&
                         Catch::Contains("href=\"#" + anchor + "\""));
    const std::regex attr("(?:id|href)=\"#?([^\"]*)\"");
    const std::regex safe("[A-Za-z0-9._/-]+");
    std::size_t checked = 0;
    for (auto it = std::sregex_iterator(page.begin(), page.end(), attr);
         it != std::sregex_iterator(); ++it, ++checked) {
        INFO((*it)[0].str());
        CHECK(std::regex_match((*it)[1].str(), safe));
    }
    CHECK(checked > 5);
}

TEST_CASE(
    "merge: only regular files are copied, and links in a shard folder, to a file or to a folder "
    "outside, are left out with a warning") {
    const auto dir = test::scratch("merge-links");
    auto o = test::small_options(dir / "shard", dir / "cache");
    o.renderers = {"native"};
    o.scenes = {fs::path(SHADECHECK_SCENES) / "ambient-only.json"};
    const Json one = validate::run_validate(o);
    // Outside the shard: a secret file and a folder holding another.
    const fs::path outside = dir / "outside";
    fs::create_directories(outside / "private");
    std::ofstream(outside / "passwd") << "secret-passwd\n";
    std::ofstream(outside / "private" / "key.pem") << "secret-key\n";
    const fs::path scene_dir = dir / "shard" / "scenes" / "ambient-only";
    REQUIRE(fs::is_directory(scene_dir));
    fs::create_symlink(outside / "passwd", scene_dir / "passwd.png");
    fs::create_directory_symlink(outside / "private", dir / "shard" / "scenes" / "private");
    fs::create_directory_symlink(outside / "private", dir / "shard" / "atlas");

    const Json merged = validate::merge_results({dir / "shard"}, dir / "merged");
    CHECK(validate::without_run_details(merged) == validate::without_run_details(one));
    const fs::path m = dir / "merged";
    for (const fs::path& p :
         {m / "scenes" / "ambient-only" / "passwd.png", m / "scenes" / "private", m / "atlas"}) {
        INFO(p);
        CHECK(!fs::exists(fs::symlink_status(p)));
    }
    // The shard's own files are there, as regular files, and nothing from outside is.
    std::size_t files = 0;
    for (const auto& e : fs::recursive_directory_iterator(m)) {
        INFO(e.path());
        CHECK(!e.is_symlink());
        if (!e.is_regular_file()) continue;
        ++files;
        const std::string text = test::slurp(e.path());
        CHECK(text.find("secret-") == std::string::npos);
    }
    CHECK(fs::is_regular_file(
        fs::symlink_status(m / "scenes" / "ambient-only" / "native.raytrace.png")));
    CHECK(files > 5);
    std::string warnings;
    for (const Json& w : merged["run"]["warnings"]) warnings += w.get<std::string>() + "\n";
    // A link already in the output folder is not written through.
    const fs::path elsewhere = dir / "elsewhere", trap = dir / "trap";
    fs::create_directories(elsewhere);
    fs::create_directories(trap);
    fs::create_directory_symlink(elsewhere, trap / "scenes");
    CHECK_THROWS_WITH(validate::merge_results({dir / "shard"}, trap),
                      Catch::Contains("expected a folder or nothing, found a symbolic link"));
    CHECK(fs::is_empty(elsewhere));
    CHECK_THAT(warnings, Catch::Contains("passwd.png: a symbolic link") &&
                             Catch::Contains("private: a symbolic link") &&
                             Catch::Contains("atlas: a symbolic link"));
}

TEST_CASE(
    "records: results.json of a real run reads back into records that write the same document, "
    "key for key") {
    if (!test::have_povray()) return;
    const auto dir = test::scratch("records");
    auto o = test::small_options(dir / "out", dir / "cache");
    // Every kind of record: shadows (raster-map, unshadowed), Gouraud compared as
    // Phong (not_checked, as-phong), the closed form, both charts, the atlas.
    o.scenes_dir = test::small_suite(dir / "suite", {"shadow-sphere-on-plane", "teapot-gouraud",
                                                     "tessellated-sphere-phong", "teapot-phong"});
    o.chart = o.atlas = true;
    o.atlas_dir = fs::path(SHADECHECK_SCENES) / "atlas";
    validate::run_validate(o);
    const Json file = test::read_json(dir / "out" / "results.json");
    const validate::Results records = validate::results_from_json(file);
    CHECK(records.scenes.size() == 4);
    CHECK(records.charts.size() == 2);
    CHECK(!records.atlas.empty());
    const Json again = validate::to_json(records);
    CHECK(again.dump() == file.dump());  // ordered: the same keys in the same order
    CHECK(validate::to_json(validate::results_from_json(again)).dump() == again.dump());
    // The typed side: the teapot's POV-Ray comparison as the record holds it.
    const validate::ItemRecord& teapot = records.scenes.at(1);
    REQUIRE(teapot.name == "teapot-gouraud");
    bool seen = false;
    for (const validate::ComparisonRecord& c : teapot.comparisons)
        if (c.id == "native.raytrace--povray") {
            seen = true;
            CHECK(c.a == "native.raytrace-as-phong");
            CHECK(c.not_checked == std::vector<std::string>{"shading.gouraud"});
            REQUIRE(c.measured_verdict);
            CHECK(c.verdict == *c.measured_verdict);
            REQUIRE(c.maps);
            CHECK(fs::exists(dir / "out" / c.maps->abs));
        }
    CHECK(seen);
    CHECK(validate::exit_code(records) == validate::exit_code(file));
}

TEST_CASE(
    "records: a results document that does not follow the schema is refused, naming the key and "
    "what was found") {
    const Json good = {{"format", "shadecheck-validate/1"},
                       {"renderers", Json::array({{{"name", "native"}, {"status", "available"}}})},
                       {"run", {{"shard", "1/1"}, {"seconds", 1.5}, {"warnings", Json::array()}}},
                       {"suite_size", 1},
                       {"scenes", Json::array({{{"name", "s"},
                                                {"renders", Json::array()},
                                                {"comparisons", Json::array()},
                                                {"verdict", "SKIPPED"},
                                                {"reason", "nothing"},
                                                {"kind", "scene"},
                                                {"suite_index", 0}}})},
                       {"charts", Json::array()},
                       {"atlas", Json::array()}};
    CHECK(validate::to_json(validate::results_from_json(good)).dump() == good.dump());
    Json bad = good;
    bad["scenes"][0]["verdict"] = "MAYBE";
    CHECK_THROWS_WITH(validate::results_from_json(bad),
                      Catch::Contains("'MAYBE'") && Catch::Contains("PASS, WARNING, FAILURE"));
    bad = good;
    bad["scenes"][0].erase("suite_index");
    CHECK_THROWS_WITH(validate::results_from_json(bad), Catch::Contains("\"suite_index\""));
    bad = good;
    bad["format"] = "shadecheck-validate/0";
    CHECK_THROWS_WITH(validate::results_from_json(bad),
                      Catch::Contains("expected format \"shadecheck-validate/1\"") &&
                          Catch::Contains("shadecheck-validate/0"));
    bad = good;
    bad["renderers"][0]["status"] = "gone";
    CHECK_THROWS_WITH(validate::results_from_json(bad), Catch::Contains("'gone'"));
}

TEST_CASE(
    "records: compare's pass, warn and fail are PASS, WARNING and FAILURE, and only FAILURE and "
    "ERROR "
    "make a run exit 2") {
    using validate::Verdict;
    CHECK(validate::verdict_from_compare(compare::Verdict::pass) == Verdict::pass);
    CHECK(validate::verdict_from_compare(compare::Verdict::warn) == Verdict::warning);
    CHECK(validate::verdict_from_compare(compare::Verdict::fail) == Verdict::failure);
    for (const Verdict v : {Verdict::pass, Verdict::warning, Verdict::failure, Verdict::error,
                            Verdict::skipped, Verdict::info}) {
        INFO(validate::to_string(v));
        CHECK(validate::verdict_from_string(validate::to_string(v)) == v);
        CHECK(validate::is_problem(v) == (v == Verdict::failure || v == Verdict::error));
        CHECK(kVerdicts.count(validate::to_string(v)));
    }
    CHECK(validate::to_string(validate::verdict_from_compare(compare::Verdict::warn)) ==
          compare::to_string(compare::Verdict::warn));
}
