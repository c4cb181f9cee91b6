// Several scenes in one GL worker process (reference::render_gl_each, what
// validate's GL batch uses): each scene's image, passes, ids and fog are bit
// for bit what a process of its own draws, whatever scene came before it;
// a scene the worker fails on costs the others nothing.
#include <fmt/format.h>

#include <filesystem>

#include "scene/loader.h"
#include "tests/gl/gl_support.h"

namespace shadecheck::test {
namespace {

namespace fs = std::filesystem;

scene::Scene builtin(const std::string& file, int height) {
    scene::Scene s = scene::load_scene(fs::path(SHADECHECK_SCENES) / file);
    shrink(s, height);
    return s;
}

/// Ten coloured point lights: two light passes (eight lights a pass).
scene::Scene ten_lights() {
    scene::Scene s = builtin("tessellated-sphere-gouraud.json", 40);
    s.name = "ten-lights";
    const scene::Light first = s.lights.at(0);
    s.lights.clear();
    for (int k = 0; k < 10; ++k) {
        scene::Light l = first;
        l.position = Vec3(4.0 * std::cos(0.6 * k), 2.0 + 0.3 * k, 4.0 * std::sin(0.6 * k));
        l.intensity = Color(0.1 + 0.05 * k, 0.3, 0.6 - 0.04 * k);
        s.lights.push_back(l);
    }
    return s;
}

void require_same(const reference::GlResult& a, const reference::GlResult& b,
                  const std::string& name) {
    INFO(name);
    REQUIRE(a.image.width == b.image.width);
    REQUIRE(a.image.height == b.image.height);
    CHECK(a.image.rgb == b.image.rgb);
    CHECK(a.object_id == b.object_id);
    CHECK(a.fog == b.fog);
    REQUIRE(a.passes.size() == b.passes.size());
    for (std::size_t p = 0; p < a.passes.size(); ++p) CHECK(a.passes[p].rgb == b.passes[p].rgb);
    CHECK(a.version == b.version);
    CHECK(a.renderer == b.renderer);
}

TEST_CASE("gl batch: each scene is bit for bit the image of a process of its own, in one process") {
    require_gl();
    // Sizes, a depth cue (the fog pass), flat batches, two light passes and
    // an orthographic camera follow one another, so that any state one scene
    // leaves behind would show in the next.
    std::vector<scene::Scene> scenes = {ten_lights(), builtin("depth-cue-outside-range.json", 48),
                                        builtin("teapot-flat.json", 32), ten_lights(),
                                        builtin("ambient-only.json", 24)};
    scenes[3].camera.type = scene::CameraType::orthographic;
    scenes[3].camera.height = 3.0;
    scenes[3].name = "ten-lights-ortho";
    std::vector<exporters::gl::Export> exports;
    for (const scene::Scene& s : scenes) exports.push_back(exporters::gl::export_scene(s));
    REQUIRE(exports[0].passes() == 2);
    REQUIRE(exports[1].depth_cue);
    std::vector<const exporters::gl::Export*> list;
    for (const auto& e : exports) list.push_back(&e);

    reference::GlBatchStats stats;
    std::vector<std::size_t> order;
    const auto items = reference::render_gl_each(
        list, gl_test_options(), &stats, [&](std::size_t k, const reference::GlBatchItem& item) {
            CHECK(item.result.has_value());
            order.push_back(k);
        });
    CHECK(stats.processes == 1);
    CHECK(order == std::vector<std::size_t>{0, 1, 2, 3, 4});
    REQUIRE(items.size() == exports.size());
    for (std::size_t k = 0; k < exports.size(); ++k) {
        INFO(items[k].error);
        REQUIRE(items[k].result);
        const reference::GlResult alone = reference::render_gl(exports[k], gl_test_options());
        require_same(*items[k].result, alone, exports[k].name);
    }
    // The orthographic twin is another image (so the comparison above can tell).
    CHECK(items[0].result->image.rgb != items[3].result->image.rgb);
}

TEST_CASE("gl batch: a scene the worker fails on is that scene's error, the others render") {
    require_gl();
    std::vector<exporters::gl::Export> exports = {
        exporters::gl::export_scene(builtin("ambient-only.json", 24)),
        exporters::gl::export_scene(builtin("teapot-flat.json", 24)),
        exporters::gl::export_scene(builtin("tessellated-sphere-flat.json", 24))};
    exports[1].name = "broken";
    exports[1].width = 0;  // the worker refuses it: "width = 0 is out of range"
    std::vector<const exporters::gl::Export*> list;
    for (const auto& e : exports) list.push_back(&e);
    reference::GlBatchStats stats;
    const auto items = reference::render_gl_each(list, gl_test_options(), &stats);
    REQUIRE(items.size() == 3);
    CHECK(stats.processes == 2);  // the scene after the failure in a new process
    REQUIRE(items[0].result);
    CHECK_FALSE(items[1].result);
    CHECK_THAT(items[1].error, Catch::Contains("rendering scene 'broken'"));
    CHECK_THAT(items[1].error, Catch::Contains("width = 0 is out of range"));
    CHECK_THAT(items[1].error, Catch::Contains("exit code 1"));
    REQUIRE(items[2].result);
    require_same(*items[0].result, reference::render_gl(exports[0], gl_test_options()),
                 exports[0].name);
    require_same(*items[2].result, reference::render_gl(exports[2], gl_test_options()),
                 exports[2].name);
    // render_gl of the broken scene alone throws the same message.
    try {
        reference::render_gl(exports[1], gl_test_options());
        FAIL("render_gl drew a scene of width 0");
    } catch (const Error& e) {
        const std::string alone = e.what(), batched = items[1].error;
        // The scratch folder's path differs; the rest is the same.
        CHECK(alone.substr(0, alone.find("last output")) ==
              batched.substr(0, batched.find("last output")));
    }
}

}  // namespace
}  // namespace shadecheck::test
