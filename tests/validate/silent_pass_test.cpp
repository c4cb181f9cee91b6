// validate and merge never pass silently, run as a user runs them: two scenes
// with one name, an empty suite, a shard count larger than the suite, a
// missing shard in merge and a missing renderer each exit non-zero and say
// why (issue 13: "no silent pass"). Native renders at 16 rows; no reference
// renderer is needed (the missing ones are paths that do not exist).
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/support/command.h"

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

using Result = shadecheck::test::CommandResult;
using shadecheck::test::slurp;

fs::path scratch(const std::string& name) {
    static const fs::path root = shadecheck::test::scratch_dir("silent-pass");
    const fs::path d = root / name;
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

Result run(const std::string& args, const fs::path& dir) {
    return shadecheck::test::run_program(SHADECHECK_BINARY, args, dir);
}

std::string quoted(const fs::path& p) {
    std::string q = "'";  // appended, not "'" + s + "'": GCC 12's -Wrestrict false positive
    q += p.string();
    q += "'";
    return q;
}

std::string builtin(const std::string& name) {
    return quoted(fs::path(SHADECHECK_SCENES) / (name + ".json"));
}

/// Native only, small, no cache, no chart or atlas: what every run here shares.
const std::string kQuick = " --no-cache --no-chart --no-atlas --max-height 16 --jobs 2 -q";

/// A copy of a built-in scene under another file name, keeping its `name`.
fs::path copy_scene(const std::string& name, const fs::path& to) {
    fs::create_directories(to.parent_path());
    fs::copy_file(fs::path(SHADECHECK_SCENES) / (name + ".json"), to);
    return to;
}

Json results(const fs::path& out) {
    return Json::parse(slurp(out / "results.json"));
}

const Json* comparison(const Json& scene, const std::string& id) {
    for (const Json& c : scene["comparisons"])
        if (c["id"] == id) return &c;
    return nullptr;
}

const Json* renderer(const Json& doc, const std::string& name) {
    for (const Json& r : doc["renderers"])
        if (r["name"] == name) return &r;
    return nullptr;
}

}  // namespace

TEST_CASE(
    "validate: two scenes with one name are refused before anything runs, naming both files and "
    "the name") {
    const fs::path dir = scratch("duplicate");
    const fs::path a = copy_scene("ambient-only", dir / "suite" / "a.json");
    const fs::path b = copy_scene("ambient-only", dir / "suite" / "b.json");
    const fs::path out = dir / "out";
    for (const std::string& scenes :
         {quoted(a) + " " + quoted(b), "--scenes-dir " + quoted(dir / "suite")}) {
        INFO(scenes);
        const Result r =
            run("validate " + scenes + " --renderers native --out " + quoted(out) + kQuick, dir);
        CHECK(r.exit_code == 1);
        CHECK_THAT(r.err, Catch::Contains(a.string()) && Catch::Contains(b.string()) &&
                              Catch::Contains("\"ambient-only\"") && Catch::Contains("own name"));
        CHECK(!fs::exists(out));  // refused before any output
    }
    // The same file twice is the same clash.
    const Result twice = run("validate " + quoted(a) + " " + quoted(a) +
                                 " --renderers native --out " + quoted(out) + kQuick,
                             dir);
    CHECK(twice.exit_code == 1);
    CHECK_THAT(twice.err, Catch::Contains("\"ambient-only\""));
    // Different names in the same folder run.
    fs::remove(b);
    copy_scene("lambert-sphere", dir / "suite" / "b.json");
    const Result ok = run("validate --scenes-dir " + quoted(dir / "suite") +
                              " --renderers native --out " + quoted(out) + kQuick,
                          dir);
    INFO(ok.err);
    CHECK(ok.exit_code == 0);
    CHECK(results(out)["scenes"].size() == 2);
}

TEST_CASE("validate: an empty --scenes-dir is bad input (exit 1), not a pass over nothing") {
    const fs::path dir = scratch("empty");
    fs::create_directories(dir / "suite" / "atlas");
    std::ofstream(dir / "suite" / "README.txt") << "not a scene\n";
    const fs::path out = dir / "out";
    // Even with the chart and atlas on (they come only with the built-in suite).
    const Result r = run("validate --scenes-dir " + quoted(dir / "suite") +
                             " --renderers native --no-cache --out " + quoted(out),
                         dir);
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, Catch::Contains((dir / "suite").string()) &&
                          Catch::Contains("expected at least one scene") &&
                          Catch::Contains("found none"));
    CHECK(!fs::exists(out));
}

TEST_CASE(
    "validate: a shard count larger than the suite is bad input in every shard, N equal to it "
    "runs") {
    const fs::path dir = scratch("shard-count");
    copy_scene("ambient-only", dir / "suite" / "ambient-only.json");
    copy_scene("lambert-sphere", dir / "suite" / "lambert-sphere.json");
    const std::string base =
        "validate --scenes-dir " + quoted(dir / "suite") + " --renderers native" + kQuick;
    for (const char* shard : {"1/3", "3/3"}) {
        INFO(shard);
        const Result r = run(base + " --shard " + shard + " --out " + quoted(dir / "out"), dir);
        CHECK(r.exit_code == 1);
        CHECK_THAT(r.err, Catch::Contains("expected N <= 2") &&
                              Catch::Contains("shards 3 to 3 would run nothing"));
        CHECK(!fs::exists(dir / "out"));
    }
    for (const char* k : {"1", "2"}) {
        const Result r = run(
            base + " --shard " + k + "/2 --out " + quoted(dir / ("shard" + std::string(k))), dir);
        INFO(r.err);
        CHECK(r.exit_code == 0);
        CHECK(results(dir / ("shard" + std::string(k)))["scenes"].size() == 1);
    }
}

TEST_CASE(
    "validate: a renderer the run asks for that is missing makes each comparison with it an ERROR "
    "(exit 2)") {
    const fs::path dir = scratch("missing-renderer");
    const fs::path out = dir / "out";
    // The default set (native, povray, blender, gl) with POV-Ray and Blender missing.
    const Result r = run("validate " + builtin("ambient-only") + " " + builtin("lambert-sphere") +
                             " --povray " + quoted(dir / "no-such-povray") + " --blender " +
                             quoted(dir / "no-such-blender") + " --out " + quoted(out) + kQuick,
                         dir);
    INFO(r.out << r.err);
    CHECK(r.exit_code == 2);
    const Json doc = results(out);
    for (const char* name : {"povray", "blender"}) {
        INFO(name);
        const Json* x = renderer(doc, name);
        REQUIRE(x);
        CHECK((*x)["status"] == "missing");
        CHECK((*x)["required"] == true);
        CHECK_THAT((*x)["reason"].get<std::string>(), Catch::Contains("--allow-missing"));
        for (const Json& s : doc["scenes"]) {
            INFO(s["name"]);
            CHECK(s["verdict"] == "ERROR");
            // GL is there: it passes ambient-only and skips lambert-sphere (a lit analytic
            // sphere is unsupported in GL), so only the error count is fixed.
            CHECK_THAT(s["reason"].get<std::string>(), Catch::Contains("0 failed, 2 errors"));
            const Json* c = comparison(s, std::string("native.raytrace--") + name);
            REQUIRE(c);
            CHECK((*c)["verdict"] == "ERROR");
            CHECK_THAT((*c)["reason"].get<std::string>(),
                       Catch::Contains("not available") && Catch::Contains("required"));
        }
    }
    // The native comparison still ran and passed.
    CHECK((*comparison(doc["scenes"][0], "native.raytrace--native.raster"))["verdict"] == "PASS");
    // The summary and the report call it missing, not skipped.
    CHECK_THAT(slurp(out / "summary.txt"), Catch::Contains("MISSING (an ERROR: required) povray"));
    CHECK_THAT(slurp(out / "index.html"), Catch::Contains("MISSING <b>povray</b>"));
    // The reason stays at the top of the summary, and JUnit counts errors.
    const std::string summary = slurp(out / "summary.txt");
    CHECK_THAT(summary, Catch::Contains("povray:") && Catch::Contains("blender:") &&
                            Catch::Contains("required"));
    CHECK_THAT(slurp(out / "junit.xml"), Catch::Contains("errors=\"4\""));
}

TEST_CASE(
    "validate: with --allow-missing a missing renderer is a loud SKIPPED and the run exits 0") {
    const fs::path dir = scratch("allow-missing");
    const fs::path out = dir / "out";
    const Result r =
        run("validate " + builtin("ambient-only") + " --renderers native,povray --povray " +
                quoted(dir / "no-such-povray") + " --allow-missing --out " + quoted(out) + kQuick,
            dir);
    INFO(r.out << r.err);
    CHECK(r.exit_code == 0);
    const Json doc = results(out);
    const Json* x = renderer(doc, "povray");
    REQUIRE(x);
    CHECK((*x)["status"] == "skipped");
    CHECK((*x)["required"] == false);
    CHECK(!(*x)["reason"].get<std::string>().empty());
    CHECK((*comparison(doc["scenes"][0], "native.raytrace--povray"))["verdict"] == "SKIPPED");
    CHECK(doc["scenes"][0]["verdict"] == "PASS");
    CHECK_THAT(slurp(out / "summary.txt"), Catch::Contains("SKIPPED povray"));
    // Only the renderers named are required: native alone runs nothing else.
    const Result native =
        run("validate " + builtin("ambient-only") + " --renderers native --povray " +
                quoted(dir / "no-such-povray") + " --out " + quoted(dir / "native") + kQuick,
            dir);
    CHECK(native.exit_code == 0);
    CHECK(results(dir / "native")["renderers"].size() == 1);
}

TEST_CASE(
    "validate: a chart that lacks a required renderer's point is an ERROR, even in a shard with no "
    "scene") {
    const fs::path dir = scratch("chart");
    copy_scene("tessellated-sphere-phong", dir / "suite" / "tessellated-sphere-phong.json");
    // Items: the scene, then the charts tessellated-sphere and teapot; shard 2/3 is the first
    // chart.
    const std::string base = "validate --builtin-dir " + quoted(dir / "suite") +
                             " --renderers native,povray --povray " +
                             quoted(dir / "no-such-povray") +
                             " --no-cache --no-atlas --max-height 16 --jobs 2 -q --shard 2/3";
    const Result r = run(base + " --out " + quoted(dir / "required"), dir);
    INFO(r.out << r.err);
    CHECK(r.exit_code == 2);
    // -q still names the report of a failed run.
    CHECK_THAT(r.out, Catch::Contains("report: " + (dir / "required").string() + "/index.html\n"));
    const Json doc = results(dir / "required");
    CHECK(doc["scenes"].empty());
    REQUIRE(doc["charts"].size() == 1);
    const Json& chart = doc["charts"][0];
    CHECK(chart["verdict"] == "ERROR");
    CHECK_THAT(chart["reason"].get<std::string>(),
               Catch::Contains("POV-Ray not available") && Catch::Contains("required"));
    REQUIRE(chart["reference_status"].size() == 1);
    CHECK(chart["reference_status"][0]["status"] == "error");

    const Result allowed = run(base + " --allow-missing --out " + quoted(dir / "allowed"), dir);
    INFO(allowed.err);
    CHECK(allowed.exit_code == 0);
    CHECK_THAT(allowed.out, !Catch::Contains("report: "));  // -q and a pass: the verdict only
    const Json allowed_doc = results(dir / "allowed");
    REQUIRE(allowed_doc["charts"].size() == 1);
    const Json& kept = allowed_doc["charts"][0];
    CHECK(kept["verdict"] == "PASS");
    CHECK(kept["reference_status"][0]["status"] == "skipped");
}

TEST_CASE("merge: a missing shard is an error (exit 1, nothing written) unless --allow-partial") {
    const fs::path dir = scratch("merge");
    for (const char* n : {"ambient-only", "lambert-sphere", "phong-m3"})
        copy_scene(n, dir / "suite" / (std::string(n) + ".json"));
    const std::string base =
        "validate --scenes-dir " + quoted(dir / "suite") + " --renderers native" + kQuick;
    for (int k = 1; k <= 3; ++k) {
        const Result r = run(base + " --shard " + std::to_string(k) + "/3 --out " +
                                 quoted(dir / ("shard" + std::to_string(k))),
                             dir);
        INFO(r.err);
        REQUIRE(r.exit_code == 0);
    }
    const std::string one_three = quoted(dir / "shard1") + " " + quoted(dir / "shard3");
    const Result missing =
        run("merge " + one_three + " --out " + quoted(dir / "merged") + " -q", dir);
    CHECK(missing.exit_code == 1);
    CHECK_THAT(missing.err, Catch::Contains("shard 2/3 missing") &&
                                Catch::Contains("merged 2 of the suite's 3 items") &&
                                Catch::Contains("--allow-partial"));
    CHECK(!fs::exists(dir / "merged"));

    const Result partial =
        run("merge " + one_three + " --allow-partial --out " + quoted(dir / "merged") + " -q", dir);
    INFO(partial.err);
    CHECK(partial.exit_code == 0);
    CHECK_THAT(partial.err,
               Catch::Contains("warning: partial merge") && Catch::Contains("shard 2/3 missing"));
    const Json doc = results(dir / "merged");
    CHECK(doc["scenes"].size() == 2);
    CHECK(doc["run"]["partial"] == true);

    // The partial merge and the shard it lacks make the whole suite.
    const Result whole = run("merge " + quoted(dir / "merged") + " " + quoted(dir / "shard2") +
                                 " --out " + quoted(dir / "whole") + " -q",
                             dir);
    INFO(whole.err);
    CHECK(whole.exit_code == 0);
    CHECK(results(dir / "whole")["scenes"].size() == 3);
    CHECK(!results(dir / "whole")["run"].contains("partial"));

    // Shards of two different splits do not merge.
    const Result other = run(base + " --shard 2/2 --out " + quoted(dir / "half2"), dir);
    REQUIRE(other.exit_code == 0);
    const Result mixed = run("merge " + quoted(dir / "shard1") + " " + quoted(dir / "half2") +
                                 " --allow-partial --out " + quoted(dir / "mixed") + " -q",
                             dir);
    CHECK(mixed.exit_code == 1);
    CHECK_THAT(mixed.err, Catch::Contains("expected shards of one split") &&
                              Catch::Contains("1/3") && Catch::Contains("2/2"));
}
