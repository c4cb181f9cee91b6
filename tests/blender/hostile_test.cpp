// Hostile strings in names cannot reach Python code: the driver is the same
// text for every scene, the names travel only as JSON string values, and a
// scene named to break out of a Python string renders exactly as a benign one.
#include <fmt/format.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/blender/blender_support.h"

using namespace shadecheck;
namespace fs = std::filesystem;

namespace {

std::string json_string(const std::string& s) {
    return nlohmann::json(s).dump();
}

scene::Scene named_scene(const std::vector<std::string>& names) {
    std::string materials, objects;
    for (std::size_t k = 0; k < names.size(); ++k) {
        materials += fmt::format(R"({}{}: {{"ka": 0.5, "kd": 0.5, "ks": 0.3, "m": 5,
                                     "diffuse_color": [{}, 0.5, 0.5]}})",
                                 k ? "," : "", json_string(names[k]), 0.2 + 0.2 * double(k));
        objects += fmt::format(R"({}{{"shape": "plane", "point": [{}, 0, 0], "normal": [0, 1, 0],
                                   "size": 0.9, "material": {}}})",
                               k ? "," : "", -1.5 + double(k), json_string(names[k]));
    }
    return test::make_scene(fmt::format(R"({{"format": "shadecheck-scene/1", "name": "hostile",
      "image": {{"width": 64, "height": 24}},
      "camera": {{"type": "orthographic", "position": [0, 5, 0], "look_at": [0, 0, 0],
                 "up": [0, 0, -1], "height": 1.5}},
      "ambient": [0.3, 0.3, 0.3],
      "lights": [{{"type": "point", "position": [0, 2, 0], "intensity": [2, 2, 2]}}],
      "materials": {{{}}}, "objects": [{}]}})",
                                        materials, objects));
}

std::string read(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

}  // namespace

TEST_CASE("blender: hostile strings in material names cannot reach Python code") {
    const fs::path dir = fs::temp_directory_path() / fmt::format("sc-hostile-{}", ::getpid());
    fs::remove_all(dir);
    fs::create_directories(dir);
    const fs::path canary = dir / "CANARY";
    const std::vector<std::string> hostile = {
        "\"\"\"); __import__('os').system('touch " + canary.string() + "') #",
        "'}\n__import__('os').system('touch " + canary.string() + "')\n{'",
        "}]}\"; exec(\"open('" + canary.string() + "', 'w')\") ; \\", "caf\xc3\xa9\t\\u0041"};
    const std::vector<std::string> benign = {"a", "b", "c", "d"};
    const scene::Scene bad = named_scene(hostile), good = named_scene(benign);
    const auto e_bad = exporters::blender::export_scene(bad);

    SECTION("the driver is fixed text and the names are JSON string values only") {
        const auto files = exporters::blender::write_export(e_bad, dir / "export");
        CHECK(read(files.driver) == exporters::blender::driver_source());
        const nlohmann::json data = nlohmann::json::parse(read(files.data));
        std::vector<std::string> seen;
        for (const auto& m : data.at("materials")) seen.push_back(m.at("scene_name"));
        CHECK(seen == hostile);
        for (const std::string& h : hostile)
            CHECK(exporters::blender::driver_source().find(h) == std::string::npos);
    }
    SECTION("rendered, they change nothing and run nothing") {
        const auto r = test::render_blender_all({bad, good});
        CHECK_FALSE(fs::exists(canary));
        CHECK(r[0].image.rgb == r[1].image.rgb);
        CHECK(r[0].image.max_value() > 0.1f);
    }
    fs::remove_all(dir);
}

// ---- Hostile renderer output: a stand-in `blender` writes what it likes as
// the driver's result.json and term images. Each case is an error within
// seconds (exit 1 from the command line, never 70), naming the field or file.

#include <chrono>
#include <cmath>

#include "tests/support/command.h"

namespace {

/// A stand-in Blender: runs `action` with $outdir set to the driver's output
/// folder (the argument before the data file), then exits 0.
struct FakeBlender {
    fs::path dir, exe;
    FakeBlender(const std::string& tag, const std::string& action) {
        dir = fs::temp_directory_path() / ("sc-hostile-bl-" + tag + "-" + std::to_string(getpid()));
        fs::remove_all(dir);
        fs::create_directories(dir);
        exe = dir / "blender";
        std::ofstream(exe) << "#!/bin/sh\n"
                              "eval \"outdir=\\${$(($# - 1))}\"\n"
                           << action << "\nexit 0\n";
        fs::permissions(exe, fs::perms::owner_all);
    }
    ~FakeBlender() { fs::remove_all(dir); }
};

exporters::blender::Export tiny_blender_export() {
    return exporters::blender::export_scene(test::make_scene(R"({"format": "shadecheck-scene/1",
      "name": "tiny", "image": {"width": 4, "height": 4}, "ambient": [1, 1, 1],
      "materials": {"m": {"ka": 1, "kd": 0, "ks": 0, "m": 1}},
      "objects": [{"shape": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "size": 1,
                   "material": "m"}]})"));
}

std::pair<std::string, double> blender_error(const FakeBlender& fake) {
    reference::BlenderOptions o;
    o.blender = fake.exe;
    o.timeout_seconds = 30;
    const auto start = std::chrono::steady_clock::now();
    std::string msg = "(no error)";
    try {
        reference::render_blender(tiny_blender_export(), o);
    } catch (const Error& e) {
        msg = e.what();
    }
    return {msg, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()};
}

/// The result.json a driver would write for the tiny export's one term.
std::string one_term_result(const std::string& file) {
    return nlohmann::json{
        {"blender_version", "3.4.1"},
        {"render_seconds", 0.1},
        {"terms", {{{"term", tiny_blender_export().terms.at(0)}, {"file", file}}}}}
        .dump();
}

std::string write_result(const std::string& json) {
    return "cat > \"$outdir/result.json\" <<'EOF'\n" + json + "\nEOF";
}

fs::path term_exr(const std::string& name, int w, int h, float odd, bool use_odd) {
    const fs::path dir = test::scratch_dir("hostile-bl-data");
    reference::LinearImage img{w, h, std::vector<float>(3 * std::size_t(w * h), 0.5f)};
    if (use_odd) img.rgb[3 * 2 + 0] = odd;  // pixel (2, 0), channel R
    reference::write_linear_exr(img, dir / name);
    return dir / name;
}

}  // namespace

TEST_CASE("blender output: {} as result.json is an error naming the missing terms") {
    const FakeBlender fake("empty", write_result("{}"));
    const auto [msg, seconds] = blender_error(fake);
    CHECK_THAT(msg, Catch::Contains("result.json: expected an array"));
    CHECK_THAT(msg, Catch::Contains("at terms, found none"));
    CHECK(seconds < 10);
}

TEST_CASE(
    "blender output: result.json of the wrong shape or JSON syntax is an error naming the field") {
    for (const auto& [json, expected] : std::vector<std::pair<std::string, std::string>>{
             {"[1, 2]", "expected an object at the top level"},
             {R"({"terms": 3})", "at terms, found 3"},
             {R"({"terms": [7]})", "expected terms[0] to be an object"},
             {R"({"terms": [{"file": 5}]})", "expected terms[0] to be an object"},
             {R"({"terms": [], "render_seconds": "x"})", "a number >= 0 at render_seconds"},
             {R"({"terms": [{"file": "../../../../etc/passwd"}]})", "a file name in its folder"},
             {R"({"terms": [{"term": "lights[3]", "file": "a.exr"}]})", "to be the term"},
             {"{\"terms\": [\x1b[2J", "expected the driver's result.json, got: "}}) {
        INFO(json);
        const FakeBlender fake("shape", write_result(json));
        const std::string msg = blender_error(fake).first;
        CHECK_THAT(msg, Catch::Contains(expected));
        CHECK(msg.find('\x1b') == std::string::npos);
    }
}

TEST_CASE(
    "blender output: a FIFO or a link to /dev/zero as result.json or as a term image is refused at "
    "once") {
    for (const std::string& action :
         {std::string("mkfifo \"$outdir/result.json\""),
          std::string("ln -s /dev/zero \"$outdir/result.json\""),
          write_result(one_term_result("t.exr")) + "\nmkfifo \"$outdir/t.exr\"",
          write_result(one_term_result("t.exr")) + "\nln -s /dev/zero \"$outdir/t.exr\""}) {
        INFO(action);
        const FakeBlender fake("special", action);
        const auto [msg, seconds] = blender_error(fake);
        CHECK_THAT(msg, Catch::Contains(", not a regular file"));
        CHECK(seconds < 10);
    }
}

TEST_CASE(
    "blender output: a truncated, wrongly sized or non-finite term image is an error naming the "
    "term") {
    const fs::path good = term_exr("good.exr", 4, 4, 0, false);
    const fs::path small = term_exr("small.exr", 2, 2, 0, false);
    const fs::path inf = term_exr("inf.exr", 4, 4, INFINITY, true);
    const std::string term = tiny_blender_export().terms.at(0);
    for (const auto& [copy, expected] : std::vector<std::pair<std::string, std::string>>{
             {"head -c " + std::to_string(fs::file_size(good) / 2) + " '" + good.string() + "'",
              "cannot read"},
             {"cat '" + small.string() + "'", "expected a 4x4 image, got 2x2"},
             {"cat '" + inf.string() + "'", "found inf at pixel (2, 0) channel R"}}) {
        INFO(copy);
        const FakeBlender fake(
            "term", write_result(one_term_result("t.exr")) + "\n" + copy + " > \"$outdir/t.exr\"");
        const std::string msg = blender_error(fake).first;
        CHECK_THAT(msg, Catch::Contains(expected));
        CHECK_THAT(msg, Catch::Contains(term));
    }
}

TEST_CASE(
    "blender output: {} as result.json makes `reference blender` exit 1, not 70, with one line") {
    const FakeBlender fake("cli", write_result("{}"));
    const test::CommandResult r = test::run_program(
        SHADECHECK_BINARY,
        "reference blender '" + std::string(SHADECHECK_SCENES) + "/ambient-only.json' -o '" +
            (fake.dir / "out.exr").string() + "' --blender '" + fake.exe.string() + "'",
        fake.dir);
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, Catch::StartsWith("shadecheck: error: "));
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK_FALSE(fs::exists(fake.dir / "out.exr"));
}
