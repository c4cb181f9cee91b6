// The POV-Ray exporter's text and fidelity tables, without running POV-Ray
// (tests/reference/ renders them).
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <regex>

#include "exporters/povray/exporter.h"
#include "exporters/povray/fade.h"
#include "exporters/povray/mesh_shading.h"
#include "renderer/illumination.h"
#include "scene/loader.h"
#include "scene/mesh.h"

using namespace shadecheck;
using namespace shadecheck::exporters;
namespace pov = shadecheck::exporters::povray;
namespace fs = std::filesystem;

namespace {

scene::Scene builtin(const std::string& name) {
    return scene::load_scene(fs::path(SHADECHECK_SCENES) / (name + ".json"));
}

scene::Scene test_scene(const std::string& name) {
    return scene::load_scene(fs::path(SHADECHECK_TEST_DATA) / "povray" / (name + ".json"));
}

/// The SDL with every `//` comment removed: what POV-Ray actually parses.
std::string code_of(const std::string& pov) {
    std::string out;
    std::size_t pos = 0;
    while (pos < pov.size()) {
        const std::size_t end = std::min(pov.find('\n', pos), pov.size());
        const std::string line = pov.substr(pos, end - pos);
        out += line.substr(0, line.find("//")) + "\n";
        pos = end + 1;
    }
    return out;
}

const FidelityEntry* find_entry(const FidelityTable& t, const std::string& feature) {
    for (const FidelityEntry& e : t.entries)
        if (e.feature == feature) return &e;
    return nullptr;
}

}  // namespace

TEST_CASE("povray export: #version 3.7 comes first, then linear settings") {
    const pov::Export e = pov::export_scene(builtin("phong-m3"));
    CHECK_THAT(e.pov, Catch::StartsWith("#version 3.7;\n"));
    CHECK_THAT(e.pov, Catch::Contains("assumed_gamma 1.0"));
    CHECK_THAT(e.ini, Catch::Contains("File_Gamma=1.0"));
    CHECK_THAT(e.ini, Catch::Contains("Antialias=Off"));
    CHECK_THAT(e.ini, Catch::Contains("Input_File_Name=phong-m3.pov"));
    CHECK(e.passes.size() == 1);
}

TEST_CASE("povray export: right -x*W/H and the horizontal angle from fov_y and the aspect") {
    scene::Scene s = builtin("classroom");  // 320x240, fov_y 50
    const pov::Export e = pov::export_scene(s);
    CHECK_THAT(e.pov, Catch::Contains("right -x*1.3333333333333333"));
    std::smatch m;
    REQUIRE(std::regex_search(e.pov, m, std::regex(R"(\n  angle ([0-9.e+-]+))")));
    const double expect =
        2 * std::atan(std::tan(25 * std::numbers::pi / 180) * 4.0 / 3.0) * 180 / std::numbers::pi;
    CHECK(std::stod(m[1]) == Approx(expect).epsilon(1e-15));
}

TEST_CASE("povray export: orthographic cameras give the seen height and width, no angle") {
    const pov::Export e = pov::export_scene(builtin("blinn-at-infinity"));  // height 2.6
    CHECK_THAT(e.pov, Catch::Contains("orthographic"));
    CHECK_THAT(e.pov, Catch::Contains("up y*2.6"));
    CHECK_THAT(e.pov, Catch::Contains("right -x*2.6"));
    CHECK_THAT(e.pov, !Catch::Contains("angle"));
    CHECK_THAT(e.pov, Catch::Contains("parallel"));
}

TEST_CASE("povray export: every built-in scene gets the verdict its features deserve") {
    const std::map<std::string, Fidelity> expected = {
        {"attenuation-quadratic", Fidelity::approximate},        // c2 and c3 both non-zero
        {"attenuation-quadratic-clamp", Fidelity::approximate},  // POV-Ray has no min(., 1)
        {"specular-coloured", Fidelity::approximate},  // highlights take the light's colour
        {"teapot-flat", Fidelity::approximate},        // per face against per pixel
        {"tessellated-sphere-flat", Fidelity::approximate},
        {"classroom", Fidelity::unsupported},  // a Gouraud sphere
        {"teapot-gouraud", Fidelity::unsupported},
        {"tessellated-sphere-gouraud", Fidelity::unsupported}};
    int scenes = 0;
    for (const auto& f : fs::directory_iterator(SHADECHECK_SCENES)) {
        if (f.path().extension() != ".json") continue;
        const scene::Scene s = scene::load_scene(f.path());
        const pov::Export e = pov::export_scene(s);
        INFO(s.name << "\n" << to_json(e.fidelity, s.name));
        const auto it = expected.find(s.name);
        CHECK(e.fidelity.overall() == (it == expected.end() ? Fidelity::exact : it->second));
        for (const FidelityEntry& row : e.fidelity.entries)
            if (row.status == Fidelity::approximate) CHECK(row.bound);
        ++scenes;
    }
    CHECK(scenes >= 20);
}

TEST_CASE("povray export: Gouraud is unsupported and exported as Phong, flat has no normals") {
    const pov::Export g = pov::export_scene(builtin("tessellated-sphere-gouraud"));
    const FidelityEntry* row = find_entry(g.fidelity, "shading.gouraud");
    REQUIRE(row);
    CHECK(row->status == Fidelity::unsupported);
    CHECK_THAT(row->why, Catch::Contains("Phong"));
    CHECK_THAT(g.pov, Catch::Contains("normal_vectors"));
    CHECK_THAT(pov::export_scene(builtin("tessellated-sphere-phong")).pov,
               Catch::Contains("normal_vectors"));
    CHECK_THAT(pov::export_scene(builtin("tessellated-sphere-flat")).pov,
               !Catch::Contains("normal_vectors"));
}

TEST_CASE("povray export: a coloured Os is approximate, with ks*(max-min)/2*sum f_att*Ip") {
    scene::Scene s = builtin("phong-m3");  // one light, Ip = 1, no attenuation, ks = 0.4
    s.materials[0].Os = Color(1.0, 0.5, 0.2);
    const pov::Export e = pov::export_scene(s);
    const FidelityEntry* row = find_entry(e.fidelity, "specular_color");
    REQUIRE(row);
    CHECK(row->status == Fidelity::approximate);
    REQUIRE(row->bound);
    CHECK(row->bound->value == Approx(0.4 * 0.4));
    CHECK_THAT(e.pov, Catch::Contains("phong 0.24"));  // ks x the midpoint 0.6
}

TEST_CASE("povray export: mixed shadowed and unshadowed lights take two summed passes") {
    scene::Scene s = builtin("shadow-overlapping-lights");
    s.lights[1].shadows = false;
    const pov::Export e = pov::export_scene(s);
    REQUIRE(e.passes.size() == 2);
    CHECK_THAT(e.pov, Catch::Contains("#if (SC_Pass = 1) no_shadow #end"));
    CHECK_THAT(e.pov, Catch::Contains("#declare SC_Ambient = rgb 0;"));
    CHECK_THAT(e.ini, Catch::Contains("[pass1]"));
    CHECK_THAT(e.ini, Catch::Contains("Declare=SC_Pass=1"));
    CHECK(find_entry(e.fidelity, "shadows.per_light"));
}

TEST_CASE("povray export: shadows none makes every object no_shadow, in one pass") {
    const scene::Scene s = builtin("shadow-sphere-on-plane");
    pov::ExportOptions o;
    o.shadows = scene::ShadowMode::none;
    const pov::Export e = pov::export_scene(s, o);
    CHECK(e.passes.size() == 1);
    const std::string code = code_of(e.pov);
    std::size_t objects = 0, no_shadow = 0;
    for (std::size_t p = code.find("texture { SC_Material_"); p != std::string::npos;
         p = code.find("texture { SC_Material_", p + 1))
        ++objects;
    for (std::size_t p = code.find("no_shadow"); p != std::string::npos;
         p = code.find("no_shadow", p + 1))
        ++no_shadow;
    CHECK(objects == 2);
    CHECK(no_shadow == 2);
    CHECK_THAT(pov::export_scene(s).pov, !Catch::Contains("no_shadow"));
}

TEST_CASE("povray export: hostile names, keys and OBJ groups stay inert comments") {
    const pov::Export hostile = pov::export_scene(test_scene("hostile"));
    const pov::Export clean = pov::export_scene(test_scene("clean"));
    // We write no SDL strings at all, so no quote can open one.
    CHECK(hostile.pov.find('"') == std::string::npos);
    for (const char* bad : {"fopen", "#include", "#while", "passwd", "SC_Exposure = 100", "#write"})
        CHECK(code_of(hostile.pov).find(bad) == std::string::npos);
    for (const std::string& line : {hostile.pov}) CHECK(line.find('\r') == std::string::npos);
    // What POV-Ray parses is the same for both: the strings reached comments only.
    CHECK(code_of(hostile.pov) == code_of(clean.pov));
    CHECK_THAT(hostile.pov, Catch::Contains("_declare SC_Exposure = 100_"));  // legible, inert
}

TEST_CASE("povray export: the fidelity table round-trips through its JSON") {
    const pov::Export e = pov::export_scene(builtin("attenuation-quadratic"));
    const FidelityTable t = fidelity_from_json(to_json(e.fidelity, "x"), "x.json");
    REQUIRE(t.entries.size() == e.fidelity.entries.size());
    for (std::size_t k = 0; k < t.entries.size(); ++k) {
        CHECK(t.entries[k].feature == e.fidelity.entries[k].feature);
        CHECK(t.entries[k].status == e.fidelity.entries[k].status);
        CHECK(t.entries[k].bound.has_value() == e.fidelity.entries[k].bound.has_value());
    }
    CHECK(t.overall() == Fidelity::approximate);
}

TEST_CASE("povray export: the files are NAME.pov, NAME.ini and NAME.fidelity.json") {
    const fs::path dir = fs::temp_directory_path() / "shadecheck-exporter-test" / "nested";
    fs::remove_all(dir.parent_path());
    const pov::Export e = pov::export_scene(builtin("depth-cue"));
    const pov::ExportFiles files = pov::write_export(e, dir);
    CHECK(files.pov == dir / "depth-cue.pov");
    std::size_t count = 0;
    for (const auto& f : fs::directory_iterator(dir)) {
        CHECK(fs::file_size(f.path()) > 0);
        ++count;
    }
    CHECK(count == 3);  // no temporaries left behind
    fs::remove_all(dir.parent_path());
}

namespace {

/// The seed's equation at one point, unshadowed, without ambient (what flat
/// shading changes across a face): Σ f_att·Ip·[kd·Od·max(N·L,0) + ks·Os·spec].
Color direct(const scene::Scene& s, const scene::Material& m, const Vec3& P, const Vec3& N) {
    const scene::Camera& cam = s.camera;
    const Vec3 V = cam.type == scene::CameraType::orthographic
                       ? Vec3((cam.position - cam.look_at).normalized())
                       : Vec3((cam.position - P).normalized());
    Color I = Color::Zero();
    for (const scene::Light& l : s.lights) {
        Vec3 L = -l.direction.normalized();
        double f = 1;
        if (l.type == scene::LightType::point) {
            L = (l.position - P).normalized();
            f = renderer::attenuation_factor(l.attenuation, (l.position - P).norm());
        }
        const double nl = N.dot(L);
        if (nl <= 0) continue;
        const double c = m.highlight == scene::Highlight::phong ? (2 * nl * N - L).dot(V)
                                                                : N.dot((L + V).normalized());
        I += f * l.intensity * (m.kd * m.Od * nl + m.ks * m.Os * std::pow(std::max(c, 0.0), m.m));
    }
    return I;
}

}  // namespace

TEST_CASE(
    "povray export: the flat-shading bound holds between every face's centroid and points "
    "spread over it, and is reached within 3x on the built-in flat meshes") {
    for (const char* name : {"teapot-flat", "tessellated-sphere-flat"}) {
        const scene::Scene s = builtin(name);
        const scene::Object& o = s.objects[0];
        const scene::TriangleMesh world = scene::transformed(o.mesh, o.world_from_object);
        const double bound = pov::flat_shading_bound(s, 0, world);
        const scene::Material& mat = s.materials[std::size_t(o.material)];
        const Vec3 eye = s.camera.position;
        double worst = 0;
        for (const auto& t : world.triangles) {
            const Vec3 &a = world.positions[t[0]], &b = world.positions[t[1]],
                       &c = world.positions[t[2]];
            Vec3 N = (b - a).cross(c - a).normalized();
            const Vec3 centre = (a + b + c) / 3.0;
            if (N.dot(eye - centre) < 0) N = -N;
            if (N.dot(eye - centre) <= 0) continue;  // edge-on
            const Color at_centre = direct(s, mat, centre, N);
            for (int u = 0; u <= 6; ++u)
                for (int v = 0; u + v <= 6; ++v) {
                    const Vec3 P = a + (b - a) * (u / 6.0) + (c - a) * (v / 6.0);
                    worst = std::max(worst, (direct(s, mat, P, N) - at_centre).abs().maxCoeff());
                }
        }
        INFO(name << ": sampled worst " << worst << ", bound " << bound);
        CHECK(worst <= bound);
        CHECK(bound <= 3 * worst);
    }
}
