// The shadecheck command from the outside: exit codes, one-line reasons, no
// partial output files, --help and --version.
#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "tests/support/command.h"

namespace fs = std::filesystem;

namespace {

using Result = shadecheck::test::CommandResult;
using shadecheck::test::slurp;

fs::path scratch() {
    static const fs::path dir = shadecheck::test::scratch_dir("cli-test");
    return dir;
}

Result run(const std::string& args) {
    return shadecheck::test::run_program(SHADECHECK_BINARY, args, scratch());
}

std::string scene_path(const std::string& name) {
    return std::string(SHADECHECK_SCENES) + "/" + name;
}

}  // namespace

TEST_CASE("cli: --version prints the version, the commit built from and the libraries") {
    const Result r = run("--version");
    CHECK(r.exit_code == 0);
    CHECK_THAT(r.out, Catch::StartsWith("shadecheck 0."));
    // The commit the build was made from (regenerated at every build): twelve
    // hex digits, "-dirty" when the tree had changes, and a commit of this
    // repository (HEAD itself after a fresh build; the test may run after a
    // later commit without a rebuild, hence "of this repository").
    const std::smatch m = [&] {
        std::smatch found;
        std::regex_search(r.out, found, std::regex(R"(\(commit ([0-9a-f]{12})(-dirty)?\))"));
        return found;
    }();
    REQUIRE(m.size() == 3);
    const fs::path source = fs::path(SHADECHECK_SCENES).parent_path();
    const Result known = shadecheck::test::run_program(
        "git", "-C '" + source.string() + "' cat-file -e " + m[1].str() + "^{commit}", scratch());
    CHECK(known.exit_code == 0);
    for (const char* lib : {"OpenEXR 3.", "libpng 1.6", "OpenImageIO 2.4", "Eigen 3.4", "oneTBB ",
                            "fmt 9.", "nlohmann-json 3.", "CLI11 2."})
        CHECK_THAT(r.out, Catch::Contains(lib));
}

TEST_CASE("cli: version --renderers names each reference renderer's version") {
    const Result r = run("version --renderers");
    INFO(r.out << r.err);
    CHECK(r.exit_code == 0);
    CHECK_THAT(r.out, Catch::Contains("POV-Ray: 3.7"));
    CHECK_THAT(r.out, Catch::Contains("Blender: 3.4"));
    CHECK_THAT(r.out, Catch::Contains("llvmpipe"));
    CHECK_THAT(r.out, !Catch::Contains("not usable"));
}

TEST_CASE("cli: --help works for the command and every subcommand") {
    for (const char* args : {"--help", "render --help", "validate --help"}) {
        INFO(args);
        const Result r = run(args);
        CHECK(r.exit_code == 0);
        CHECK_THAT(r.out, Catch::Contains("Usage"));
    }
    CHECK_THAT(run("render --help").out, Catch::Contains("--shading"));
}

TEST_CASE("cli: render writes a linear EXR and a PNG and reports method, shading and time") {
    const fs::path exr = scratch() / "phong.exr", png = scratch() / "phong.png";
    const Result r = run("render '" + scene_path("phong-m11.json") + "' -o '" + exr.string() +
                         "' --png '" + png.string() + "' --display log");
    INFO(r.err);
    CHECK(r.exit_code == 0);
    CHECK(fs::file_size(exr) > 0);
    CHECK(fs::file_size(png) > 0);
    CHECK_THAT(r.out, Catch::Contains("raster") && Catch::Contains(" s -> "));
}

TEST_CASE("cli: render --shading auto says what it chose for each mesh, and why") {
    const fs::path exr = scratch() / "teapot.exr";
    const std::string scene =
        std::string(SHADECHECK_TEST_DATA) + "/scenes/teapot_default_shading.json";
    const Result r = run("render '" + scene + "' -o '" + exr.string() + "' --shading auto");
    CHECK(r.exit_code == 0);
    CHECK_THAT(r.out, Catch::Contains("objects[0] (teapot): auto -> "));
    // An object's own shading wins over --shading, and the output says so.
    const Result own = run("render '" + scene_path("teapot-phong.json") + "' -o '" + exr.string() +
                           "' --shading flat");
    CHECK_THAT(own.out, Catch::Contains("keeps its own shading 'phong'"));
}

TEST_CASE(
    "cli: every malformed scene exits non-zero with one line naming its JSON path, and writes "
    "nothing") {
    const fs::path dir = fs::path(SHADECHECK_TEST_DATA) / "malformed";
    std::ifstream list(dir / "expected.tsv");
    REQUIRE(list);
    std::string line;
    int count = 0;
    while (std::getline(list, line)) {
        if (line.empty()) continue;
        const auto tab = line.find('\t');
        REQUIRE(tab != std::string::npos);
        const std::string file = line.substr(0, tab), expected = line.substr(tab + 1);
        const fs::path out = scratch() / ("malformed-" + file + ".exr");
        const Result r = run("render '" + (dir / file).string() + "' -o '" + out.string() + "'");
        INFO(file << ": " << r.err);
        CHECK(r.exit_code != 0);
        CHECK(r.exit_code < 64);  // an error, not a crash or an internal failure
        CHECK_THAT(r.err, Catch::Contains(expected));
        CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
        CHECK(!fs::exists(out));
        ++count;
    }
    CHECK(count >= 25);
}

TEST_CASE(
    "cli: a missing scene file and an unwritable output folder are one-line errors with no file "
    "left") {
    Result r = run("render /no/such/scene.json -o '" + (scratch() / "x.exr").string() + "'");
    CHECK(r.exit_code != 0);
    CHECK_THAT(r.err, Catch::Contains("/no/such/scene.json"));
    const fs::path out = scratch() / "missing-folder" / "out.exr";
    r = run("render '" + scene_path("ambient-only.json") + "' -o '" + out.string() + "'");
    CHECK(r.exit_code != 0);
    CHECK_THAT(r.err, Catch::Contains("missing-folder"));
    CHECK(!fs::exists(out));
}

TEST_CASE(
    "cli: an output folder that cannot be created is a one-line error (exit 1), for every "
    "command") {
    // A path through a regular file: no user, root included, can create it.
    const fs::path file = scratch() / "a-file";
    std::ofstream(file) << "x";
    const std::string bad = (file / "out").string();
    const std::string scene = "'" + scene_path("ambient-only.json") + "'";
    for (const std::string& args :
         {"validate " + scene + " --renderers native --no-cache --out '" + bad + "'",
          "export povray " + scene + " -o '" + bad + "'",
          "export blender " + scene + " -o '" + bad + "'"}) {
        INFO(args);
        const Result r = run(args);
        CHECK(r.exit_code == 1);
        CHECK_THAT(r.err, Catch::Contains(bad + ": cannot create the"));
        CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    }
    CHECK(!fs::exists(file / "out"));
}

TEST_CASE(
    "cli: a JUnit file in a missing folder is refused before the run (exit 1), and merge's is an "
    "error, not a bug") {
    const fs::path dir = scratch();
    const std::string scene = "'" + scene_path("ambient-only.json") + "'";
    const Result v = run("validate " + scene + " --renderers native --out '" +
                         (dir / "v").string() + "' --junit /no/such/dir/x.xml");
    INFO(v.err);
    CHECK(v.exit_code == 1);
    CHECK_THAT(v.err, Catch::Contains(
                          "--junit /no/such/dir/x.xml: the folder /no/such/dir does not exist"));
    CHECK(!fs::exists(dir / "v" / "results.json"));
    // merge writes its JUnit at the end: the failure is an I/O error (exit 1), not "internal error"
    // (70).
    const Result ok =
        run("validate " + scene + " --renderers native --out '" + (dir / "s").string() + "'");
    REQUIRE(ok.exit_code == 0);
    const Result m = run("merge '" + (dir / "s").string() + "' --out '" + (dir / "m").string() +
                         "' --junit /no/such/dir/x.xml");
    INFO(m.err);
    CHECK(m.exit_code == 1);
    CHECK_THAT(m.err, Catch::Contains("/no/such/dir/x.xml") && !Catch::Contains("internal error"));
}

TEST_CASE(
    "cli: render --gouraud-interpolation screen changes a Gouraud mesh under perspective, "
    "perspective is the default, and another value is refused") {
    const std::string scene = "'" + scene_path("atlas/gouraud-screen-space.json") + "'";
    const fs::path dir = scratch();
    const auto exr = [&](const char* n) { return "'" + (dir / n).string() + "'"; };
    REQUIRE(run("render " + scene + " -o " + exr("g-default.exr") + " -q").exit_code == 0);
    REQUIRE(run("render " + scene + " -o " + exr("g-persp.exr") +
                " --gouraud-interpolation perspective -q")
                .exit_code == 0);
    REQUIRE(
        run("render " + scene + " -o " + exr("g-screen.exr") + " --gouraud-interpolation screen -q")
            .exit_code == 0);
    // compare exits 0 for identical images, 2 for a FAILURE.
    CHECK(run("compare " + exr("g-default.exr") + " " + exr("g-persp.exr")).exit_code == 0);
    const Result differ = run("compare " + exr("g-default.exr") + " " + exr("g-screen.exr"));
    CHECK(differ.exit_code == 2);
    CHECK_THAT(differ.out, Catch::Contains("FAILURE"));
    const Result bad =
        run("render " + scene + " -o " + exr("g-bad.exr") + " --gouraud-interpolation affine");
    CHECK(bad.exit_code != 0);
    CHECK_THAT(bad.err, Catch::Contains("--gouraud-interpolation"));
    CHECK_FALSE(fs::exists(dir / "g-bad.exr"));
}

TEST_CASE("cli: an unknown option value is refused before any work") {
    const Result r =
        run("render '" + scene_path("ambient-only.json") + "' -o x.exr --shading glossy");
    CHECK(r.exit_code != 0);
    CHECK_THAT(r.err, Catch::Contains("--shading"));
}

TEST_CASE(
    "cli: validate renders the built-in suite natively into the output folder and prints the "
    "table") {
    const fs::path out = scratch() / "report";
    const Result r =
        run("validate --renderers native --no-chart --no-atlas --max-height 32 --out '" +
            out.string() + "'");
    INFO(r.err);
    CHECK(r.exit_code == 0);
    CHECK_THAT(r.out, Catch::Contains("classroom") && Catch::Contains("verdict"));
    CHECK(fs::exists(out / "scenes" / "classroom" / "native.raytrace.png"));
    CHECK(fs::exists(out / "results.json"));
    CHECK(fs::exists(out / "summary.txt"));
}

TEST_CASE("cli: a misspelt command or option gets the nearest real one, with a usage exit code") {
    struct Case {
        const char* args;
        const char* hint;
    };
    for (const Case& c :
         {Case{"rendr x.json", "'rendr' is not a command; did you mean 'render'?"},
          Case{"render x.json --ouput a.exr",
               "'--ouput' is not an option; did you mean '--output'?"},
          Case{"validate --renderrs native",
               "'--renderrs' is not an option; did you mean '--renderers'?"},
          Case{"compare a.exr b.exr --fail-percnt 2",
               "'--fail-percnt' is not an option; did you mean '--fail-percent'?"}}) {
        const Result r = run(c.args);
        INFO(c.args << "\n" << r.err);
        CHECK(r.exit_code >= 103);
        CHECK(r.exit_code <= 114);
        CHECK_THAT(r.err, Catch::Contains(c.hint));
    }
    // Nothing close: no guess.
    const Result far = run("frobnicate");
    CHECK(far.exit_code == 106);
    CHECK_THAT(far.err, !Catch::Contains("did you mean"));
}
