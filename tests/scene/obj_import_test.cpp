#include "scene/obj_import.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <string>

#include "mesh_checks.h"
#include "scene/error.h"

namespace {

using namespace shadecheck;
using namespace shadecheck::scene;
using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

const std::filesystem::path meshes = std::filesystem::path(SHADECHECK_TEST_DATA) / "meshes";

void require_color(const Color& actual, const Color& expected) {
    INFO("actual " << actual.transpose() << ", expected " << expected.transpose());
    REQUIRE((actual - expected).abs().maxCoeff() < 1e-6);
}

const Material& material_named(const ObjImport& obj, const std::string& name) {
    const auto it = std::find_if(obj.materials.begin(), obj.materials.end(),
                                 [&](const Material& m) { return m.name == name; });
    REQUIRE(it != obj.materials.end());
    return *it;
}

bool any_warning_contains(const ObjImport& obj, const std::string& text) {
    return std::any_of(obj.warnings.begin(), obj.warnings.end(),
                       [&](const std::string& w) { return w.find(text) != std::string::npos; });
}

/// The message of the Error load_obj throws, or "" if it throws none.
std::string load_error(const std::filesystem::path& file) {
    try {
        load_obj(file);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST_CASE("obj: a cube of six quads gives 12 outward triangles on 8 vertices, no normals",
          "[obj]") {
    const ObjImport obj = load_obj(meshes / "cube.obj");
    REQUIRE(obj.mesh.triangle_count() == 12);
    REQUIRE(obj.mesh.positions.size() == 8);
    REQUIRE_FALSE(obj.mesh.has_vertex_normals());
    REQUIRE_THAT(test::signed_volume(obj.mesh), WithinRel(8.0, 1e-12));
    const test::EdgeCensus census = test::edge_census(obj.mesh, test::identity_ids(obj.mesh));
    CHECK(census.boundary == 0);
    CHECK(census.inconsistent == 0);
    INFO("first warning: " << (obj.warnings.empty() ? "" : obj.warnings.front()));
    CHECK(obj.warnings.empty());
}

TEST_CASE("obj: cube materials map Kd to kd·Od, Ks to ks·Os, Ka to ka, Ns to m", "[obj][mtl]") {
    const ObjImport obj = load_obj(meshes / "cube.obj");
    REQUIRE(obj.materials.size() == 2);  // "unused" is defined but no face uses it
    const Material& red = material_named(obj, "red");
    CHECK_THAT(red.kd, WithinAbs(0.8, 1e-6));
    require_color(red.Od, Color(1, 0.125, 0.125));
    CHECK_THAT(red.ka, WithinAbs(0.4, 1e-6));  // Ia·ka·Od = Ia·Ka exactly
    CHECK_THAT(red.ks, WithinAbs(0.5, 1e-6));
    require_color(red.Os, Color(1, 1, 1));
    CHECK_THAT(red.m, WithinAbs(32, 1e-6));
    CHECK(red.highlight == Highlight::phong);

    const Material& white = material_named(obj, "white");
    CHECK_THAT(white.kd, WithinAbs(0.9, 1e-6));
    require_color(white.Od, Color(1, 1, 1));
    CHECK_THAT(white.ka, WithinAbs(0.1, 1e-6));
    CHECK_THAT(white.ks, WithinAbs(0, 1e-12));
    require_color(white.Os, Color(1, 1, 1));  // Ks = 0: white by convention
    CHECK_THAT(white.m, WithinAbs(10, 1e-6));
}

TEST_CASE("obj: each triangle carries its face's material, polygons fanned", "[obj][mtl]") {
    const ObjImport obj = load_obj(meshes / "cube.obj");
    REQUIRE(obj.mesh.material_ids.size() == 12);
    const int red = obj.materials[0].name == "red" ? 0 : 1;
    for (std::size_t t = 0; t < 12; ++t) {
        INFO("triangle " << t);
        CHECK(obj.mesh.material_ids[t] == (t < 8 ? red : 1 - red));
    }
}

TEST_CASE("obj: faces before any usemtl get material −1, the object's own material", "[obj][mtl]") {
    const ObjImport obj = load_obj(meshes / "partial_materials.obj");
    REQUIRE(obj.materials.size() == 1);
    CHECK(obj.materials[0].name == "white");
    REQUIRE(obj.mesh.material_ids == std::vector<int>{-1, 0});
}

TEST_CASE("obj: a file without materials has empty material_ids", "[obj][mtl]") {
    const ObjImport obj = load_obj(meshes / "quad.obj");
    CHECK(obj.materials.empty());
    CHECK(obj.mesh.material_ids.empty());
}

TEST_CASE("obj: a missing MTL file warns and leaves the object's material", "[obj][mtl]") {
    const ObjImport obj = load_obj(meshes / "missing_mtl.obj");
    CHECK(obj.materials.empty());
    CHECK(obj.mesh.material_ids.empty());
    CHECK(any_warning_contains(obj, "not_there.mtl"));
}

TEST_CASE("obj: a quad fans into two triangles covering its area", "[obj]") {
    const ObjImport obj = load_obj(meshes / "quad.obj");
    REQUIRE(obj.mesh.triangle_count() == 2);
    CHECK_THAT(test::surface_area(obj.mesh), WithinRel(1.0, 1e-12));
    for (std::size_t t = 0; t < 2; ++t) CHECK(test::area_vector(obj.mesh, t).z() > 0);
}

TEST_CASE("obj: a pentagon with relative indices fans into three triangles", "[obj]") {
    const ObjImport obj = load_obj(meshes / "pentagon.obj");
    REQUIRE(obj.mesh.triangle_count() == 3);
    const double area = 2.5 * std::sin(2 * 3.14159265358979 / 5);  // regular, circumradius 1
    CHECK_THAT(test::surface_area(obj.mesh), WithinRel(area, 1e-5));
    for (const auto& tri : obj.mesh.triangles) CHECK(tri[0] == obj.mesh.triangles[0][0]);
}

TEST_CASE("obj: normals are kept, normalised, when every face vertex has one", "[obj]") {
    const ObjImport obj = load_obj(meshes / "triangle_normals.obj");
    REQUIRE(obj.mesh.has_vertex_normals());
    REQUIRE(obj.mesh.normals.size() == obj.mesh.positions.size());
    for (std::size_t i = 0; i < obj.mesh.positions.size(); ++i) {
        const Vec3& p = obj.mesh.positions[i];
        const Vec3 expected = p.x() > 0.5 ? Vec3(0.6, 0, 0.8) : Vec3(0, 0, 1);
        INFO("vertex " << p.transpose() << ", normal " << obj.mesh.normals[i].transpose());
        CHECK((obj.mesh.normals[i] - expected).norm() < 1e-6);
    }
}

TEST_CASE("obj: one vertex per distinct (position, normal) pair", "[obj]") {
    const ObjImport obj = load_obj(meshes / "hinge.obj");
    REQUIRE(obj.mesh.has_vertex_normals());
    CHECK(obj.mesh.positions.size() == 6);  // the two shared positions appear twice
    REQUIRE(obj.mesh.triangle_count() == 2);
    for (std::size_t t = 0; t < 2; ++t) {
        const Vec3 face = test::area_vector(obj.mesh, t).normalized();
        for (const auto i : obj.mesh.triangles[t]) CHECK(obj.mesh.normals[i].dot(face) > 0.999);
    }
}

TEST_CASE("obj: normals are dropped, with a warning, when some face vertex has none", "[obj]") {
    const ObjImport obj = load_obj(meshes / "mixed_normals.obj");
    CHECK_FALSE(obj.mesh.has_vertex_normals());
    CHECK(obj.mesh.triangle_count() == 2);
    CHECK(obj.mesh.positions.size() == 4);
    CHECK(any_warning_contains(obj, "normals dropped"));
}

TEST_CASE("obj: MTL values outside the model are clamped or replaced, with warnings",
          "[obj][mtl]") {
    const ObjImport obj = load_obj(meshes / "odd_materials.obj");
    REQUIRE(obj.materials.size() == 4);

    const Material& bright = material_named(obj, "bright");  // Kd (2, 1, 0.5)
    CHECK_THAT(bright.kd, WithinAbs(1, 1e-12));
    require_color(bright.Od, Color(1, 0.5, 0.25));
    require_color(bright.Os, Color(1, 0, 1));  // negative Ks component set to 0
    CHECK(any_warning_contains(obj, "material 'bright': Kd"));
    CHECK(any_warning_contains(obj, "material 'bright': Ks"));

    const Material& tinted = material_named(obj, "tinted_ambient");  // Ka (0.2, 0.2, 0.6)
    CHECK_THAT(tinted.ka, WithinAbs(0.6, 1e-6));                     // max Ka / max Od
    CHECK_THAT(tinted.m, WithinAbs(1, 1e-12));
    CHECK(any_warning_contains(obj, "material 'tinted_ambient': Ka"));
    CHECK(any_warning_contains(obj, "material 'tinted_ambient': Ns"));

    const Material& flat = material_named(obj, "flat_shiny");
    CHECK_THAT(flat.ks, WithinAbs(0, 1e-12));
    CHECK(any_warning_contains(obj, "material 'flat_shiny': illum 1"));

    const Material& glass = material_named(obj, "glass");
    CHECK_THAT(glass.ks, WithinAbs(0.9, 1e-6));
    CHECK_THAT(glass.m, WithinAbs(200, 1e-6));
    for (const char* ignored : {"material 'glass': d 0.5", "material 'glass': illum 7",
                                "material 'glass': Ke", "material 'glass': map_Kd"}) {
        INFO(ignored);
        CHECK(any_warning_contains(obj, ignored));
    }
    for (const Material& m : obj.materials) {
        INFO(m.name);
        CHECK((m.ka >= 0 && m.ka <= 1 && m.kd >= 0 && m.kd <= 1 && m.ks >= 0 && m.ks <= 1));
        CHECK(((m.Od >= 0).all() && (m.Od <= 1).all() && (m.Os >= 0).all() && (m.Os <= 1).all()));
        CHECK(m.m > 0);
    }
}

TEST_CASE("obj: warnings name the OBJ file", "[obj][mtl]") {
    const ObjImport obj = load_obj(meshes / "odd_materials.obj");
    REQUIRE_FALSE(obj.warnings.empty());
    for (const std::string& w : obj.warnings) CHECK_THAT(w, Contains("odd_materials.obj"));
}

TEST_CASE("obj: a missing file throws Error naming the file", "[obj][errors]") {
    const std::string message = load_error(meshes / "does_not_exist.obj");
    CHECK_THAT(message, Contains("does_not_exist.obj") && Contains("no such file"));
}

TEST_CASE("obj: a syntax error throws Error naming the file and line", "[obj][errors]") {
    const std::string message = load_error(meshes / "broken.obj");
    CHECK_THAT(message, Contains("broken.obj:4"));
}

TEST_CASE("obj: a vertex index out of range throws Error naming the file and line",
          "[obj][errors]") {
    const std::string message = load_error(meshes / "out_of_range.obj");
    CHECK_THAT(message, Contains("out_of_range.obj:6") && Contains("vertex index out of range") &&
                            Contains("expected 1 to 3") && Contains("found 9"));
}

TEST_CASE("obj: a normal index out of range throws Error naming the file and line",
          "[obj][errors]") {
    const std::string message = load_error(meshes / "bad_normal_index.obj");
    CHECK_THAT(message,
               Contains("bad_normal_index.obj:6") && Contains("normal index out of range"));
}

TEST_CASE("obj: a file without faces throws Error naming the file", "[obj][errors]") {
    const std::string message = load_error(meshes / "no_faces.obj");
    CHECK_THAT(message, Contains("no_faces.obj") && Contains("no faces"));
}

TEST_CASE("obj: a relative index reaching before the first vertex throws Error with the line",
          "[obj][errors]") {
    const std::string message = load_error(meshes / "negative_index.obj");
    CHECK_THAT(message, Contains("negative_index.obj:5") && Contains("`f -1 -2 -9`") &&
                            Contains("before the first"));
}
