// validate's command line as CI runs it (stdout a pipe): one plain line per
// finished scene, -q keeping the verdict line, --summary-md appending,
// --list with -k, --last-failed reading the previous results. Native only,
// 16 rows: no reference renderer is needed.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>

#include "tests/support/command.h"

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

using Result = shadecheck::test::CommandResult;
using shadecheck::test::slurp;

fs::path scratch(const std::string& name) {
    static const fs::path root = shadecheck::test::scratch_dir("validate-cli");
    const fs::path d = root / name;
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

Result run(const std::string& args, const fs::path& dir) {
    return shadecheck::test::run_program(SHADECHECK_BINARY, args, dir);
}

std::string scene(const std::string& name) {
    return "'" + std::string(SHADECHECK_SCENES) + "/" + name + ".json'";
}

std::size_t lines(const std::string& s) {
    return std::size_t(std::count(s.begin(), s.end(), '\n'));
}

}  // namespace

TEST_CASE(
    "validate cli: piped, one line per finished scene, -q prints only the verdict line, "
    "--summary-md appends") {
    const fs::path dir = scratch("progress");
    const std::string common = scene("ambient-only") + " " + scene("phong-m3") +
                               " --renderers native --max-height 16 --out '" +
                               (dir / "out").string() + "'";
    const Result r =
        run("validate " + common + " --summary-md '" + (dir / "s.md").string() + "'", dir);
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    const std::regex line(R"(\[[12]/2\] scene (ambient-only|phong-m3): PASS \([0-9.]+ s\)\n)");
    CHECK(std::distance(std::sregex_iterator(r.out.begin(), r.out.end(), line),
                        std::sregex_iterator()) == 2);
    const Result q =
        run("validate -q " + common + " --summary-md '" + (dir / "s.md").string() + "'", dir);
    INFO(q.out);
    CHECK(q.exit_code == 0);
    CHECK(lines(q.out) == 1);
    CHECK_THAT(q.out,
               Catch::Contains("junit: 2 tests, 0 failures") && Catch::EndsWith("-> PASS\n"));
    // Appended, not replaced: both runs' summaries are there.
    const std::string md = slurp(dir / "s.md");
    const std::regex heading("## shadecheck validate: PASS");
    CHECK(std::distance(std::sregex_iterator(md.begin(), md.end(), heading),
                        std::sregex_iterator()) == 2);
}

TEST_CASE("validate cli: --list -k lists what would run and runs nothing") {
    const fs::path dir = scratch("list");
    const Result r =
        run("validate --list -k '^phong-m1$' -k '^lambert' --out '" + (dir / "out").string() + "'",
            dir);
    INFO(r.out << r.err);
    CHECK(r.exit_code == 0);
    CHECK(lines(r.out) == 2);
    CHECK_THAT(r.out,
               Catch::StartsWith("scene lambert-sphere (") && Catch::Contains("scene phong-m1 ("));
    CHECK(!fs::exists(dir / "out"));
    const Result none = run("validate --list -k no-such-scene", dir);
    CHECK(none.exit_code == 1);
    CHECK_THAT(none.err, Catch::Contains("-k 'no-such-scene'") && Catch::Contains("selected none"));
}

TEST_CASE("validate cli: --last-failed runs the items that failed in OUT/results.json") {
    const fs::path dir = scratch("last-failed");
    const std::string out = " --out '" + (dir / "out").string() + "'";
    const std::string scenes = scene("ambient-only") + " " + scene("phong-m3");
    const Result missing = run("validate " + scenes + " --last-failed --list" + out, dir);
    CHECK(missing.exit_code == 1);
    CHECK_THAT(missing.err, Catch::Contains("--last-failed") && Catch::Contains("results.json"));
    REQUIRE(
        run("validate " + scenes + " --renderers native --max-height 16" + out, dir).exit_code ==
        0);
    // Nothing failed: every item runs (as pytest's --last-failed does), and it says so.
    const Result all = run("validate " + scenes + " --last-failed --list" + out, dir);
    CHECK(lines(all.out) == 2);
    CHECK_THAT(all.err, Catch::Contains("no item failed"));
    // Plant a failure of phong-m3 in the previous results.
    Json j = Json::parse(slurp(dir / "out" / "results.json"));
    for (Json& s : j["scenes"])
        if (s["name"] == "phong-m3") s["verdict"] = "FAILURE";
    std::ofstream(dir / "out" / "results.json") << j.dump(2);
    const Result r = run("validate " + scenes + " --last-failed --list" + out, dir);
    INFO(r.out << r.err);
    CHECK(r.exit_code == 0);
    CHECK(lines(r.out) == 1);
    CHECK_THAT(r.out, Catch::StartsWith("scene phong-m3 ("));
}

namespace {

/// A copy of the built-in scene `from` at `to`, its `name` set to `name`.
void copy_scene_named(const std::string& from, const fs::path& to, const std::string& name) {
    Json j = Json::parse(slurp(fs::path(SHADECHECK_SCENES) / (from + ".json")));
    j["name"] = name;
    fs::create_directories(to.parent_path());
    std::ofstream(to) << j.dump(2);
}

}  // namespace

TEST_CASE(
    "validate cli: the built-in suite is the one beside the executable, "
    "share/shadecheck/scenes in the build tree") {
    const fs::path dir = scratch("builtin-beside");
    const fs::path suite = fs::path(SHADECHECK_BINARY).parent_path() / "share/shadecheck/scenes";
    const Result r = run("validate --list", dir);
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    CHECK_THAT(r.out,
               Catch::Contains("scene phong-m1 (" + (suite / "phong-m1.json").string() + ")\n") &&
                   Catch::Contains("\nchart teapot\n") && Catch::Contains("\natlas "));
    // Not the source tree's scenes/: the build's copy (a copied or installed
    // tree runs its own; tests/package/package_test.py shows it).
    CHECK_THAT(r.out, !Catch::Contains(std::string(SHADECHECK_SCENES) + "/phong-m1.json"));
    // --suite builtin is the same suite.
    CHECK(run("validate --list --suite builtin", dir).out == r.out);
}

TEST_CASE(
    "validate cli: --scenes-dir runs every *.json in DIR without chart or atlas, --suite builtin "
    "adds the built-in suite, names stay unique") {
    const fs::path dir = scratch("scenes-dir");
    copy_scene_named("ambient-only", dir / "mine" / "a.json", "mine-ambient");
    copy_scene_named("lambert-sphere", dir / "mine" / "b.json", "mine-lambert");
    copy_scene_named("phong-m3", dir / "mine" / "sub" / "c.json",
                     "mine-sub");  // not a *.json in DIR
    std::ofstream(dir / "mine" / "notes.txt") << "not a scene\n";
    const std::string mine = " --scenes-dir '" + (dir / "mine").string() + "'";

    const Result own = run("validate --list" + mine, dir);
    INFO(own.out << own.err);
    REQUIRE(own.exit_code == 0);
    CHECK(own.out == "scene mine-ambient (" + (dir / "mine" / "a.json").string() +
                         ")\nscene mine-lambert (" + (dir / "mine" / "b.json").string() + ")\n");

    const Result builtin = run("validate --list", dir);
    const Result both = run("validate --list --suite builtin" + mine, dir);
    INFO(both.out << both.err);
    REQUIRE(both.exit_code == 0);
    CHECK(lines(both.out) == lines(builtin.out) + 2);
    CHECK_THAT(both.out, Catch::Contains("scene phong-m1 (") &&
                             Catch::Contains("scene mine-lambert (") &&
                             Catch::Contains("\nchart teapot\n") && Catch::Contains("\natlas "));

    // It runs: two scenes, natively, and nothing else.
    const Result ran = run("validate --renderers native --max-height 16 --no-cache -q --out '" +
                               (dir / "out").string() + "'" + mine,
                           dir);
    INFO(ran.out << ran.err);
    CHECK(ran.exit_code == 0);
    const Json doc = Json::parse(slurp(dir / "out" / "results.json"));
    CHECK(doc["scenes"].size() == 2);
    CHECK(doc["charts"].empty());
    CHECK(doc["atlas"].empty());

    // A scene of DIR named as a built-in one: the existing clash, exit 1.
    copy_scene_named("ambient-only", dir / "clash" / "x.json", "ambient-only");
    const Result clash =
        run("validate --list --suite builtin --scenes-dir '" + (dir / "clash").string() + "'", dir);
    CHECK(clash.exit_code == 1);
    CHECK_THAT(clash.err, Catch::Contains((dir / "clash" / "x.json").string()) &&
                              Catch::Contains("\"ambient-only\"") && Catch::Contains("own name"));

    const Result missing =
        run("validate --list --scenes-dir '" + (dir / "no-such").string() + "'", dir);
    CHECK(missing.exit_code == 1);
    CHECK_THAT(missing.err, Catch::Contains((dir / "no-such").string()) &&
                                Catch::Contains("--scenes-dir folder not found"));

    const Result bad = run("validate --list --suite everything", dir);
    CHECK(bad.exit_code != 0);
    CHECK_THAT(bad.err, Catch::Contains("--suite") && Catch::Contains("builtin"));
}

TEST_CASE("validate cli: --builtin-dir that does not exist is an error naming it") {
    const fs::path dir = scratch("builtin-dir");
    const Result r = run("validate --list --builtin-dir '" + (dir / "none").string() + "'", dir);
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, Catch::Contains((dir / "none").string()) &&
                          Catch::Contains("built-in scene folder not found") &&
                          Catch::Contains("--scenes-dir"));
}
