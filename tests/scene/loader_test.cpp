#include <catch2/catch.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "scene/error.h"
#include "scene/json_reader.h"
#include "scene/loader.h"
#include "scene/teapot.h"

namespace {

namespace fs = std::filesystem;
using namespace shadecheck;
using namespace shadecheck::scene;
using Catch::Contains;

const std::string head = R"("format": "shadecheck-scene/1", "name": "t")";

/// A scene with the mandatory header and `body` (more top-level members).
std::string scene_text(const std::string& body) {
    return "{" + head + (body.empty() ? "" : ",\n" + body) + "}";
}

Scene parse(const std::string& text, const Limits& limits = {}) {
    return parse_scene(text, "test.json", ".", limits);
}

ParseError parse_error(const std::string& text, const Limits& limits = {}) {
    try {
        parse(text, limits);
    } catch (const ParseError& e) {
        return e;
    }
    FAIL("the scene was accepted:\n" << text);
    throw;  // not reached
}

const std::string one_material = R"("materials": {"m": {"kd": 1}})";

std::string with_object(const std::string& object) {
    return scene_text(one_material + ",\n\"objects\": [" + object + "]");
}

void check_vec(const Vec3& v, double x, double y, double z) {
    CHECK(v.x() == Approx(x).margin(1e-12));
    CHECK(v.y() == Approx(y).margin(1e-12));
    CHECK(v.z() == Approx(z).margin(1e-12));
}

/// A folder under the system temp dir, removed at the end of the test.
struct TempDir {
    fs::path path;
    TempDir() {
        const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
        path = fs::temp_directory_path() / ("shadecheck_loader_test_" + std::to_string(stamp));
        fs::create_directories(path);
    }
    ~TempDir() { fs::remove_all(path); }
    fs::path write(const std::string& name, const std::string& text) const {
        std::ofstream(path / name, std::ios::binary) << text;
        return path / name;
    }
};

}  // namespace

TEST_CASE("loader: the docs/scene-format.md example loads with every value right") {
    const fs::path file = fs::path(SHADECHECK_TEST_DATA) / "scenes" / "phong_sphere.json";
    const Scene s = load_scene(file);
    CHECK(s.source == file);
    CHECK(s.name == "phong-sphere");
    CHECK(s.validates == std::vector<std::string>{"ambient", "diffuse", "specular.phong",
                                                  "attenuation.inverse_square", "shadows"});
    CHECK(s.image.width == 256);
    CHECK(s.image.height == 256);
    CHECK(s.camera.type == CameraType::perspective);
    check_vec(s.camera.position, 0, 0, 6);
    check_vec(s.camera.look_at, 0, 0, 0);
    check_vec(s.camera.up, 0, 1, 0);
    CHECK(s.camera.fov_y_deg == Approx(40));
    check_vec(s.ambient.matrix(), 0.2, 0.2, 0.2);
    check_vec(s.background.matrix(), 0, 0, 0);

    REQUIRE(s.lights.size() == 2);
    CHECK(s.lights[0].type == LightType::point);
    check_vec(s.lights[0].position, 4, 4, 6);
    check_vec(s.lights[0].intensity.matrix(), 40, 40, 40);
    CHECK(s.lights[0].attenuation.model == AttenuationModel::inverse_square);
    CHECK(s.lights[0].shadows);
    CHECK(s.lights[1].type == LightType::directional);
    check_vec(s.lights[1].direction, -1 / 1.5, -1 / 1.5, -0.5 / 1.5);  // stored normalized
    check_vec(s.lights[1].intensity.matrix(), 0.3, 0.3, 0.3);
    CHECK_FALSE(s.lights[1].shadows);

    REQUIRE(s.materials.size() == 2);  // in file order
    const Material& red = s.materials[0];
    CHECK(red.name == "red_plastic");
    CHECK(red.ka == Approx(0.3));
    CHECK(red.kd == Approx(0.7));
    CHECK(red.ks == Approx(0.3));
    CHECK(red.m == Approx(11));
    check_vec(red.Od.matrix(), 1, 0.1, 0.1);
    check_vec(red.Os.matrix(), 1, 1, 1);
    CHECK(red.highlight == Highlight::phong);
    const Material& floor = s.materials[1];
    CHECK(floor.name == "floor");
    CHECK(floor.ka == Approx(0.2));
    CHECK(floor.kd == Approx(0.8));
    CHECK(floor.ks == Approx(0).margin(1e-12));
    CHECK(floor.m == Approx(1));
    check_vec(floor.Od.matrix(), 0.8, 0.8, 0.8);
    CHECK(floor.highlight == Highlight::phong);  // the default

    REQUIRE(s.objects.size() == 2);
    const auto& sphere = std::get<Sphere>(s.objects[0].shape);
    check_vec(sphere.center, 0, 0, 0);
    CHECK(sphere.radius == Approx(1));
    CHECK(s.objects[0].material == 0);
    CHECK(s.objects[0].mesh.triangle_count() == 0);  // analytic, no mesh
    CHECK_FALSE(s.objects[0].shading);
    CHECK(s.objects[0].world_from_object.matrix().isApprox(Affine::Identity().matrix()));
    const auto& plane = std::get<Plane>(s.objects[1].shape);
    check_vec(plane.point, 0, -1, 0);
    check_vec(plane.normal, 0, 1, 0);
    CHECK(plane.size == Approx(20));
    CHECK(s.objects[1].material == 1);
    CHECK(s.objects[1].mesh.triangle_count() == 2);

    REQUIRE(s.depth_cue);
    CHECK(s.depth_cue->near == Approx(4));
    CHECK(s.depth_cue->far == Approx(12));
    CHECK(s.depth_cue->s_near == Approx(1));
    CHECK(s.depth_cue->s_far == Approx(0.2));
    check_vec(s.depth_cue->color.matrix(), 0, 0, 0);
    CHECK(s.render.method == Method::raster);
    CHECK(s.render.shading == Shading::phong);
    CHECK(s.render.shadows == ShadowMode::ray);
    CHECK(s.warnings.empty());
}

TEST_CASE("loader: a scene with only format and name takes the documented defaults") {
    const Scene s = parse(scene_text(""));
    CHECK(s.name == "t");
    CHECK(s.source.empty());
    CHECK(s.validates.empty());
    CHECK(s.image.width == 256);
    CHECK(s.image.height == 256);
    CHECK(s.camera.type == CameraType::perspective);
    check_vec(s.camera.position, 0, 0, 5);
    CHECK(s.camera.fov_y_deg == Approx(40));
    check_vec(s.ambient.matrix(), 0, 0, 0);
    check_vec(s.background.matrix(), 0, 0, 0);
    CHECK(s.lights.empty());
    CHECK(s.materials.empty());
    CHECK(s.objects.empty());
    CHECK_FALSE(s.depth_cue);
    CHECK(s.render.method == Method::raster);
    CHECK(s.render.shading == Shading::phong);
    CHECK(s.render.shadows == ShadowMode::ray);
}

TEST_CASE("loader: optional keys of lights, materials, objects and depth cue take their defaults") {
    const Scene s = parse(scene_text(R"(
        "camera": {"position": [0, 0, 4], "look_at": [0, 0, 0]},
        "lights": [{"type": "point", "position": [1, 2, 3], "intensity": [1, 1, 1]}],
        "materials": {"plain": {}},
        "objects": [{"shape": "tessellated_sphere", "center": [0, 0, 0], "radius": 1,
                     "material": "plain"},
                    {"shape": "teapot", "material": "plain"}],
        "depth_cue": {"near": 1, "far": 2})"));
    check_vec(s.camera.up, 0, 1, 0);
    CHECK(s.lights[0].shadows);
    CHECK(s.lights[0].attenuation.model == AttenuationModel::none);
    const Material& m = s.materials[0];
    CHECK((m.ka == 0 && m.kd == 0 && m.ks == 0));
    CHECK(m.m == Approx(1));
    check_vec(m.Od.matrix(), 1, 1, 1);
    check_vec(m.Os.matrix(), 1, 1, 1);
    CHECK(m.highlight == Highlight::phong);
    const auto& ts = std::get<TessellatedSphere>(s.objects[0].shape);
    CHECK(ts.segments == 16);
    CHECK(ts.rings == 8);
    CHECK(std::get<Teapot>(s.objects[1].shape).subdivisions == 4);
    CHECK(s.depth_cue->s_near == Approx(1));
    CHECK(s.depth_cue->s_far == Approx(0).margin(1e-12));
}

TEST_CASE("loader: an unknown key is rejected with the nearest key suggested") {
    const ParseError e = parse_error(
        with_object(R"({"shape": "sphere", "center": [0, 0, 0], "radiu": 1, "material": "m"})"));
    CHECK(e.where().json_path == "objects[0].radiu");
    CHECK(e.detail() == "unknown key 'radiu'; did you mean 'radius'?");
    CHECK(e.where().line == 3);
    CHECK(e.where().column == 54);  // at the key

    CHECK(parse_error(scene_text(R"("ambinet": [0, 0, 0])")).detail() ==
          "unknown key 'ambinet'; did you mean 'ambient'?");
}

TEST_CASE("loader: a key that belongs to another type says so") {
    CHECK(
        parse_error(with_object(R"({"shape": "plane", "point": [0, 0, 0], "normal": [0, 1, 0],
                                      "size": 2, "radius": 1, "material": "m"})"))
            .detail() ==
        R"(key 'radius' does not apply to shape "plane" (only to "sphere", "tessellated_sphere"))");
    const ParseError e = parse_error(scene_text(R"("lights": [{"type": "directional",
        "direction": [0, -1, 0], "intensity": [1, 1, 1], "attenuation": {"model": "none"}}])"));
    CHECK(e.where().json_path == "lights[0].attenuation");
    CHECK_THAT(e.detail(), Contains("does not apply to type \"directional\""));
}

TEST_CASE("loader: an error is located at the line and column of the offending value") {
    const std::string text = "{\n" + head + ",\n" + one_material +
                             ",\n  \"objects\": [\n    {\"shape\": \"sphere\", \"center\": [0, 0, "
                             "0],\n     \"radius\": -1, \"material\": \"m\"}]}";
    const ParseError e = parse_error(text);
    CHECK(e.where().file == "test.json");
    CHECK(e.where().json_path == "objects[0].radius");
    CHECK(e.where().line == 6);
    CHECK(e.where().column == 16);
    CHECK(e.detail() == "expected a number > 0, got -1");
    CHECK(std::string(e.what()) ==
          "test.json:6:16: objects[0].radius: expected a number > 0, got -1");
}

TEST_CASE("loader: a missing key is reported at the enclosing object") {
    const ParseError e = parse_error(with_object(R"({"shape": "sphere", "center": [0, 0, 0],
                                                     "material": "m"})"));
    CHECK(e.where().json_path == "objects[0].radius");
    CHECK(e.detail() == "missing required key 'radius'");
    CHECK(e.where().line == 3);
    CHECK(e.where().column == 13);  // the object's '{'
    CHECK(parse_error(R"({"name": "t"})").detail() == "missing required key 'format'");
}

TEST_CASE("loader: a syntax error is reported at its line and column") {
    const ParseError comma = parse_error("{\n  \"format\": \"shadecheck-scene/1\",\n}");
    CHECK(comma.where().line == 2);
    CHECK(comma.where().column == 33);
    CHECK_THAT(comma.detail(), Contains("trailing comma"));

    const ParseError missing_colon = parse_error("{\n" + head + ",\n \"image\" {}}");
    CHECK(missing_colon.where().line == 3);
    CHECK(missing_colon.where().column == 10);
    CHECK(missing_colon.where().json_path == "image");
    CHECK_THAT(missing_colon.detail(), Contains("invalid JSON"));

    const ParseError overflow = parse_error(scene_text(R"("ambient": [0, 1e999, 0])"));
    CHECK(overflow.where().json_path == "ambient[1]");
    CHECK(overflow.where().column == 16);
    CHECK(overflow.detail() == "expected a finite number, got 1e999");
}

TEST_CASE("loader: messages say what was expected and what was found") {
    const auto detail = [](const std::string& body) {
        return parse_error(scene_text(body)).detail();
    };
    CHECK(detail(R"("ambient": [0, "1", 0])") == R"(expected a number, got a string "1")");
    CHECK(detail(R"("ambient": [0, 1])") == "expected an array of 3 numbers, got an array of 2");
    CHECK(detail(R"("ambient": {"r": 1})") == "expected an array of 3 numbers, got an object");
    CHECK(detail(R"("image": {"width": 9000, "height": 10})") ==
          "expected an integer in [1, 8192], got 9000");
    CHECK(detail(R"("camera": {"type": "fisheye"})") ==
          R"(expected one of "perspective", "orthographic", got "fisheye")");
    CHECK(detail(R"("render": {"method": "rastr"})") ==
          R"(expected one of "raster", "raytrace", got "rastr"; did you mean "raster"?)");
    CHECK(detail(R"("lights": [{"type": "point", "position": [0, 0, 0], "intensity": [1, 1, 1],
                  "shadows": "yes"}])") == R"(expected true or false, got a string "yes")");
    CHECK(
        detail(R"("validates": ["ambient", "difuse"])") ==
        R"(expected a feature tag of docs/scene-format.md, got "difuse"; did you mean "diffuse"?)");
    CHECK(detail(R"("materials": {"m": {"kd": 1.5}})") == "expected a number in [0, 1], got 1.5");
    CHECK(parse_error(with_object(R"({"shape": "sphere", "center": [0, 0, 0], "radius": 1,
                                      "material": "n"})"))
              .detail() == R"(expected a key of materials, got "n"; did you mean "m"?)");
    CHECK(parse_error(with_object(R"({"shape": "tessellated_sphere", "center": [0, 0, 0],
                                      "radius": 1, "segments": 3.5, "material": "m"})"))
              .detail() == "expected an integer >= 3, got 3.5");
}

TEST_CASE("loader: line:column counts UTF-8 characters, not bytes") {
    const ParseError e =
        parse_error(scene_text("\"description\": \"\xC3\xA9t\xC3\xA9\", \"ambient\": -1"));
    CHECK(e.where().line == 2);
    CHECK(e.where().column == 34);
    // A byte-order mark is skipped and takes no column.
    const ParseError bom = parse_error("\xEF\xBB\xBF{\"format\": 1}");
    CHECK(bom.where().json_path == "format");
    CHECK(bom.where().column == 12);
}

TEST_CASE("loader: duplicate keys are rejected at the second one") {
    const ParseError e = parse_error(scene_text(R"("ambient": [0, 0, 0], "ambient": [1, 1, 1])"));
    CHECK(e.where().json_path == "ambient");
    CHECK(e.where().column == 23);
    CHECK(e.detail() == "duplicate key 'ambient' (first at line 2, column 1)");
}

TEST_CASE("loader: an integer may be written as an integral float") {
    const Scene s = parse(scene_text(R"("image": {"width": 64.0, "height": 3.2e1})"));
    CHECK(s.image.width == 64);
    CHECK(s.image.height == 32);
}

TEST_CASE("loader: an orthographic camera reads height and refuses fov_y_deg") {
    const Scene s = parse(scene_text(R"("camera": {"type": "orthographic", "position": [0, 0, 5],
                                     "look_at": [0, 0, 0], "height": 3})"));
    CHECK(s.camera.type == CameraType::orthographic);
    CHECK(s.camera.height == Approx(3));
    const ParseError e = parse_error(scene_text(R"("camera": {"type": "orthographic",
        "position": [0, 0, 5], "look_at": [0, 0, 0], "fov_y_deg": 30})"));
    CHECK(e.where().json_path == "camera.fov_y_deg");
}

TEST_CASE("loader: an up vector parallel to the view direction is refused, defaulted or not") {
    CHECK(parse_error(scene_text(R"("camera": {"position": [0, 5, 0], "look_at": [0, 0, 0],
                                             "up": [0, 2, 0]})"))
              .where()
              .json_path == "camera.up");
    const ParseError e =
        parse_error(scene_text(R"("camera": {"position": [0, 5, 0], "look_at": [0, 0, 0]})"));
    CHECK(e.where().json_path == "camera");
    CHECK_THAT(e.detail(), Contains("the default [0, 1, 0]"));
}

TEST_CASE("loader: quadratic attenuation reads c1, c2, c3, the missing ones 0") {
    const Scene s = parse(scene_text(R"("lights": [{"type": "point", "position": [0, 0, 0],
        "intensity": [1, 1, 1], "attenuation": {"model": "quadratic", "c1": 1, "c3": 0.5}}])"));
    const Attenuation& a = s.lights[0].attenuation;
    CHECK(a.model == AttenuationModel::quadratic);
    CHECK(a.c1 == Approx(1));
    CHECK(a.c2 == 0);
    CHECK(a.c3 == Approx(0.5));
    CHECK(parse_error(scene_text(R"("lights": [{"type": "point", "position": [0, 0, 0],
        "intensity": [1, 1, 1], "attenuation": {"model": "none", "c1": 1}}])"))
              .where()
              .json_path == "lights[0].attenuation.c1");
}

TEST_CASE("loader: a transform is scale, then rotations about X, Y, Z, then translation") {
    const Scene s = parse(with_object(R"({"shape": "sphere", "center": [0, 0, 0], "radius": 1,
        "material": "m", "shading": "flat",
        "transform": {"scale": 2, "rotate_deg": [0, 0, 90], "translate": [1, 0, 0]}},
        {"shape": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m",
         "transform": {"scale": [1, 2, 3], "rotate_deg": [90, 90, 0]}})"));
    CHECK(s.objects[0].shading == Shading::flat);
    // (1,0,0) → scale (2,0,0) → about Z (0,2,0) → translate (1,2,0)
    check_vec(s.objects[0].world_from_object * Vec3(1, 0, 0), 1, 2, 0);
    // (0,1,0) → scale (0,2,0) → about X (0,0,2) → about Y (2,0,0)
    const Vec3 p = s.objects[1].world_from_object * Vec3(0, 1, 0);
    check_vec(p, 2, 0, 0);
}

TEST_CASE("loader: built-in shapes get object-space meshes with the planned triangle counts") {
    const Scene s = parse(with_object(R"(
        {"shape": "box", "min": [-1, -2, -3], "max": [1, 2, 3], "material": "m"},
        {"shape": "tessellated_sphere", "center": [0, 0, 0], "radius": 1, "segments": 6,
         "rings": 4, "material": "m"},
        {"shape": "teapot", "subdivisions": 2, "material": "m"})"));
    CHECK(s.objects[0].mesh.triangle_count() == 12);
    CHECK(s.objects[1].mesh.triangle_count() == 2 * 6 * 3);  // one triangle per pole segment
    CHECK(s.objects[2].mesh.triangle_count() == teapot_triangle_count(2));
}

TEST_CASE("loader: the triangle limit refuses a scene before anything is tessellated") {
    Limits small;
    small.max_triangles = 100;
    const std::string teapot = R"({"shape": "teapot", "subdivisions": 2, "material": "m"})";
    const ParseError e = parse_error(with_object(teapot), small);
    CHECK(e.kind() == ErrorKind::limit);
    CHECK(e.where().json_path == "objects[0].subdivisions");
    CHECK_THAT(e.detail(), Contains("expected at most 100 triangles"));
    // Each object fits; the sum does not.
    const std::string sphere =
        R"({"shape": "tessellated_sphere", "center": [0, 0, 0], "radius": 1, "segments": 10,
            "rings": 3, "material": "m"})";
    CHECK(parse_error(with_object(sphere + "," + sphere + "," + sphere), small).where().json_path ==
          "objects[2]");
    // A request far beyond memory is refused without allocating.
    CHECK(parse_error(with_object(R"({"shape": "teapot", "subdivisions": 2000000000,
                                     "material": "m"})"))
              .where()
              .json_path == "objects[0].subdivisions");
}

TEST_CASE("loader: a mesh file is read relative to the scene, its MTL materials appended") {
    TempDir dir;
    fs::create_directories(dir.path / "models");
    dir.write("models/quad.mtl", "newmtl steel\nKd 0.5 0.5 0.5\nnewmtl paint\nKd 0.8 0.1 0.1\n");
    dir.write("models/quad.obj",
              "mtllib quad.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
              "usemtl steel\nf 1 2 3\nusemtl paint\nf 2 4 3\n");
    const fs::path file = dir.write("scene.json", with_object(R"(
        {"shape": "mesh", "file": "models/quad.obj", "material": "m"})"));
    const Scene s = load_scene(file);
    const auto& mesh_file = std::get<MeshFile>(s.objects[0].shape);
    CHECK(fs::equivalent(mesh_file.file, dir.path / "models" / "quad.obj"));
    const TriangleMesh& mesh = s.objects[0].mesh;
    REQUIRE(mesh.triangle_count() == 2);
    REQUIRE(mesh.material_ids.size() == 2);
    REQUIRE(s.materials.size() == 3);
    CHECK(s.materials[0].name == "m");
    std::set<std::string> names{s.materials[1].name, s.materials[2].name};
    CHECK(names == std::set<std::string>{"objects[0]/steel", "objects[0]/paint"});
    CHECK(s.materials.at(mesh.material_ids[0]).name == "objects[0]/steel");
    CHECK(s.materials.at(mesh.material_ids[1]).name == "objects[0]/paint");
}

TEST_CASE("loader: a scene file over the size limit is refused before it is read") {
    TempDir dir;
    const fs::path file = dir.write("big.json", scene_text(R"("ambient": [0, 0, 0])"));
    Limits small;
    small.max_file_bytes = 16;
    try {
        load_scene(file, small);
        FAIL("accepted");
    } catch (const Error& e) {
        CHECK(e.kind() == ErrorKind::limit);
        CHECK_THAT(std::string(e.what()), Contains(file.string()) &&
                                              Contains("more than the limit of 16 bytes") &&
                                              Contains("--max-file-bytes"));
    }
    // The same limit on text given directly.
    try {
        parse(scene_text(R"("ambient": [0, 0, 0])"), small);
        FAIL("accepted");
    } catch (const ParseError& e) {
        CHECK(e.kind() == ErrorKind::limit);
        CHECK_THAT(e.detail(), Contains("expected a file of at most 16 bytes"));
    }
}

TEST_CASE("loader: a missing scene file is an Error naming it") {
    const fs::path file = fs::path(SHADECHECK_TEST_DATA) / "no_such_scene.json";
    CHECK_THROWS_WITH(load_scene(file), Contains(file.string()));
    CHECK_THROWS_AS(load_scene(file), Error);
}

TEST_CASE("loader: a material name that is not an identifier is quoted in paths") {
    const ParseError e = parse_error(scene_text(R"("materials": {"red plastic": {"ks": 2}})"));
    CHECK(e.where().json_path == R"(materials["red plastic"].ks)");
}

TEST_CASE("json_reader: edit_distance counts insertions, deletions and substitutions") {
    CHECK(edit_distance("radius", "radius") == 0);
    CHECK(edit_distance("radiu", "radius") == 1);
    CHECK(edit_distance("raidus", "radius") == 2);
    CHECK(edit_distance("", "abc") == 3);
    CHECK(edit_distance("kitten", "sitting") == 3);
    CHECK(nearest("segmnets", {"center", "radius", "segments", "rings"}) == "segments");
}
