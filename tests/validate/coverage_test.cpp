// Coverage of the model: the features a scene exercises, what each comparison
// checked, and the table over a run. The built-in suite must exercise every
// feature of the vocabulary.
#include "validate/coverage.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "exporters/blender/exporter.h"
#include "exporters/povray/exporter.h"
#include "scene/loader.h"
#include "tests/support/scenes.h"

namespace fs = std::filesystem;
using shadecheck::validate::Json;
namespace validate = shadecheck::validate;
namespace scene = shadecheck::scene;

namespace {

bool has(const std::vector<std::string>& v, const std::string& s) {
    return std::find(v.begin(), v.end(), s) != v.end();
}

/// A scene from its lights, objects and extra top-level keys: a 128x96
/// perspective camera at (0, 3, 6) looking at the origin, one grey material.
scene::Scene make_scene(const std::string& lights, const std::string& objects,
                        const std::string& extra = "",
                        const std::string& camera =
                            R"({"position": [0, 3, 6], "look_at": [0, 0, 0], "fov_y_deg": 50})") {
    const std::string text = R"({"format": "shadecheck-scene/1", "name": "t",
      "image": {"width": 128, "height": 96},
      "camera": )" + camera + R"(,
      "ambient": [0.1, 0.1, 0.1],
      "materials": {"grey": {"ka": 0.3, "kd": 0.7, "ks": 0, "diffuse_color": [0.8, 0.8, 0.8]},
                    "shiny": {"ka": 0, "kd": 0.5, "ks": 0.5, "m": 8, "highlight": "blinn",
                              "specular_color": [1, 0.5, 0.5]}},
      "lights": [)" + lights +
                             R"(], "objects": [)" + objects + "]" + extra + "}";
    return scene::parse_scene(text, "coverage_test scene", fs::current_path());
}

const std::string kFloor =
    R"({"shape": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "size": 8, "material": "grey"})";

std::string point_light(const std::string& pos, const std::string& rest = "") {
    return R"({"type": "point", "position": )" + pos + R"(, "intensity": [1, 1, 1])" + rest + "}";
}

std::string quadratic(double c1, double c2, double c3) {
    return R"(, "shadows": false, "attenuation": {"model": "quadratic", "c1": )" +
           std::to_string(c1) + R"(, "c2": )" + std::to_string(c2) + R"(, "c3": )" +
           std::to_string(c3) + "}";
}

std::vector<fs::path> builtin_scenes() {
    return shadecheck::test::scene_files_in(SHADECHECK_SCENES);
}

}  // namespace

TEST_CASE("coverage: every feature of the model is exercised by some built-in scene") {
    std::map<std::string, std::vector<std::string>> by_feature;
    const std::vector<fs::path> files = builtin_scenes();
    REQUIRE(files.size() >= 20);
    for (const fs::path& f : files)
        for (const std::string& feature : validate::scene_features(scene::load_scene(f)))
            by_feature[feature].push_back(f.stem().string());
    for (const validate::FeatureInfo& v : validate::feature_vocabulary()) {
        INFO("feature " << v.name << " (" << v.meaning << ") is exercised by no scene in "
                        << SHADECHECK_SCENES);
        CHECK(by_feature.count(v.name) == 1);
    }
}

TEST_CASE(
    "coverage: the vocabulary's names are unique and each has fidelity tags or a native check") {
    std::set<std::string> names;
    for (const validate::FeatureInfo& v : validate::feature_vocabulary()) {
        INFO(v.name);
        CHECK(names.insert(v.name).second);
        const std::string n = v.name;
        if (n != "vsd.raster" && n != "shadows.map")
            CHECK_FALSE(validate::fidelity_tags_of(n).empty());
    }
}

TEST_CASE("coverage: the new scenes exercise what their names say") {
    const auto features = [](const char* name) {
        return validate::scene_features(scene::load_scene(fs::path(SHADECHECK_SCENES) / name));
    };
    CHECK(has(features("attenuation-quadratic-clamp.json"), "attenuation.quadratic_clamp_acting"));
    CHECK_FALSE(has(features("attenuation-quadratic.json"), "attenuation.quadratic_clamp_acting"));
    const auto beyond = features("shadow-occluder-beyond-light.json");
    CHECK(has(beyond, "shadows.occluder_beyond_point_light"));
    const auto cue = features("depth-cue-outside-range.json");
    CHECK(has(cue, "background"));
    CHECK(has(cue, "depth_cue.before_near"));
    CHECK(has(cue, "depth_cue.inside"));
    CHECK(has(cue, "depth_cue.beyond_far"));
}

TEST_CASE(
    "scene_features: a quadratic light with c1 < 1 close to a lit floor makes the clamp act") {
    const auto near = validate::scene_features(
        make_scene(point_light("[0, 0.5, 0]", quadratic(0.25, 0, 1)), kFloor));
    CHECK(has(near, "attenuation.quadratic"));
    CHECK(has(near, "attenuation.quadratic_clamp_acting"));
    CHECK(has(near, "light.point"));
    CHECK_FALSE(has(near, "attenuation.none"));
}

TEST_CASE(
    "scene_features: no clamp acts with c1 >= 1, or with every surface beyond where c1 + c2 d + c3 "
    "d^2 reaches 1") {
    const auto c1_one = validate::scene_features(
        make_scene(point_light("[0, 0.5, 0]", quadratic(1, 0.5, 0.25)), kFloor));
    CHECK(has(c1_one, "attenuation.quadratic"));
    CHECK_FALSE(has(c1_one, "attenuation.quadratic_clamp_acting"));
    // d* = sqrt(0.75) = 0.87: a light 2 above the floor never gets that close.
    const auto far = validate::scene_features(
        make_scene(point_light("[0, 2, 0]", quadratic(0.25, 0, 1)), kFloor));
    CHECK_FALSE(has(far, "attenuation.quadratic_clamp_acting"));
    // Close, but the floor is lit from below only: the seen side is not reached.
    const auto below = validate::scene_features(
        make_scene(point_light("[0, -0.5, 0]", quadratic(0.25, 0, 1)), kFloor));
    CHECK_FALSE(has(below, "attenuation.quadratic_clamp_acting"));
}

TEST_CASE(
    "scene_features: an occluder above a point light is beyond it, not a shadow, below it, a "
    "shadow") {
    const std::string ball_above =
        R"({"shape": "sphere", "center": [0, 3, 0], "radius": 0.8, "material": "grey"})";
    const auto beyond =
        validate::scene_features(make_scene(point_light("[0, 1.5, 0]"), kFloor + "," + ball_above));
    CHECK(has(beyond, "shadows.occluder_beyond_point_light"));
    CHECK_FALSE(has(beyond, "shadows"));
    const std::string ball_below =
        R"({"shape": "sphere", "center": [0, 1, 0], "radius": 0.5, "material": "grey"})";
    const auto below =
        validate::scene_features(make_scene(point_light("[0, 2.5, 0]"), kFloor + "," + ball_below));
    CHECK(has(below, "shadows"));
    CHECK(has(below, "shadows.map"));
    CHECK_FALSE(has(below, "shadows.occluder_beyond_point_light"));
    CHECK_FALSE(has(below, "shadows.multiple_lights"));
    // Shadows off in the render settings: neither.
    const auto off =
        validate::scene_features(make_scene(point_light("[0, 2.5, 0]"), kFloor + "," + ball_below,
                                            R"(, "render": {"shadows": "none"})"));
    CHECK_FALSE(has(off, "shadows"));
}

TEST_CASE(
    "scene_features: two shadow-casting lights each casting a shadow are shadows.multiple_lights, "
    "one without shadows makes them mixed") {
    const std::string ball =
        R"({"shape": "sphere", "center": [0, 1, 0], "radius": 0.5, "material": "grey"})";
    const auto two = validate::scene_features(make_scene(
        point_light("[1.5, 3, 0]") + "," + point_light("[-1.5, 3, 0]"), kFloor + "," + ball));
    CHECK(has(two, "shadows.multiple_lights"));
    CHECK(has(two, "lights.multiple"));
    CHECK_FALSE(has(two, "shadows.mixed"));
    const auto mixed = validate::scene_features(make_scene(
        point_light("[1.5, 3, 0]") + "," + point_light("[-1.5, 3, 0]", R"(, "shadows": false)"),
        kFloor + "," + ball));
    CHECK(has(mixed, "shadows.mixed"));
    CHECK_FALSE(has(mixed, "shadows.multiple_lights"));
}

TEST_CASE("scene_features: depth cue regimes follow the view depths on screen") {
    // The floor seen from (0, 3, 6) spans view depths from about 3 to beyond 9.
    const auto all = validate::scene_features(
        make_scene(point_light("[0, 3, 0]"), kFloor, R"(, "depth_cue": {"near": 5, "far": 6.5})"));
    CHECK(has(all, "depth_cue.before_near"));
    CHECK(has(all, "depth_cue.inside"));
    CHECK(has(all, "depth_cue.beyond_far"));
    const auto inside = validate::scene_features(make_scene(
        point_light("[0, 3, 0]"), kFloor, R"(, "depth_cue": {"near": 0.5, "far": 100})"));
    CHECK(has(inside, "depth_cue.inside"));
    CHECK_FALSE(has(inside, "depth_cue.before_near"));
    CHECK_FALSE(has(inside, "depth_cue.beyond_far"));
    const auto none = validate::scene_features(make_scene(point_light("[0, 3, 0]"), kFloor));
    CHECK_FALSE(has(none, "depth_cue.inside"));
}

TEST_CASE(
    "scene_features: terms, lights, attenuation models, shapes, shading modes, camera and "
    "background") {
    const std::string objects =
        kFloor +
        R"(, {"shape": "tessellated_sphere", "center": [0, 1, 0], "radius": 0.5, "material": "shiny", "shading": "gouraud"},
           {"shape": "box", "min": [1, 0, 0], "max": [1.5, 0.5, 0.5], "material": "grey", "transform": {"rotate_deg": [0, 30, 0]}})";
    const auto f = validate::scene_features(make_scene(
        R"({"type": "directional", "direction": [0, -1, -1], "intensity": [1, 0.8, 0.6], "shadows": false},)" +
            point_light("[0, 3, 2]",
                        R"(, "shadows": false, "attenuation": {"model": "inverse_square"})"),
        objects, R"(, "background": [0.1, 0.2, 0.3])",
        R"({"type": "orthographic", "position": [0, 3, 6], "look_at": [0, 0, 0], "height": 6})"));
    for (const char* expected :
         {"term.ambient", "term.lambert", "term.blinn", "material.coloured_specular",
          "attenuation.inverse_square", "light.directional", "light.point", "lights.multiple",
          "light.coloured", "shading.gouraud", "shape.plane", "shape.mesh", "shape.box",
          "transform", "camera.orthographic", "background", "vsd.raytrace", "vsd.raster"}) {
        INFO(expected);
        CHECK(has(f, expected));
    }
    for (const char* absent :
         {"term.phong", "shading.phong", "shading.flat", "shape.sphere", "camera.perspective",
          "attenuation.none", "shadows", "shadows.map"}) {
        INFO(absent);
        CHECK_FALSE(has(f, absent));
    }
    // A white light, no ambient, no background: none of those.
    const auto plain = validate::scene_features(scene::parse_scene(
        R"({"format": "shadecheck-scene/1", "name": "p", "image": {"width": 32, "height": 32},
            "materials": {"m": {"kd": 1, "ka": 1}},
            "lights": [{"type": "point", "position": [0, 0, 3], "intensity": [1, 1, 1]}],
            "objects": [{"shape": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"}]})",
        "plain", fs::current_path()));
    for (const char* absent : {"term.ambient", "light.coloured", "background", "lights.multiple"}) {
        INFO(absent);
        CHECK_FALSE(has(plain, absent));
    }
    CHECK(has(plain, "shape.sphere"));
    CHECK(has(plain, "attenuation.none"));
    CHECK(has(plain, "camera.perspective"));
}

TEST_CASE(
    "comparison_coverage: POV-Ray does not check an acting clamp, Blender checks it exactly") {
    const scene::Scene s =
        scene::load_scene(fs::path(SHADECHECK_SCENES) / "attenuation-quadratic-clamp.json");
    const std::vector<std::string> features = validate::scene_features(s);
    const auto pov = shadecheck::exporters::povray::export_scene(s).fidelity;
    const Json p = validate::comparison_coverage(features, "povray", &pov, false);
    const std::string clamp = p.at("attenuation.quadratic_clamp_acting").get<std::string>();
    INFO(clamp);
    CHECK(clamp.rfind("not checked: unsupported: ", 0) == 0);
    CHECK(clamp.find("no min(.,1) clamp") != std::string::npos);
    CHECK(p.at("attenuation.quadratic") == "bound");
    CHECK(p.at("term.lambert") == "exact");
    CHECK(p.at("vsd.raster").get<std::string>().rfind("not checked: not compared", 0) == 0);
    const auto blender = shadecheck::exporters::blender::export_scene(s).fidelity;
    const Json b = validate::comparison_coverage(features, "blender", &blender, false);
    CHECK(b.at("attenuation.quadratic_clamp_acting") == "exact");
    CHECK(b.at("attenuation.quadratic") == "exact");
}

TEST_CASE(
    "comparison_coverage: Gouraud compared as Phong reads 'Gouraud not checked by this renderer'") {
    shadecheck::exporters::FidelityTable t;
    t.renderer = "povray";
    t.add({"shading.phong", "objects[0]", shadecheck::exporters::Fidelity::exact, "as Phong", {}});
    t.add({"diffuse", "", shadecheck::exporters::Fidelity::exact, "", {}});
    const Json c =
        validate::comparison_coverage({"shading.gouraud", "term.lambert"}, "povray", &t, true);
    CHECK(c.at("shading.gouraud").get<std::string>().find("Gouraud not checked by this renderer") !=
          std::string::npos);
    CHECK(c.at("term.lambert") == "exact");
    CHECK_FALSE(validate::status_means_supported(c.at("shading.gouraud").get<std::string>()));
    // The same table with an unsupported Gouraud row and no Phong stand-in: unsupported.
    shadecheck::exporters::FidelityTable g = t;
    g.entries[0] = {"shading.gouraud",
                    "objects[0]",
                    shadecheck::exporters::Fidelity::unsupported,
                    "no Gouraud",
                    {}};
    const Json u = validate::comparison_coverage({"shading.gouraud"}, "povray", &g, false);
    CHECK(u.at("shading.gouraud").get<std::string>().rfind("not checked: unsupported: povray", 0) ==
          0);
}

TEST_CASE(
    "comparison_coverage: native methods check visibility and the shadow map, not the shared "
    "shading code") {
    const std::vector<std::string> f = {
        "term.phong", "vsd.raster", "shape.mesh", "shadows", "shadows.occluder_beyond_point_light",
        "shadows.map"};
    const Json r = validate::comparison_coverage(f, "native.raster", nullptr, false);
    CHECK(r.at("vsd.raster") == "exact");
    CHECK(r.at("shape.mesh") == "exact");
    CHECK(r.at("term.phong").get<std::string>().rfind("not checked: not compared", 0) == 0);
    CHECK(r.at("shadows").get<std::string>().rfind("not checked", 0) == 0);
    const Json m = validate::comparison_coverage(f, "native.raster-map", nullptr, false);
    CHECK(m.at("shadows.map") == "bound");
    CHECK(m.at("shadows.occluder_beyond_point_light") == "bound");
    CHECK(m.at("term.phong").get<std::string>().rfind("not checked", 0) == 0);
}

TEST_CASE(
    "comparison_coverage: an approximate row makes a feature 'bound', no row is 'not checked' yet "
    "supported") {
    shadecheck::exporters::FidelityTable t;
    t.renderer = "blender";
    t.add({"shape.sphere", "objects[0]", shadecheck::exporters::Fidelity::approximate, "mesh",
           shadecheck::exporters::Bound{0.01}});
    const Json c =
        validate::comparison_coverage({"shape.sphere", "term.ambient"}, "blender", &t, false);
    CHECK(c.at("shape.sphere") == "bound");
    const std::string none = c.at("term.ambient").get<std::string>();
    CHECK(none.rfind("not checked: no fidelity row of blender", 0) == 0);
    CHECK(validate::status_means_supported(none));
}

namespace {

validate::ComparisonRecord comparison(const std::string& a, const std::string& b,
                                      const std::string& verdict, Json checked,
                                      bool gating = true) {
    validate::ComparisonRecord c;
    c.id = a + "--" + b, c.a = a, c.b = b, c.gating = gating;
    c.verdict = validate::verdict_from_string(verdict);
    c.reason = "why";
    c.features_checked = std::move(checked);
    return c;
}

validate::ItemRecord scene_item(const std::string& name, std::vector<std::string> features,
                                std::vector<validate::ComparisonRecord> comparisons) {
    validate::ItemRecord item;
    item.name = name;
    item.features = std::move(features);
    item.comparisons = std::move(comparisons);
    return item;
}

}  // namespace

TEST_CASE(
    "coverage_table: the best status over the suite, with the scenes that reach it, skips check "
    "nothing") {
    validate::Results results;
    results.scenes = {
        scene_item("one", {"term.lambert", "attenuation.quadratic_clamp_acting"},
                   {comparison("native.raytrace", "povray", "PASS",
                               {{"term.lambert", "bound"},
                                {"attenuation.quadratic_clamp_acting",
                                 "not checked: unsupported: no clamp"}}),
                    comparison("native.raytrace", "blender", "SKIPPED",
                               {{"term.lambert", "exact"},
                                {"attenuation.quadratic_clamp_acting", "exact"}}),
                    comparison("povray", "blender", "INFO", {{"term.lambert", "exact"}}, false)}),
        scene_item("two", {"term.lambert"},
                   {comparison("native.raytrace", "povray", "FAILURE", {{"term.lambert", "exact"}}),
                    comparison("native.raytrace", "xrender", "PASS",
                               {{"term.lambert",
                                 "not checked: no fidelity row of xrender concerns it"}})})};
    const Json t = validate::coverage_table(results);
    const std::vector<std::string> columns = t.at("columns").get<std::vector<std::string>>();
    CHECK(has(columns, "xrender"));
    CHECK_FALSE(has(columns, "povray--blender"));
    const Json* lambert = nullptr;
    const Json* clamp = nullptr;
    for (const Json& row : t.at("features")) {
        if (row.at("feature") == "term.lambert") lambert = &row;
        if (row.at("feature") == "attenuation.quadratic_clamp_acting") clamp = &row;
    }
    REQUIRE(lambert);
    REQUIRE(clamp);
    CHECK(lambert->at("cells").at("povray").at("status") == "exact");
    CHECK(lambert->at("cells").at("povray").at("scenes") == Json({"two"}));
    CHECK(lambert->at("scenes") == Json({"one", "two"}));
    CHECK(lambert->at("cells").at("blender").at("status").get<std::string>().rfind(
              "not checked: comparison SKIPPED", 0) == 0);
    CHECK(clamp->at("cells").at("blender").at("status").get<std::string>().rfind("not checked",
                                                                                 0) == 0);
    // The clamp: unsupported by POV-Ray, Blender skipped: nothing supports it here, so it is not
    // listed.
    CHECK(t.at("supported_unchecked") == Json::array());
    CHECK(has(t.at("unexercised").get<std::vector<std::string>>(), "shading.gouraud"));
    CHECK_FALSE(has(t.at("unexercised").get<std::vector<std::string>>(), "term.lambert"));
}

TEST_CASE(
    "coverage_table: a feature a renderer renders without any fidelity row is listed as supported "
    "but unchecked") {
    validate::Results results;
    results.scenes = {scene_item(
        "s", {"term.ambient"},
        {comparison("native.raytrace", "povray", "PASS",
                    {{"term.ambient", "not checked: no fidelity row of povray concerns it"}})})};
    const Json t = validate::coverage_table(results);
    CHECK(t.at("supported_unchecked") == Json({"term.ambient"}));
    const std::string md = validate::coverage_markdown(t);
    CHECK(md.find("| `term.ambient` | 1 |") != std::string::npos);
    CHECK(md.find("Features some renderer supports that nothing checks: `term.ambient`.") !=
          std::string::npos);
}

TEST_CASE("coverage: docs/validate.md has the generated coverage section naming every feature") {
    std::ifstream f(fs::path(SHADECHECK_SCENES).parent_path() / "docs" / "validate.md");
    std::stringstream ss;
    ss << f.rdbuf();
    const std::string doc = ss.str();
    const std::size_t at = doc.find("## Coverage of the model");
    REQUIRE(at != std::string::npos);
    const std::string section = doc.substr(at);
    for (const validate::FeatureInfo& v : validate::feature_vocabulary()) {
        INFO(v.name);
        CHECK(section.find(std::string("| `") + v.name + "` |") != std::string::npos);
    }
    CHECK(section.find("Features some renderer supports that nothing checks: none.") !=
          std::string::npos);
}
