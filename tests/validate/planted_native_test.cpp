// validate against a wrong or failing native renderer (ValidateOptions::
// native_render): each planted fault makes the run exit 2 with the failing
// comparison named, never a silent pass.
#include <fmt/format.h>

#include "tests/validate/validate_support.h"

using namespace shadecheck;
namespace fs = std::filesystem;
using validate::Json;

namespace {

/// The verdicts of `scene`'s comparisons, by id.
std::map<std::string, std::string> verdicts(const Json& results, const std::string& scene) {
    std::map<std::string, std::string> out;
    for (const Json& s : results["scenes"])
        if (s["name"] == scene)
            for (const Json& c : s["comparisons"])
                out[c["id"].get<std::string>()] = c["verdict"].get<std::string>();
    return out;
}

validate::ValidateOptions native_only(const fs::path& dir, const std::string& scene) {
    auto o = test::small_options(dir / "out", dir / "cache");
    o.renderers = {"native"};
    o.scenes = {fs::path(SHADECHECK_SCENES) / (scene + ".json")};
    o.max_height = 48;
    return o;
}

}  // namespace

TEST_CASE("validate: a native render that fails is an ERROR of its scene, exit 2") {
    const auto dir = test::scratch("failing-native");
    for (const char* failing : {"raster", "raytrace"}) {
        INFO(failing);
        auto o = native_only(dir / failing, "phong-m3");
        const scene::Method m =
            std::string(failing) == "raster" ? scene::Method::raster : scene::Method::raytrace;
        o.native_render = [m](const scene::Scene& s, const renderer::RenderOptions& ro) {
            if (ro.method == m) throw std::bad_alloc();
            return renderer::render(s, ro);
        };
        const Json r = validate::run_validate(o);
        CHECK(validate::exit_code(r) == 2);
        CHECK(r["scenes"][0]["verdict"] == "ERROR");
        CHECK(verdicts(r, "phong-m3")["native.raytrace--native.raster"] == "ERROR");
    }
}

TEST_CASE(
    "validate: Gouraud shaded as Phong by the renderer under test fails the closed-form Gouraud "
    "check") {
    // The renderer ignores Gouraud (per-pixel normals instead): POV-Ray and
    // Cycles could not see it, the closed form does.
    const auto dir = test::scratch("wrong-gouraud");
    auto o = native_only(dir, "tessellated-sphere-gouraud");
    o.native_render = [](const scene::Scene& s, const renderer::RenderOptions& ro) {
        scene::Scene phong = s;
        phong.render.shading = scene::Shading::phong;
        for (auto& obj : phong.objects) obj.shading.reset();
        return renderer::render(phong, ro);
    };
    const Json r = validate::run_validate(o);
    CHECK(validate::exit_code(r) == 2);
    CHECK(verdicts(r, "tessellated-sphere-gouraud")["native.raytrace--closed-form.gouraud"] ==
          "FAILURE");
}

TEST_CASE("validate: the right Gouraud passes the closed-form Gouraud check") {
    const auto dir = test::scratch("right-gouraud");
    const Json r = validate::run_validate(native_only(dir, "teapot-gouraud"));
    CHECK(validate::exit_code(r) == 0);
    CHECK(verdicts(r, "teapot-gouraud")["native.raytrace--closed-form.gouraud"] == "PASS");
}

TEST_CASE(
    "validate: flat lit at a corner instead of the centroid fails the closed-form flat check") {
    // The renderer under test moves every flat face's lighting point: the
    // references see it only within the flat bound, the closed form exactly.
    const auto dir = test::scratch("wrong-flat");
    auto o = native_only(dir, "tessellated-sphere-flat");
    o.native_render = [](const scene::Scene& s, const renderer::RenderOptions& ro) {
        scene::Scene gouraud = s;  // per-vertex lighting: corners, not centroids
        gouraud.render.shading = scene::Shading::gouraud;
        for (auto& obj : gouraud.objects) obj.shading.reset();
        return renderer::render(gouraud, ro);
    };
    const Json r = validate::run_validate(o);
    CHECK(validate::exit_code(r) == 2);
    CHECK(verdicts(r, "tessellated-sphere-flat")["native.raytrace--closed-form.flat"] == "FAILURE");
    const Json ok = validate::run_validate(native_only(test::scratch("right-flat"), "teapot-flat"));
    CHECK(validate::exit_code(ok) == 0);
    CHECK(verdicts(ok, "teapot-flat")["native.raytrace--closed-form.flat"] == "PASS");
}

TEST_CASE(
    "validate: a rasterizer 0.1% too bright, or shadow maps 2e-3 off, fail their method "
    "comparison") {
    // The method gates: 1e-5 for raster against raytrace, 1e-3 for shadow maps.
    for (const auto& [shadows, id] :
         {std::pair{scene::ShadowMode::ray, "native.raytrace--native.raster"},
          std::pair{scene::ShadowMode::map, "native.raytrace--native.raster-map"}}) {
        INFO(id);
        const auto dir = test::scratch(std::string("wrong-") + id);
        auto o = native_only(dir, "shadow-sphere-on-plane");
        const scene::ShadowMode planted = shadows;
        o.native_render = [planted](const scene::Scene& s, const renderer::RenderOptions& ro) {
            renderer::Render r = renderer::render(s, ro);
            if (ro.method == scene::Method::raster && ro.shadows == planted)
                for (float& v : r.rgb)
                    v = planted == scene::ShadowMode::map ? v + 2e-3f : v * 1.001f;
            return r;
        };
        const Json r = validate::run_validate(o);
        CHECK(validate::exit_code(r) == 2);
        CHECK(verdicts(r, "shadow-sphere-on-plane")[id] == "FAILURE");
    }
}
