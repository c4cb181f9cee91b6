// Hostile scene and OBJ/MTL input (issue 14): every case is refused, or read,
// within seconds and bounded memory, and a limit reached is an Error of kind
// limit whose message names the limit and the flag that raises it. Each case
// runs in a forked child so that its peak memory (VmHWM) is its own.
#include <catch2/catch.hpp>

#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>
#include <string>

#include "scene/error.h"
#include "scene/loader.h"
#include "scene/obj_import.h"

namespace {

namespace fs = std::filesystem;
using namespace shadecheck;
using namespace shadecheck::scene;
using Catch::Contains;

const fs::path meshes = fs::path(SHADECHECK_TEST_DATA) / "meshes";

/// What a case did in its child process.
struct Outcome {
    std::string result;  ///< "ok", "input: MESSAGE", "io: ...", "limit: ...", "other: ..."
    double seconds = 0;  ///< CPU time (user + system) of the child: robust on a loaded machine
    long peak_kib = 0;   ///< VmHWM of the child
};

long peak_kib() {
    std::ifstream status("/proc/self/status");
    for (std::string line; std::getline(status, line);)
        if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
    return -1;
}

const char* kind_name(ErrorKind k) {
    switch (k) {
        case ErrorKind::input:
            return "input";
        case ErrorKind::io:
            return "io";
        case ErrorKind::limit:
            return "limit";
        case ErrorKind::mismatch:
            return "mismatch";
        case ErrorKind::renderer:
            return "renderer";
    }
    return "?";
}

/// Runs `work` in a child; its outcome, time and peak memory come back through a file.
Outcome in_child(const std::function<void()>& work) {
    char name[] = "/tmp/shadecheck-limits-XXXXXX";
    const int fd = ::mkstemp(name);
    REQUIRE(fd >= 0);
    ::close(fd);
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
        std::string result = "ok";
        try {
            work();
        } catch (const Error& e) {
            result = std::string(kind_name(e.kind())) + ": " + e.what();
        } catch (const std::exception& e) {
            result = std::string("other: ") + e.what();
        }
        rusage usage{};
        ::getrusage(RUSAGE_SELF, &usage);
        const double seconds = double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                               1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
        std::ofstream out(name);
        out << seconds << ' ' << peak_kib() << '\n' << result;
        out.close();
        std::_Exit(0);
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    Outcome o;
    std::ifstream in(name);
    in >> o.seconds >> o.peak_kib;
    in.get();
    std::getline(in, o.result, '\0');
    fs::remove(name);
    REQUIRE(WIFEXITED(status));
    INFO("result: " << o.result);
    REQUIRE(!o.result.empty());
    return o;
}

/// The bound every hostile case must stay within: CPU seconds and peak memory.
void require_bounded(const Outcome& o, double seconds = 5, long kib = 400 * 1024) {
    INFO("result: " << o.result.substr(0, 300));
    INFO("time " << o.seconds << " s, peak " << o.peak_kib / 1024 << " MiB");
    CHECK(o.seconds < seconds);
    CHECK(o.peak_kib < kib);
}

std::string scene_with(const std::string& body) {
    return R"({"format": "shadecheck-scene/1", "name": "t")" + (body.empty() ? "" : ", " + body) +
           "}";
}

const std::string one_sphere =
    R"("materials": {"m": {}}, "objects": [{"shape": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"}])";

void parse(const std::string& text, const Limits& limits = {}) {
    parse_scene(text, "hostile.json", meshes, limits);
}

/// A scratch folder removed at the end of the test.
struct Scratch {
    fs::path dir;
    Scratch() {
        char name[] = "/tmp/shadecheck-limits-dir-XXXXXX";
        REQUIRE(::mkdtemp(name) != nullptr);
        dir = name;
    }
    ~Scratch() {
        std::error_code ec;
        fs::remove_all(dir, ec);
    }
    fs::path write(const std::string& name, const std::string& text) const {
        std::ofstream(dir / name, std::ios::binary) << text;
        return dir / name;
    }
};

}  // namespace

// ---- the JSON reader ---------------------------------------------------------

TEST_CASE("limits: 100,000 nested arrays are refused at the depth limit, in linear time and memory",
          "[limits][json]") {
    const std::string text = std::string(100'000, '[') + std::string(100'000, ']');
    const Outcome o = in_child([&] { parse(text); });
    CHECK_THAT(o.result,
               Contains("input: hostile.json:1:257:") && Contains("nested at most 256 deep"));
    require_bounded(o, 2, 200 * 1024);
}

TEST_CASE(
    "limits: an object of 300,000 keys is read in linear time, and the first unknown key in "
    "file order is named",
    "[limits][json]") {
    std::string keys;
    for (int i = 0; i < 300'000; ++i) keys += (i ? ", \"k" : "\"k") + std::to_string(i) + "\": 0";
    const Outcome o = in_child([&] { parse(scene_with(R"("image": {)" + keys + "}")); });
    CHECK_THAT(o.result, Contains("input: hostile.json:1:57: image.k0: unknown key 'k0'"));
    require_bounded(o, 5);
}

TEST_CASE("limits: 100,000 materials load in linear time", "[limits][json]") {
    std::string materials;
    for (int i = 0; i < 100'000; ++i)
        materials += (i ? ", \"m" : "\"m") + std::to_string(i) + R"(": {"kd": 0.5})";
    const std::string text = scene_with(
        R"("materials": {)" + materials +
        R"(}, "objects": [{"shape": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m99999"}])");
    const Outcome o = in_child([&] { parse(text); });
    CHECK(o.result == "ok");
    require_bounded(o, 5);
}

TEST_CASE(
    "limits: more JSON values than max_json_values is a limit error naming the limit and "
    "--max-scene-values",
    "[limits][json]") {
    Limits limits;
    limits.max_json_values = 1000;
    std::string numbers;
    for (int i = 0; i < 2000; ++i) numbers += (i ? ", " : "") + std::to_string(i);
    const Outcome o =
        in_child([&] { parse(scene_with(R"("validates": [)" + numbers + "]"), limits); });
    CHECK_THAT(o.result, Contains("limit: hostile.json:1:") &&
                             Contains("at most 1000 JSON values") &&
                             Contains("--max-scene-values"));
    // The default is documented and large enough for every built-in scene.
    CHECK(Limits{}.max_json_values == 2'000'000);
}

TEST_CASE("limits: a duplicate key among 100,000 is found in linear time, with both positions",
          "[limits][json]") {
    std::string keys;
    for (int i = 0; i < 100'000; ++i) keys += "\"k" + std::to_string(i) + "\": 0, ";
    const Outcome o = in_child([&] { parse(scene_with(R"("image": {)" + keys + R"("k5": 1})")); });
    CHECK_THAT(o.result, Contains("image.k5: duplicate key 'k5' (first at line 1, column 102)"));
    require_bounded(o, 3);
}

// ---- limits that bound memory and time -----------------------------------------

TEST_CASE(
    "limits: a 600-byte scene asking for 19.98 M triangles is refused by the memory "
    "estimate before any mesh is built",
    "[limits][memory]") {
    const std::string text = scene_with(
        R"("materials": {"m": {}}, "objects": [{"shape": "teapot", "subdivisions": 558, "material": "m"}])");
    const Outcome o = in_child([&] { parse(text); });
    CHECK_THAT(o.result, Contains("limit: hostile.json:") && Contains("objects") &&
                             Contains("memory limit of 2147483648 bytes") &&
                             Contains("--max-memory") && Contains("19922832 triangles"));
    require_bounded(o, 2, 200 * 1024);
}

TEST_CASE(
    "limits: the memory budget is raised by Limits::max_memory_bytes and the triangle "
    "limit still applies",
    "[limits][memory]") {
    Limits limits;
    limits.max_memory_bytes = std::uintmax_t(1) << 40;
    const std::string text = scene_with(
        R"("materials": {"m": {}}, "objects": [{"shape": "tessellated_sphere", "center": [0, 0, 0], "radius": 1, "segments": 2147483647, "rings": 2147483647, "material": "m"}])");
    const Outcome o = in_child([&] { parse(text, limits); });
    CHECK_THAT(o.result, Contains("limit: hostile.json:") &&
                             Contains("at most 20000000 triangles") &&
                             Contains("--max-triangles") && Contains("9.22337e+18"));
    // Numbers in messages are short: no run of 16 or more digits.
    CHECK_FALSE(std::regex_search(o.result, std::regex("[0-9]{16}")));
    require_bounded(o, 2, 200 * 1024);
}

TEST_CASE("limits: a 63 MiB file of zeros is refused within a second", "[limits][memory]") {
    Scratch scratch;
    const fs::path file = scratch.write("zeros.json", std::string(63u << 20, '\0'));
    const Outcome o = in_child([&] { load_scene(file); });
    CHECK_THAT(o.result, Contains("input: ") && Contains("zeros.json:1:1: invalid JSON"));
    require_bounded(o, 1, 300 * 1024);
}

TEST_CASE("limits: a scene file over max_file_bytes is a limit error naming --max-file-bytes",
          "[limits][memory]") {
    Scratch scratch;
    const fs::path file = scratch.write("big.json", scene_with(one_sphere));
    Limits limits;
    limits.max_file_bytes = 100;
    const Outcome o = in_child([&] { load_scene(file, limits); });
    CHECK_THAT(o.result, Contains("limit: ") && Contains("big.json") &&
                             Contains("limit of 100 bytes") && Contains("--max-file-bytes"));
}

TEST_CASE("limits: a scene file that is a FIFO or a device is refused without blocking",
          "[limits][files]") {
    Scratch scratch;
    const fs::path fifo = scratch.dir / "scene.json";
    REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
    const Outcome a = in_child([&] { load_scene(fifo); });
    CHECK_THAT(a.result, Contains("io: ") && Contains("it is a FIFO, not a regular file"));
    require_bounded(a, 2);
    const Outcome b = in_child([&] { load_scene("/dev/zero"); });
    CHECK_THAT(b.result, Contains("io: /dev/zero") &&
                             Contains("it is a character device, not a regular file"));
}

TEST_CASE(
    "limits: 2000 lights at 1024x1024 exceed lights × pixels and are refused naming "
    "--max-light-pixels",
    "[limits][time]") {
    std::string lights;
    for (int i = 0; i < 2000; ++i)
        lights += std::string(i ? ", " : "") +
                  R"({"type": "directional", "direction": [0, 0, -1], "intensity": [0.001, 0, 0]})";
    const std::string text = scene_with(R"("image": {"width": 1024, "height": 1024}, "lights": [)" +
                                        lights + "], " + one_sphere);
    const Outcome o = in_child([&] { parse(text); });
    CHECK_THAT(o.result, Contains("limit: hostile.json:") && Contains("lights:") &&
                             Contains("at most 1000000000 lights × pixels") &&
                             Contains("--max-light-pixels") && Contains("2000 lights"));
    require_bounded(o, 2);
}

TEST_CASE(
    "limits: 100,000 lights at 32x32 load in linear time and 200,000 reach the value limit "
    "at once",
    "[limits][time]") {
    std::string lights;
    for (int i = 0; i < 100'000; ++i)
        lights +=
            std::string(i ? ", " : "") +
            R"({"type": "directional", "direction": [0, 0, -1], "intensity": [0.0001, 0, 0]})";
    const std::string text = scene_with(R"("image": {"width": 32, "height": 32}, "lights": [)" +
                                        lights + "], " + one_sphere);
    const Outcome o = in_child([&] { parse(text); });
    CHECK(o.result == "ok");
    require_bounded(o, 5);
    const std::string twice = scene_with(R"("image": {"width": 32, "height": 32}, "lights": [)" +
                                         lights + ", " + lights + "], " + one_sphere);
    const Outcome p = in_child([&] { parse(twice); });
    CHECK_THAT(p.result, Contains("limit: hostile.json:1:") && Contains("lights[199999]") &&
                             Contains("at most 2000000 JSON values") &&
                             Contains("--max-scene-values"));
    require_bounded(p, 5);
}

TEST_CASE("limits: check_render_limits counts shadow maps when a command asks for them",
          "[limits][memory]") {
    const Scene s = parse_scene(
        scene_with(
            R"("image": {"width": 64, "height": 64}, "lights": [{"type": "point", "position": [1, 1, 1], "intensity": [1, 1, 1]}], )" +
            one_sphere),
        "s.json", meshes);
    Limits limits;
    CHECK_NOTHROW(check_render_limits(s, ShadowMode::map, limits));
    limits.max_memory_bytes = 200u << 20;  // above the fixed part, below one shadow map more
    CHECK_NOTHROW(check_render_limits(s, ShadowMode::ray, limits));
    try {
        check_render_limits(s, ShadowMode::map, limits);
        FAIL("a shadow map over the budget was accepted");
    } catch (const Error& e) {
        CHECK(e.kind() == ErrorKind::limit);
        CHECK_THAT(e.what(), Contains("1 shadow maps") && Contains("--max-memory"));
    }
}

// ---- OBJ and MTL -------------------------------------------------------------------

TEST_CASE("limits: a mesh file at /dev/zero is refused as a character device", "[limits][obj]") {
    const Outcome o = in_child([&] {
        parse(scene_with(
            R"("materials": {"m": {}}, "objects": [{"shape": "mesh", "file": "/dev/zero", "material": "m"}])"));
    });
    CHECK_THAT(o.result, Contains("objects[0].file") &&
                             Contains("it is a character device, not a regular file"));
    CHECK_THAT(o.result, !Contains("no file at"));
}

TEST_CASE(
    "limits: mtllib naming /dev/zero, a FIFO or an MTL over the limit is refused without "
    "blocking or growing",
    "[limits][obj]") {
    Scratch scratch;
    const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n";
    REQUIRE(::mkfifo((scratch.dir / "fifo.mtl").c_str(), 0600) == 0);
    scratch.write("big.mtl", "newmtl a\n" + std::string(5000, '#') + "\n");
    const fs::path up = fs::relative("/dev/zero", scratch.dir);
    const fs::path zero = scratch.write("zero.obj", "mtllib " + up.string() + "\n" + tri);
    const fs::path fifo = scratch.write("fifo.obj", "mtllib fifo.mtl\n" + tri);
    const fs::path big = scratch.write("big.obj", "mtllib big.mtl\n" + tri);
    ObjOptions options;
    options.max_file_bytes = 1000;
    options.how_to_raise = "raise it with --max-file-bytes";

    const Outcome a = in_child([&] { load_obj(zero, options); });
    CHECK_THAT(a.result, Contains("io: ") && Contains("zero.obj: mtllib") &&
                             Contains("it is a character device, not a regular file"));
    require_bounded(a, 2);
    const Outcome b = in_child([&] { load_obj(fifo, options); });
    CHECK_THAT(b.result, Contains("io: ") && Contains("fifo.obj: mtllib fifo.mtl") &&
                             Contains("it is a FIFO, not a regular file"));
    require_bounded(b, 2);
    const Outcome c = in_child([&] { load_obj(big, options); });
    CHECK_THAT(c.result, Contains("limit: ") && Contains("big.obj: mtllib big.mtl") &&
                             Contains("limit of 1000 bytes") && Contains("--max-file-bytes"));
}

TEST_CASE("limits: an OBJ file that is a FIFO is refused without blocking", "[limits][obj]") {
    Scratch scratch;
    const fs::path fifo = scratch.dir / "mesh.obj";
    REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
    const Outcome o = in_child([&] { load_obj(fifo); });
    CHECK_THAT(o.result, Contains("io: ") && Contains("it is a FIFO, not a regular file"));
    require_bounded(o, 2);
}

TEST_CASE("limits: faces of 255, 256, 257 and 1000 corners are fan-triangulated whole",
          "[limits][obj]") {
    for (const int n : {255, 256, 257, 1000}) {
        // A regular n-gon of circumradius 1: its area is n/2 · sin(2π/n).
        std::string text;
        for (int k = 0; k < n; ++k)
            text += "v " + std::to_string(std::cos(2 * M_PI * k / n)) + " " +
                    std::to_string(std::sin(2 * M_PI * k / n)) + " 0\n";
        text += "f";
        for (int k = 1; k <= n; ++k) text += " " + std::to_string(k);
        text += "\nf 1 2 3\n";
        INFO(n << " corners");
        const ObjImport obj = parse_obj(text, "polygon.obj");
        REQUIRE(obj.mesh.triangle_count() == std::size_t(n - 2 + 1));
        double area = 0;
        for (std::size_t t = 0; t + 1 < obj.mesh.triangle_count(); ++t) {
            const auto& tri = obj.mesh.triangles[t];
            const Vec3 a = obj.mesh.positions[tri[0]], b = obj.mesh.positions[tri[1]],
                       c = obj.mesh.positions[tri[2]];
            area += 0.5 * (b - a).cross(c - a).z();
        }
        CHECK(area == Approx(n / 2.0 * std::sin(2 * M_PI / n)).epsilon(1e-5));
        const auto& last = obj.mesh.triangles.back();
        CHECK(obj.mesh.positions[last[2]].isApprox(obj.mesh.positions[2]));
    }
}

TEST_CASE("limits: a face index that does not fit in 32 bits is refused with file:line",
          "[limits][obj]") {
    const std::string vertices = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    for (const char* index :
         {"4294967297", "-4294967295", "18446744073709551617", "99999999999999999999999999"}) {
        INFO("index " << index);
        const Outcome o = in_child([&] {
            parse_obj(vertices + "# a comment\nf 1 2 " + std::string(index) + "\n", "wrap.obj");
        });
        CHECK_THAT(o.result, Contains("input: wrap.obj:5: index out of range") &&
                                 Contains("at most 2147483647 in magnitude"));
    }
    const Outcome n = in_child(
        [&] { parse_obj(vertices + "vn 0 0 1\nf 1//1 2//1 3//8589934593\n", "wrap.obj"); });
    CHECK_THAT(n.result, Contains("input: wrap.obj:5: index out of range"));
}

TEST_CASE(
    "limits: an OBJ asking for more triangles than the scene allows is refused before it "
    "is built",
    "[limits][obj]") {
    Scratch scratch;
    std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    for (int i = 0; i < 5000; ++i) text += "f 1 2 3\n";
    scratch.write("many.obj", text);
    Limits limits;
    limits.max_triangles = 1000;
    const Outcome o = in_child([&] {
        parse_scene(
            scene_with(
                R"("materials": {"m": {}}, "objects": [{"shape": "mesh", "file": "many.obj", "material": "m"}])"),
            "s.json", scratch.dir, limits);
    });
    CHECK_THAT(o.result, Contains("limit: s.json:") && Contains("objects[0].file") &&
                             Contains("at most 1000 triangles") && Contains("--max-triangles"));
}

TEST_CASE("limits: control bytes from a scene file are escaped in messages", "[limits][messages]") {
    const Outcome o = in_child([&] { parse(scene_with(R"("image": {"w\u0001\u001b[31m": 1})")); });
    CHECK_THAT(o.result, Contains("\\x01") && Contains("\\x1b"));
    CHECK(o.result.find('\x1b') == std::string::npos);
    CHECK(o.result.find('\x01') == std::string::npos);
}

TEST_CASE("limits: t statements are ignored with a warning, not copied into every group",
          "[limits][obj]") {
    std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    for (int i = 0; i < 2000; ++i)
        text += "t crease 8192/0/0\ng g" + std::to_string(i) + "\nf 1 2 3\n";
    const Outcome o = in_child([&] {
        const ObjImport obj = parse_obj(text, "tags.obj");
        if (obj.mesh.triangle_count() != 2000) throw std::runtime_error("wrong triangle count");
        if (obj.warnings.empty() ||
            obj.warnings[0].find("t (tag) statements ignored") == std::string::npos)
            throw std::runtime_error("no warning");
    });
    CHECK(o.result == "ok");
    require_bounded(o, 3, 200 * 1024);
}
