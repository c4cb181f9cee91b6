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
