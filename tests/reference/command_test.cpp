// The renderer protocol's command (reference/command.h): splitting COMMAND as
// a POSIX shell splits words without running a shell, the placeholders, and
// running a user's renderer with every failure named.
#include <fmt/format.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "reference/command.h"
#include "reference/process.h"
#include "renderer/render.h"
#include "scene/error.h"
#include "scene/loader.h"
#include "tests/reference/command_support.h"
#include "tests/support/error_of.h"
#include "util/image_file.h"

using namespace shadecheck;
namespace fs = std::filesystem;
using reference::split_command;
using test::error_of;
using Words = std::vector<std::string>;

TEST_CASE("command words: blanks separate words, runs of blanks are one separator") {
    CHECK(split_command("a b") == Words{"a", "b"});
    CHECK(split_command("  a \t b\n c  ") == Words{"a", "b", "c"});
    CHECK(split_command("") == Words{});
    CHECK(split_command(" \t ") == Words{});
    CHECK(split_command("render --method raytrace") == Words{"render", "--method", "raytrace"});
}

TEST_CASE("command words: single quotes keep everything literally") {
    CHECK(split_command("'a b'") == Words{"a b"});
    CHECK(split_command("'a \\\" $x | `y`'") == Words{"a \\\" $x | `y`"});
    CHECK(split_command("x'y'z") == Words{"xyz"});
    CHECK(split_command("''") == Words{""});
    CHECK(split_command("a '' b") == Words{"a", "", "b"});
    CHECK(split_command("'a\\'") == Words{"a\\"});  // no escape inside single quotes
}

TEST_CASE("command words: double quotes keep all but their four escapes") {
    CHECK(split_command("\"a b\"") == Words{"a b"});
    CHECK(split_command(R"("a\"b")") == Words{"a\"b"});
    CHECK(split_command(R"("a\\b")") == Words{"a\\b"});
    CHECK(split_command(R"("a\$b")") == Words{"a$b"});
    CHECK(split_command(R"("a\`b")") == Words{"a`b"});
    CHECK(split_command(R"("a\nb")") == Words{"a\\nb"});  // any other backslash stays
    CHECK(split_command("\"a\\\nb\"") == Words{"ab"});    // backslash-newline is removed
    CHECK(split_command("\"x | y ; z > w\"") == Words{"x | y ; z > w"});
    CHECK(split_command("\"'\"") == Words{"'"});
    CHECK(split_command("\"\"") == Words{""});
    CHECK(split_command("a\"b c\"d") == Words{"ab cd"});
}

TEST_CASE("command words: a backslash outside quotes keeps the next character") {
    CHECK(split_command("a\\ b") == Words{"a b"});
    CHECK(split_command("\\|") == Words{"|"});
    CHECK(split_command("\\$HOME") == Words{"$HOME"});
    CHECK(split_command("\\'") == Words{"'"});
    CHECK(split_command("\\\\") == Words{"\\"});
    CHECK(split_command("a\\\nb") == Words{"ab"});  // line continuation
    CHECK_THAT(error_of([] { split_command("a\\"); }), Catch::Contains("escapes nothing"));
}

TEST_CASE("command words: an unquoted shell operator is refused, not run through a shell") {
    for (const char* op : {"|", "&", ";", "<", ">", "$", "`", "(", ")"}) {
        const std::string cmd = std::string("render a ") + op + " b";
        const std::string msg = error_of([&] { split_command(cmd); });
        INFO(cmd);
        CHECK_THAT(msg, Catch::Contains(std::string("unquoted '") + op + "' at character 10"));
        CHECK_THAT(msg, Catch::Contains("not run through a shell"));
        CHECK_THAT(msg, Catch::Contains("quote it"));
        // Quoted or escaped, the same character is a literal.
        CHECK(split_command(std::string("render a '") + op + "' b") ==
              Words{"render", "a", op, "b"});
        CHECK(split_command(std::string("render a \\") + op + " b") ==
              Words{"render", "a", op, "b"});
    }
    CHECK_THAT(error_of([] { split_command("r $HOME"); }), Catch::Contains("'$'"));
    CHECK_THAT(error_of([] { split_command("r a>b"); }), Catch::Contains("'>'"));
    // Globbing characters stay literal: nothing expands them.
    CHECK(split_command("r *.exr ~ ?") == Words{"r", "*.exr", "~", "?"});
}

TEST_CASE("command words: an unterminated quote is refused naming it") {
    const std::string single = error_of([] { split_command("render 'abc"); });
    CHECK_THAT(single, Catch::Contains("unterminated single quote"));
    CHECK_THAT(single, Catch::Contains("character 8"));
    const std::string dbl = error_of([] { split_command("render \"abc"); });
    CHECK_THAT(dbl, Catch::Contains("unterminated double quote"));
    CHECK_THAT(dbl, Catch::Contains("character 8"));
    CHECK_THAT(error_of([] { split_command(R"(r "a\")"); }),
               Catch::Contains("unterminated double quote"));
}

TEST_CASE("command placeholders: each is replaced inside any word") {
    reference::Placeholders v{"/s/scene.json", "/d/out.exr", "/d", 64, 48};
    CHECK(reference::substitute("{scene}", v) == "/s/scene.json");
    CHECK(reference::substitute("--out={out}", v) == "--out=/d/out.exr");
    CHECK(reference::substitute("{width}x{height}", v) == "64x48");
    CHECK(reference::substitute("{dir}/log.txt", v) == "/d/log.txt");
    CHECK(reference::substitute("plain", v) == "plain");
    CHECK(reference::placeholders_in("{out}{dir}-{width}") == Words{"out", "dir", "width"});
}

TEST_CASE("command placeholders: doubled braces are literal braces") {
    reference::Placeholders v{"S", "O", "D", 1, 2};
    CHECK(reference::substitute("{{", v) == "{");
    CHECK(reference::substitute("}}", v) == "}");
    CHECK(reference::substitute("{{out}}", v) == "{out}");
    CHECK(reference::substitute("{{{out}}}", v) == "{O}");
    CHECK(reference::placeholders_in("{{out}}").empty());
}

TEST_CASE("command placeholders: any other brace is refused naming it") {
    const std::string unknown = error_of([] { reference::placeholders_in("--size={size}"); });
    CHECK_THAT(unknown, Catch::Contains("unknown placeholder {size}"));
    CHECK_THAT(unknown, Catch::Contains("--size={size}"));
    CHECK_THAT(unknown, Catch::Contains("{scene}, {out}, {width}, {height} or {dir}"));
    CHECK_THAT(error_of([] { reference::placeholders_in("{OUT}"); }),
               Catch::Contains("unknown placeholder {OUT}"));
    CHECK_THAT(error_of([] { reference::placeholders_in("{}"); }),
               Catch::Contains("unknown placeholder {}"));
    CHECK_THAT(error_of([] { reference::placeholders_in("a{out"); }),
               Catch::Contains("unmatched '{'"));
    CHECK_THAT(error_of([] { reference::placeholders_in("a}b"); }), Catch::Contains("lone '}'"));
}

TEST_CASE("command: a command without {out} or without a word is refused") {
    CHECK_THAT(error_of([] { reference::parse_render_command("render {scene}"); }),
               Catch::Contains("expected {out}"));
    CHECK_THAT(error_of([] { reference::parse_render_command("render '{{out}}'"); }),
               Catch::Contains("expected {out}"));
    CHECK_THAT(error_of([] { reference::parse_render_command("   "); }),
               Catch::Contains("no word"));
    const reference::RenderCommand c =
        reference::parse_render_command("'my renderer' {scene} \"-o\" {out}");
    CHECK(c.words == Words{"my renderer", "{scene}", "-o", "{out}"});
    // The splitter's refusals come through.
    CHECK_THAT(error_of([] { reference::parse_render_command("r {out} | tee"); }),
               Catch::Contains("not run through a shell"));
}

TEST_CASE("command: the program is a path with a slash, else searched on PATH") {
    const fs::path sh = reference::resolve_program(reference::parse_render_command("sh {out}"));
    CHECK(sh == reference::find_on_path("sh"));
    CHECK(sh.is_absolute());
    CHECK(reference::resolve_program(reference::parse_render_command("/bin/sh {out}")) ==
          "/bin/sh");
    const std::string missing = error_of([] {
        reference::resolve_program(
            reference::parse_render_command("no-such-renderer-xyz {scene} {out}"));
    });
    CHECK_THAT(missing, Catch::Contains("no-such-renderer-xyz"));
    CHECK_THAT(missing, Catch::Contains("not found on PATH"));
    const std::string path = error_of([] {
        reference::resolve_program(reference::parse_render_command("./nowhere/render {out}"));
    });
    CHECK_THAT(path, Catch::Contains("./nowhere/render"));
    CHECK_THAT(path, Catch::Contains("not found"));
    const std::string folder =
        error_of([] { reference::resolve_program(reference::parse_render_command("/tmp {out}")); });
    CHECK_THAT(folder, Catch::Contains("not an executable file"));
}

// ---- running a user's renderer ---------------------------------------------------------

using test::prepared_exr;
using test::small_scene;

namespace {

reference::CommandResult run(const std::string& command, const scene::Scene& s, double timeout = 60,
                             bool keep = false) {
    reference::CommandOptions o;
    o.name = "mine";
    o.timeout_seconds = timeout;
    o.keep_scratch = keep;
    return reference::render_command(reference::parse_render_command(command), s, o);
}

std::string run_error(const std::string& command, const scene::Scene& s, double timeout = 60) {
    return error_of([&] { run(command, s, timeout); });
}

}  // namespace

TEST_CASE("command run: shadecheck render as the user's renderer gives native's image and ids") {
    const fs::path dir = test::scratch("native");
    const scene::Scene s = scene::load_scene(small_scene(dir, "phong-m3", 32, 24));
    const reference::CommandResult r = run(
        fmt::format("'{}' render --method raytrace {{scene}} -o {{out}} -q", SHADECHECK_BINARY), s);
    renderer::RenderOptions ro;
    ro.method = scene::Method::raytrace;
    const renderer::Render native = renderer::render(s, ro);
    REQUIRE(r.image.width == 32);
    REQUIRE(r.image.height == 24);
    REQUIRE(r.object_id);
    double worst = 0;
    for (std::size_t k = 0; k < r.image.rgb.size(); ++k)
        worst = std::max(worst, std::abs(double(r.image.rgb[k]) - double(native.rgb[k])));
    CHECK(worst == 0);
    std::size_t ids_off = 0, objects = 0;
    for (std::size_t p = 0; p < r.object_id->size(); ++p) {
        ids_off += (*r.object_id)[p] != native.object_id[p];
        objects += (*r.object_id)[p] > 0;
    }
    CHECK(ids_off == 0);
    CHECK(objects > 0);  // the sphere is in view: the ids are not all background
    CHECK(r.seconds > 0);
}

TEST_CASE("command run: the placeholders, the working folder and the environment") {
    const fs::path dir = test::scratch("placeholders");
    const scene::Scene s = scene::load_scene(small_scene(dir, "phong-m3", 16, 12));
    const fs::path image = prepared_exr(dir / "ok.exr", s, test::Ids::native);
    ::setenv("SHADECHECK_COMMAND_TEST", "seen", 1);
    const std::string cmd = fmt::format(
        "sh -c 'echo \"$PWD|$1|$2|$3|$4|$SHADECHECK_COMMAND_TEST\" > \"$3/args.txt\" && cp "
        "\"$5\" \"$4\"' sh {{width}} {{height}} {{dir}} {{out}} '{}' {{scene}} '{{{{literal}}}}'",
        image.string());
    const reference::CommandResult r = run(cmd, s, 60, true);
    const std::string args = test::slurp(r.scratch / "work" / "args.txt");
    const std::string d = (r.scratch / "work").string();
    CHECK(args == fmt::format("{}|16|12|{}|{}/out.exr|seen\n", d, d, d));
    // The words after substitution: the scene is the file itself (validate did not change it).
    REQUIRE(r.argv.size() == 11);
    CHECK(r.argv[9] == fs::absolute(s.source).lexically_normal().string());
    CHECK(r.argv[10] == "{literal}");
    CHECK(fs::exists(r.scratch / "work" / "renderer.stdout"));
    CHECK(fs::exists(r.scratch / "work" / "renderer.stderr"));
    fs::remove_all(r.scratch);
}

TEST_CASE("command run: a changed scene is given as a copy with its new size and absolute paths") {
    const fs::path dir = test::scratch("copy");
    scene::Scene s = scene::load_scene(small_scene(dir, "phong-m3", 64, 48));
    CHECK_FALSE(reference::changed_scene_text(s));  // as written: the file itself
    s.image.width = 32, s.image.height = 24;        // as --max-height 24 does
    const auto copy = reference::changed_scene_text(s);
    REQUIRE(copy);
    const auto j = nlohmann::json::parse(*copy);
    CHECK(j["image"]["width"] == 32);
    CHECK(j["image"]["height"] == 24);
    // The copy loads and is the changed scene.
    const fs::path file = dir / "copy.json";
    std::ofstream(file) << *copy;
    CHECK(scene::load_scene(file).image.width == 32);
    // A mesh file's relative path is made absolute in a copy.
    for (const char* f : {"cube.obj", "cube.mtl"})
        fs::copy_file(fs::path(SHADECHECK_TEST_DATA) / "meshes" / f, dir / f);
    std::ofstream(dir / "mesh.json") << R"({"format": "shadecheck-scene/1", "name": "m",
      "image": {"width": 8, "height": 8},
      "camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]},
      "materials": {"a": {"ka": 0.1, "kd": 0.5, "ks": 0.2, "m": 3}},
      "objects": [{"shape": "mesh", "file": "cube.obj", "material": "a"}]})";
    scene::Scene m = scene::load_scene(dir / "mesh.json");
    m.image.height = 4;
    const auto mj = nlohmann::json::parse(*reference::changed_scene_text(m));
    CHECK(mj["objects"][0]["file"] == (dir / "cube.obj").string());
    // Gouraud meshes shaded Phong, Phong highlights made Blinn: the twins validate renders.
    m = scene::load_scene(dir / "mesh.json");
    m.objects[0].shading = scene::Shading::phong;
    m.materials[0].highlight = scene::Highlight::blinn;
    const auto tj = nlohmann::json::parse(*reference::changed_scene_text(m));
    CHECK(tj["objects"][0]["shading"] == "phong");
    CHECK(tj["materials"]["a"]["highlight"] == "blinn");
}

TEST_CASE("command run: a non-zero exit names the status and the last lines of stderr") {
    const fs::path dir = test::scratch("exit3");
    const scene::Scene s = scene::load_scene(small_scene(dir, "phong-m3", 8, 8));
    const std::string msg =
        run_error("sh -c 'echo first >&2; echo \"no light\" >&2; exit 3' sh {out}", s);
    CHECK_THAT(msg, Catch::Contains("renderer mine (/"));
    CHECK_THAT(msg, Catch::Contains("rendering scene 'phong-m3'"));
    CHECK_THAT(msg, Catch::Contains("exited with status 3"));
    CHECK_THAT(msg, Catch::Contains("last lines of stderr: first | no light"));
    CHECK_THAT(run_error("sh -c 'kill -9 $$' sh {out}", s), Catch::Contains("killed by signal 9"));
}

TEST_CASE("command run: a renderer that hangs is stopped at the timeout, its group killed") {
    const fs::path dir = test::scratch("hang");
    const scene::Scene s = scene::load_scene(small_scene(dir, "phong-m3", 8, 8));
    const auto t0 = std::chrono::steady_clock::now();
    // The child sleep is in the renderer's process group: it goes too.
    const std::string msg = run_error("sh -c 'sleep 30 & sleep 30' sh {out}", s, 1);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    CHECK_THAT(msg, Catch::Contains("timed out after 1 s"));
    CHECK(seconds < 10);
}

TEST_CASE("command run: what is wrong with the output file is named") {
    const fs::path dir = test::scratch("outputs");
    const scene::Scene s = scene::load_scene(small_scene(dir, "phong-m3", 16, 12));
    CHECK_THAT(run_error("true {out}", s), Catch::Contains("no output file"));
    CHECK_THAT(run_error("ln -s /etc/passwd {out}", s),
               Catch::Contains("expected a regular file, found a symbolic link"));
    CHECK_THAT(run_error("truncate -s 5000000 {out}", s),
               Catch::Contains("5000000 bytes, expected at most 1052416 for 16x12"));
    CHECK_THAT(run_error(fmt::format("cp '{}' {{out}}", s.source.string()), s),
               Catch::Contains("not an OpenEXR file"));
    scene::Scene big = s;
    big.image.width = 20, big.image.height = 10;
    const fs::path wrong = prepared_exr(dir / "wrong-size.exr", big, test::Ids::none);
    CHECK_THAT(run_error(fmt::format("cp '{}' {{out}}", wrong.string()), s),
               Catch::Contains("wrong size 20x10, expected 16x12"));
    const fs::path no_green = dir / "no-green.exr";
    {
        image_file::WriteSpec spec = image_file::rgb_spec(16, 12, image_file::PixelType::float32);
        spec.channels = {"R", "B", "Y"};
        const std::vector<float> v(3 * 16 * 12, 0.5f);
        image_file::write(no_green, spec, v.data());
    }
    const std::string green = run_error(fmt::format("cp '{}' {{out}}", no_green.string()), s);
    CHECK_THAT(green, Catch::Contains("missing channel G"));
    CHECK_THAT(green, Catch::Contains("found B, R, Y") || Catch::Contains("found R, B, Y"));
    const fs::path half_ids = dir / "bad-ids.exr";
    {
        image_file::WriteSpec spec = image_file::rgb_spec(16, 12, image_file::PixelType::float32);
        spec.channels.push_back("objectId");
        std::vector<float> v(4 * 16 * 12, 0.0f);
        v[4 * 5 + 3] = 1.5f;
        image_file::write(half_ids, spec, v.data());
    }
    CHECK_THAT(run_error(fmt::format("cp '{}' {{out}}", half_ids.string()), s),
               Catch::Contains("objectId 1.5 at pixel (5, 0): expected a whole number"));
    const fs::path nan = dir / "nan.exr";
    {
        image_file::WriteSpec spec = image_file::rgb_spec(16, 12, image_file::PixelType::float32);
        std::vector<float> v(3 * 16 * 12, 0.0f);
        v[3 * 17 + 1] = std::numeric_limits<float>::quiet_NaN();
        image_file::write(nan, spec, v.data());
    }
    CHECK_THAT(run_error(fmt::format("cp '{}' {{out}}", nan.string()), s),
               Catch::Contains("pixel (1, 1) channel G"));
}

TEST_CASE("command run: an image without objectId is read, with no ids") {
    const fs::path dir = test::scratch("no-ids");
    const scene::Scene s = scene::load_scene(small_scene(dir, "phong-m3", 16, 12));
    const fs::path image = prepared_exr(dir / "rgb.exr", s, test::Ids::none);
    const reference::CommandResult r = run(fmt::format("cp '{}' {{out}}", image.string()), s);
    CHECK_FALSE(r.object_id);
    CHECK(r.image.max_value() > 0);
}

TEST_CASE("command run: a program that is missing is named before anything runs") {
    const fs::path dir = test::scratch("missing");
    const scene::Scene s = scene::load_scene(small_scene(dir, "phong-m3", 8, 8));
    CHECK_THAT(run_error("no-such-renderer-xyz {scene} {out}", s),
               Catch::Contains("renderer program no-such-renderer-xyz: not found on PATH"));
}

// ---- the command line ------------------------------------------------------------------

namespace {

test::CliResult cli(const std::string& args, const fs::path& dir) {
    return test::run_cli(std::string("'") + SHADECHECK_BINARY + "' " + args, dir);
}

}  // namespace

TEST_CASE("command cli: a bad --renderer is a usage error, exit 64, naming the flag and value") {
    const fs::path dir = test::scratch("cli-usage");
    const std::string scene = test::small_scene(dir, "phong-m3", 8, 8).string();
    const std::string v = "validate --renderers native --no-chart --no-atlas --out '" +
                          (dir / "out").string() + "' '" + scene + "' ";
    struct Case {
        std::string args, expected;
    };
    const std::vector<Case> cases = {
        {"--renderer 'Mine=r {out}'", "--renderer 'Mine=r {out}': expected a name of"},
        {"--renderer 'r {out}'", "--renderer 'r {out}': expected NAME=COMMAND"},
        {"--renderer 'mine='", "expected a COMMAND after '='"},
        {"--renderer 'povray=r {out}'", "built-in renderer's name"},
        {"--renderer '" + std::string(33, 'a') + "=r {out}'", "at most 32 characters, got 33"},
        {"--renderer 'mine=r {scene} {out} | tee log'", "unquoted '|'"},
        {"--renderer \"mine=r 'x {out}\"", "unterminated single quote"},
        {"--renderer 'mine=r {scene} {output}'", "unknown placeholder {output}"},
        {"--renderer 'mine=r {scene}'", "expected {out}"},
        {"--renderer 'mine=r {out}' --renderer 'mine=s {out}'", "given twice"},
        {"--renderer 'mine=r {out}' --renderer-fidelity 'other=f.json'",
         "no --renderer other=COMMAND"},
        {"--renderer 'mine=r {out}' --renderer-fidelity 'mine'", "expected NAME=FILE"},
    };
    for (const Case& c : cases) {
        INFO(c.args);
        const test::CliResult r = cli(v + c.args, dir);
        CHECK(r.exit_code == 64);
        CHECK_THAT(r.err, Catch::Contains("shadecheck: usage error: "));
        CHECK_THAT(r.err, Catch::Contains(c.expected));
    }
    CHECK_FALSE(fs::exists(dir / "out"));  // refused before anything runs
    const test::CliResult r = cli("reference cmd --renderer 'r {scene}' '" + scene + "' -o '" +
                                      (dir / "x.exr").string() + "'",
                                  dir);
    CHECK(r.exit_code == 64);
    CHECK_THAT(r.err, Catch::Contains("--renderer 'r {scene}': renderer command: expected {out}"));
}

TEST_CASE(
    "command cli: reference cmd writes linear float RGB with objectId and the fidelity rows") {
    const fs::path dir = test::scratch("cli-reference");
    const std::string scene = test::small_scene(dir, "phong-m3", 16, 12).string();
    std::ofstream(dir / "fidelity.json") << R"({"format": "shadecheck-fidelity/1", "renderer": "x",
      "entries": [{"feature": "specular.phong", "status": "approximate", "why": "float",
                   "bound": {"value": 1e-4, "kind": "relative"}},
                  {"feature": "shape.teapot", "status": "unsupported", "why": "no teapot"}]})";
    const fs::path out = dir / "mine.exr";
    const test::CliResult r =
        cli(fmt::format("reference cmd --renderer \"'{}' render --method raytrace {{scene}} -o "
                        "{{out}} -q\" --fidelity '{}' '{}' -o '{}'",
                        SHADECHECK_BINARY, (dir / "fidelity.json").string(), scene, out.string()),
            dir);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    CHECK_THAT(r.out, Catch::Contains("phong-m3:"));
    CHECK_THAT(r.out, Catch::Contains("16x12, with objectId"));
    const auto in = image_file::open(out);
    CHECK(in->header().channels == std::vector<std::string>{"R", "G", "B", "objectId"});
    CHECK(in->header().pixel_type == "float");
    const auto rows = nlohmann::json::parse(test::slurp(dir / "mine.fidelity.json"));
    REQUIRE(rows["entries"].size() == 1);  // the teapot row does not apply to this scene
    CHECK(rows["entries"][0]["feature"] == "specular.phong");
    // A failing renderer: exit 1, the reason, nothing written.
    const fs::path none = dir / "none.exr";
    const test::CliResult bad =
        cli(fmt::format("reference cmd --renderer \"sh -c 'exit 3' sh {{out}}\" '{}' -o '{}'",
                        scene, none.string()),
            dir);
    CHECK(bad.exit_code == 1);
    CHECK_THAT(bad.err, Catch::Contains("exited with status 3"));
    CHECK_FALSE(fs::exists(none));
}
