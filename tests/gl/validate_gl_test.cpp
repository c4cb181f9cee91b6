// GL in validate: the Gouraud scenes are compared with native's Blinn twin
// and pass, and the planted bug (native Gouraud lighting each vertex
// with a neighbour's normal, through ValidateOptions::native_render) makes
// the GL comparison fail.
#include <fmt/format.h>

#include "tests/gl/gl_support.h"
#include "tests/validate/validate_support.h"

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

}  // namespace
}  // namespace shadecheck::test
