// GL in validate: the Gouraud scenes are compared with native's Blinn twin
// and pass, and the planted bug (native Gouraud lighting each vertex
// with a neighbour's normal, through ValidateOptions::native_render) makes
// the GL comparison fail.
#include <fmt/format.h>

#include <cmath>

#include "scene/loader.h"
#include "scene/tessellate.h"
#include "tests/gl/gl_support.h"
#include "tests/validate/validate_support.h"
#include "validate/run_context.h"

namespace shadecheck::test {
namespace {

std::map<std::string, validate::Json> comparisons(const validate::Json& results) {
    std::map<std::string, validate::Json> out;
    for (const validate::Json& s : results["scenes"])
        for (const validate::Json& c : s["comparisons"])
            out[s["name"].get<std::string>() + " " + c["id"].get<std::string>()] = c;
    return out;
}

validate::ValidateOptions gl_options(const fs::path& dir) {
    auto o = small_options(dir / "out", dir / "cache");
    o.renderers = {"native", "gl"};
    o.scenes = {fs::path(SHADECHECK_SCENES) / "teapot-gouraud.json",
                fs::path(SHADECHECK_SCENES) / "tessellated-sphere-gouraud.json"};
    o.max_height = 96;
    return o;
}

TEST_CASE("gl validate: the Gouraud scenes pass against GL, compared with native's Blinn twin") {
    require_gl();
    const validate::Json r = validate::run_validate(gl_options(scratch("gl-right")));
    auto c = comparisons(r);
    for (const char* name : {"teapot-gouraud", "tessellated-sphere-gouraud"}) {
        const validate::Json& cmp = c[fmt::format("{} native.raytrace--gl", name)];
        INFO(cmp.dump());
        CHECK(cmp["verdict"] == "PASS");
        CHECK(cmp["a"] == "native.raytrace-as-blinn");
        CHECK_THAT(cmp["reason"].get<std::string>(), Catch::Contains("Blinn twin"));
    }
    CHECK(validate::exit_code(r) == 0);
}

TEST_CASE(
    "gl validate: native Gouraud lighting each vertex with a neighbour's normal fails "
    "against GL") {
    require_gl();
    auto o = gl_options(scratch("gl-planted"));
    o.native_render = [](const scene::Scene& s, const renderer::RenderOptions& ro) {
        return renderer::render(neighbour_normals(s), ro);
    };
    const validate::Json r = validate::run_validate(o);
    auto c = comparisons(r);
    for (const char* name : {"teapot-gouraud", "tessellated-sphere-gouraud"})
        CHECK(c[fmt::format("{} native.raytrace--gl", name)]["verdict"] == "FAILURE");
    CHECK(validate::exit_code(r) == 2);
}

TEST_CASE(
    "gl validate: the atlas's screen-space Gouraud regime passes with GL beside it, "
    "perspective-correct within the bound") {
    require_gl();
    const fs::path dir = scratch("gl-atlas");
    auto o = small_options(dir / "out", dir / "cache");
    o.renderers = {"native", "gl"};
    o.atlas = true;
    o.select = {"^gouraud-screen-space$"};
    const validate::Json r = validate::run_validate(o);
    REQUIRE(r["atlas"].size() == 1);
    const validate::Json& a = r["atlas"][0];
    INFO(a.dump(2));
    CHECK(a["verdict"] == "PASS");
    CHECK_THAT(a["reason"].get<std::string>(), Catch::Contains("GL (Mesa"));
    bool gl_image = false;
    for (const validate::Json& img : a["images"])
        gl_image |= img["label"].get<std::string>().find("OpenGL") != std::string::npos;
    CHECK(gl_image);
}

TEST_CASE(
    "gl chart: GL's points are its Gouraud at each tessellation level, against the Blinn twin's "
    "analytic answer") {
    require_gl();
    const fs::path dir = scratch("gl-chart");
    auto o = small_options(dir / "out", dir / "cache");
    o.renderers = {"native", "gl"};
    o.chart = true;
    o.select = {"^tessellated-sphere$"};
    const validate::Json r = validate::run_validate(o);
    REQUIRE(r["charts"].size() == 1);
    const validate::Json& chart = r["charts"][0];
    INFO(chart["reference_status"].dump());
    CHECK(chart["verdict"] == "PASS");
    // The same errors, measured here: native Gouraud of the Blinn twin at each
    // level (GL's Gouraud within its 2e-4 bound) against the twin's analytic sphere.
    scene::Scene base =
        scene::load_scene(fs::path(SHADECHECK_SCENES) / "tessellated-sphere-phong.json");
    validate::shrink(base, o.max_height);
    for (auto& m : base.materials) m.highlight = scene::Highlight::blinn;
    const auto at = [&](int level) {
        scene::Scene s = base;
        auto ts = std::get<scene::TessellatedSphere>(s.objects[0].shape);
        if (level == 0) {
            s.objects[0].shape = scene::Sphere{ts.center, ts.radius};
            s.objects[0].mesh = {};
            return s;
        }
        ts.segments = level, ts.rings = std::max(2, level / 2);
        s.objects[0].shape = ts;
        s.objects[0].mesh = scene::uv_sphere_mesh(ts);
        s.objects[0].shading = scene::Shading::gouraud;
        return s;
    };
    renderer::RenderOptions ro;
    ro.method = scene::Method::raytrace;
    const renderer::Render answer = renderer::render(at(0), ro);
    std::vector<double> errors;
    for (const validate::Json& p : chart["points"]) {
        if (p["renderer"] != "gl") continue;
        INFO(p.dump());
        CHECK(p["shading"] == "gouraud");
        CHECK(p["seconds"].get<double>() > 0);
        CHECK_THAT(p["answer"].get<std::string>(), Catch::Contains("Blinn twin"));
        const renderer::Render native = renderer::render(at(p["level"].get<int>()), ro);
        double sum = 0;
        for (std::size_t k = 0; k < native.rgb.size(); ++k)
            sum += double(native.rgb[k] - answer.rgb[k]) * double(native.rgb[k] - answer.rgb[k]);
        const double expected = std::sqrt(sum / double(native.rgb.size()));
        CHECK(std::abs(p["error_rmse"].get<double>() - expected) <= 0.05 * expected + 1e-4);
        errors.push_back(p["error_rmse"].get<double>());
    }
    REQUIRE(errors.size() == 5);
    CHECK(errors.back() < errors.front() / 4);  // Gouraud converges as the mesh is refined
    // The SVG labels the points.
    const std::string svg = slurp(dir / "out" / "chart-tessellated-sphere.svg");
    CHECK_THAT(svg, Catch::Contains("GL 96") && Catch::Contains("GL Gouraud"));
}

}  // namespace
}  // namespace shadecheck::test
