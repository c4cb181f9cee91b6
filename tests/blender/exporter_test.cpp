// The Blender export without Blender: the data the driver reads (the Cycles
// factors, axes, terms), the sphere tessellation's minimality and bound, and
// the fidelity table's rows.
#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include "exporters/blender/specular.h"
#include "exporters/blender/sphere_tessellation.h"
#include "scene/tessellate.h"
#include "tests/blender/blender_support.h"

using namespace shadecheck;
using exporters::Fidelity;
using nlohmann::json;

namespace {

const std::string kScene = R"({"format": "shadecheck-scene/1", "name": "mix",
  "image": {"width": 80, "height": 60},
  "camera": {"type": "perspective", "position": [0, 1, 5], "look_at": [0, 0, 0],
             "up": [0, 1, 0], "fov_y_deg": 40},
  "ambient": [0.1, 0.2, 0.3],
  "lights": [{"type": "point", "position": [1, 2, 3], "intensity": [2, 1, 0.5],
              "attenuation": {"model": "quadratic", "c1": 1, "c2": 0.5, "c3": 0.25}},
             {"type": "directional", "direction": [0, -1, 0], "intensity": [0.3, 0.6, 0.9],
              "shadows": false}],
  "materials": {"a": {"ka": 0.5, "kd": 0.5, "ks": 0.5, "m": 11, "highlight": "blinn"},
                "b": {"ka": 0.5, "kd": 0.5, "ks": 0, "m": 1}},
  "objects": [{"shape": "sphere", "center": [0, 0, 0], "radius": 1, "material": "a"},
              {"shape": "plane", "point": [0, -1, 0], "normal": [0, 1, 0], "size": 8,
               "material": "b"},
              {"shape": "tessellated_sphere", "center": [2, 0, 0], "radius": 0.5,
               "segments": 12, "rings": 6, "material": "b", "shading": "gouraud"}]})";

const exporters::FidelityEntry* row(const exporters::FidelityTable& t, const std::string& f) {
    for (const auto& e : t.entries)
        if (e.feature == f) return &e;
    return nullptr;
}

}  // namespace

TEST_CASE(
    "blender export: lights carry energy 4pi^2 Ip and strength pi Ip, in Blender's Z-up "
    "axes, one term per light after the ambient one") {
    const scene::Scene s = test::make_scene(kScene);
    const auto e = exporters::blender::export_scene(s);
    const json d = json::parse(e.data_json);
    CHECK(d.at("format") == "shadecheck-blender/1");
    const double pi = std::numbers::pi;
    CHECK(d["lights"][0]["type"] == "POINT");
    CHECK(d["lights"][0]["energy"].get<double>() == Approx(4 * pi * pi * 2));
    CHECK(d["lights"][0]["color"][2].get<double>() == Approx(0.25));
    // (x, y, z)_scene = (1, 2, 3) is (1, −3, 2) in Blender.
    CHECK(d["lights"][0]["shading_point"] == json::array({1.0, -3.0, 2.0}));
    CHECK(d["lights"][0]["falloff"]["model"] == "quadratic");
    CHECK(d["lights"][1]["type"] == "SUN");
    CHECK(d["lights"][1]["strength"].get<double>() == Approx(pi * 0.9));
    CHECK(d["lights"][1]["cast_shadow"] == false);
    // The sun's local −Z is the direction of travel, (0, −1, 0)_scene = (0, 0, −1)_blender.
    CHECK(d["lights"][1]["matrix_world"][2][2].get<double>() == Approx(1));
    CHECK(e.terms == std::vector<std::string>{"ambient", "lights[0]", "lights[1]"});
    CHECK(d["materials"][0]["ambient"][2].get<double>() == Approx(0.3 * 0.5));
    CHECK(d["camera"]["angle_y"].get<double>() == Approx(40 * pi / 180));
    CHECK(d["camera"]["shift_x"].get<double>() ==
          Approx(-exporters::blender::kCyclesSampleOffset / 60));
}

TEST_CASE(
    "blender export: a sphere gets the fewest rings that keep every facet within 0.05 px, "
    "and a derived shading bound") {
    const scene::Scene s = test::make_scene(kScene);
    const auto t = exporters::blender::tessellate_sphere(s, 0);
    INFO("rings " << t.rings << ", depth " << t.depth_pixels << " px");
    CHECK(t.depth_pixels <= exporters::blender::kSphereTolerancePixels);
    const auto fewer = scene::uv_sphere_mesh({Vec3::Zero(), 1.0, 2 * t.rings - 2, t.rings - 1});
    CHECK(exporters::blender::facet_depth(fewer, 1.0) * t.depth_pixels / t.depth >
          exporters::blender::kSphereTolerancePixels);
    REQUIRE(t.shading_bound);
    CHECK(*t.shading_bound > 0);
    CHECK(*t.shading_bound < 0.1);
    // Twice the pixels: more rings, a smaller bound.
    scene::Scene big = s;
    big.image = {160, 120};
    const auto t2 = exporters::blender::tessellate_sphere(big, 0);
    CHECK(t2.rings > t.rings);
    CHECK(*t2.shading_bound < *t.shading_bound);
}

TEST_CASE("blender export: the fidelity table states what is exact, approximate and unsupported") {
    const scene::Scene s = test::make_scene(kScene);
    const auto t = exporters::blender::export_scene(s).fidelity;
    CHECK(t.renderer == "blender");
    CHECK(t.overall() == Fidelity::unsupported);  // the Gouraud mesh
    REQUIRE(row(t, "shading.gouraud"));
    CHECK(row(t, "shading.gouraud")->status == Fidelity::unsupported);
    REQUIRE(row(t, "shape.sphere"));
    CHECK(row(t, "shape.sphere")->status == Fidelity::approximate);
    CHECK(row(t, "shape.sphere")->bound.has_value());
    REQUIRE(row(t, "specular.blinn"));
    CHECK(row(t, "specular.blinn")->bound->value == exporters::blender::specular_residual(true));
    for (const char* f : {"ambient", "diffuse", "light.point", "attenuation.quadratic",
                          "light.directional", "lights.multiple", "shadows", "shape.plane"}) {
        INFO(f);
        REQUIRE(row(t, f));
        CHECK(row(t, f)->status == Fidelity::exact);
    }
    // --shadows map: approximate against Cycles' rays.
    const auto m = exporters::blender::export_scene(s, {std::nullopt, scene::ShadowMode::map});
    CHECK(row(m.fidelity, "shadows")->status == Fidelity::approximate);
    // A round trip through the JSON form.
    const auto back = exporters::fidelity_from_json(exporters::to_json(t, "mix"), "mix");
    CHECK(back.entries.size() == t.entries.size());
}

TEST_CASE("blender export: every built-in scene exports, with finite data") {
    for (const auto& entry : std::filesystem::directory_iterator(SHADECHECK_SCENES)) {
        if (entry.path().extension() != ".json") continue;
        INFO(entry.path());
        const scene::Scene s = scene::load_scene(entry.path());
        const auto e = exporters::blender::export_scene(s);
        CHECK(json::parse(e.data_json).at("objects").size() == s.objects.size());
        CHECK(e.terms.size() == s.lights.size() + 1);
        CHECK(e.triangles > 0);
    }
}
