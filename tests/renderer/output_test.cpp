// Render outputs: the EXR holds linear RGB and the AOVs, PNGs show the display
// transforms, and a failed write leaves no file behind.
#include <OpenImageIO/imageio.h>

#include <catch2/catch.hpp>
#include <filesystem>

#include "renderer/display.h"
#include "renderer/image_io.h"
#include "renderer/render.h"
#include "scene/error.h"
#include "test_scenes.h"

using namespace shadecheck;
namespace fs = std::filesystem;

namespace {

renderer::Render small_render() {
    scene::Scene s = test::empty_scene(24, 16);
    const int mat = test::add_material(s, 0.5, 0.5, 0.2, 5, Color(1, 0.5, 0.25));
    s.ambient = Color::Constant(0.4);
    s.lights.push_back(test::point_light(Vec3(2, 2, 4), Color::Constant(3)));
    test::add_sphere(s, Vec3::Zero(), 1.0, mat);
    return renderer::render(s);
}

fs::path scratch(const std::string& name) {
    const fs::path dir =
        fs::temp_directory_path() / ("shadecheck-output-test-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    return dir / name;
}

}  // namespace

TEST_CASE("exr: linear float RGB, view depth, normal and object id channels round-trip exactly") {
    const renderer::Render r = small_render();
    const fs::path file = scratch("out.exr");
    renderer::write_exr(r, "test", file);
    auto in = OIIO::ImageInput::open(file.string());
    REQUIRE(in);
    const OIIO::ImageSpec spec = in->spec();
    CHECK(spec.width == 24);
    CHECK(spec.height == 16);
    REQUIRE(spec.nchannels == 8);
    CHECK(spec.format == OIIO::TypeDesc::FLOAT);
    std::vector<float> data(std::size_t(24 * 16 * 8));
    REQUIRE(in->read_image(0, 0, 0, 8, OIIO::TypeDesc::FLOAT, data.data()));
    const auto index = [&](const char* name) {
        const auto it = std::find(spec.channelnames.begin(), spec.channelnames.end(), name);
        REQUIRE(it != spec.channelnames.end());
        return std::size_t(it - spec.channelnames.begin());
    };
    const std::size_t R = index("R"), Z = index("Z"), NZ = index("N.Z"), ID = index("objectId");
    for (std::size_t p = 0; p < 24 * 16; ++p) {
        CHECK(data[p * 8 + R] == r.rgb[3 * p]);
        CHECK(data[p * 8 + Z] == r.depth[p]);
        CHECK(data[p * 8 + NZ] == r.normal[3 * p + 2]);
        CHECK(data[p * 8 + ID] == r.object_id[p]);
    }
    CHECK(spec.get_float_attribute("shadecheck:render_seconds", -1) >= 0);
    CHECK(spec.get_string_attribute("shadecheck:method") == "raster");
}

TEST_CASE("exr: a write into a missing folder throws, naming the file, and leaves nothing") {
    const fs::path file = scratch("no-such-folder") / "out.exr";
    REQUIRE_THROWS_WITH(renderer::write_exr(small_render(), "test", file),
                        Catch::Contains("no-such-folder") && Catch::Contains("does not exist"));
    CHECK(!fs::exists(file.parent_path()));
}

TEST_CASE("exr: a failing writer leaves no partial or temporary file") {
    const fs::path file = scratch("bad.unknown-format");
    CHECK_THROWS_AS(renderer::write_exr(small_render(), "test", file), Error);
    for (const auto& e : fs::directory_iterator(file.parent_path()))
        CHECK(e.path().filename().string().find("bad") == std::string::npos);
}

TEST_CASE("display: clamp, normalize and log map linear values as documented, then sRGB") {
    const std::vector<float> rgb = {0.0f, 0.5f, 2.0f, 4.0f, 1.0f, 0.0031308f};
    const auto clamp = renderer::to_display_srgb8(rgb, renderer::Display::clamp);
    CHECK(int(clamp[0]) == 0);
    CHECK(int(clamp[1]) == 188);  // sRGB(0.5) = 0.7354
    CHECK(int(clamp[2]) == 255);
    const auto norm = renderer::to_display_srgb8(rgb, renderer::Display::normalize);
    CHECK(int(norm[3]) == 255);                                            // the max
    CHECK(int(norm[2]) == std::lround(255 * renderer::srgb_encode(0.5)));  // 2/4
    const auto log = renderer::to_display_srgb8(rgb, renderer::Display::log);
    CHECK(int(log[4]) == std::lround(255 * renderer::srgb_encode(std::log(2.0) / std::log(5.0))));
    CHECK(renderer::srgb_encode(0.0031308) == Approx(0.0031308 * 12.92));
}

TEST_CASE("png: a display PNG is written as 8-bit sRGB of the image's size") {
    const fs::path file = scratch("out.png");
    renderer::write_png(small_render(), renderer::Display::log, file);
    auto in = OIIO::ImageInput::open(file.string());
    REQUIRE(in);
    CHECK(in->spec().width == 24);
    CHECK(in->spec().nchannels == 3);
    CHECK(in->spec().format == OIIO::TypeDesc::UINT8);
}
