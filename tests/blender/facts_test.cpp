// The Cycles facts the exporter rests on (docs/blender.md, "The mapping, fact by fact"),
// each pinned by a real Blender render against a closed form, not against
// the native renderer. All scenes render in one Blender process.
#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include "renderer/camera.h"
#include "tests/blender/blender_support.h"

using namespace shadecheck;

namespace {

constexpr int kW = 41, kH = 33;  ///< odd: the middle pixel is centred on the axis
constexpr double kHeight = 3.0;  ///< world units seen

std::string vec3(const Vec3& v) {
    return fmt::format("[{}, {}, {}]", v.x(), v.y(), v.z());
}

/// A white Lambert floor (kd = 1, Od = 1) under an orthographic camera.
std::string floor_scene(const std::string& name, const std::string& light) {
    return fmt::format(R"({{"format": "shadecheck-scene/1", "name": "{}",
      "image": {{"width": {}, "height": {}}},
      "camera": {{"type": "orthographic", "position": [0, 5, 0], "look_at": [0, 0, 0],
                 "up": [0, 0, -1], "height": {}}},
      "lights": [{}],
      "materials": {{"white": {{"ka": 0, "kd": 1, "ks": 0, "m": 1}}}},
      "objects": [{{"shape": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "size": 8,
                   "material": "white"}}]}})",
                       name, kW, kH, kHeight, light);
}

/// The floor point seen through pixel (i, j): x right, z down the image.
Vec3 floor_point(int i, int j) {
    const double px = kHeight / kH;
    return {(i + 0.5 - kW / 2.0) * px, 0, (j + 0.5 - kH / 2.0) * px};
}

double attenuation(const scene::Attenuation& a, double d) {
    switch (a.model) {
        case scene::AttenuationModel::none:
            return 1;
        case scene::AttenuationModel::inverse_square:
            return 1 / (d * d);
        case scene::AttenuationModel::quadratic:
            return std::min(1 / (a.c1 + a.c2 * d + a.c3 * d * d), 1.0);
    }
    return 1;
}

/// max over pixels of |blender − Ip·cos·f_att(d)| / value, for a point light.
double point_light_error(const reference::LinearImage& img, const scene::Light& l) {
    double worst = 0;
    for (int j = 0; j < kH; ++j)
        for (int i = 0; i < kW; ++i) {
            const Vec3 p = floor_point(i, j);
            const Vec3 to = l.position - p;
            const double d = to.norm();
            const double expect = l.intensity[0] * (to.y() / d) * attenuation(l.attenuation, d);
            worst = std::max(worst, std::abs(img.at(i, j, 0) - expect) / expect);
        }
    return worst;
}

struct Dot {
    int i, j;
    Color c;
};

/// Tiny cards on the native rays through three pixel centres of a 24×16
/// perspective image, each 0.4 px across, facing the camera: off-centre
/// sampling, a wrong field of view or a mirrored image lights other pixels.
scene::Scene centres_scene(const std::vector<Dot>& dots) {
    scene::Camera cam;
    cam.position = {0, 0, 5};
    cam.fov_y_deg = 30;
    const renderer::CameraModel model(cam, 24, 16);
    const double size = 5 * 2 * std::tan(15 * std::numbers::pi / 180) / 16 * 0.4;
    std::string materials, objects;
    for (std::size_t k = 0; k < dots.size(); ++k) {
        const renderer::Ray ray = model.ray(dots[k].i + 0.5, dots[k].j + 0.5);
        materials += fmt::format(R"({}"m{}": {{"ka": 1, "kd": 0, "ks": 0, "m": 1,
                                     "diffuse_color": {}}})",
                                 k ? "," : "", k, vec3(dots[k].c.matrix()));
        objects += fmt::format(R"({}{{"shape": "plane", "point": {}, "normal": {}, "size": {},
                                   "material": "m{}"}})",
                               k ? "," : "", vec3(ray.o + 5 * ray.d), vec3(-ray.d), size, k);
    }
    return test::make_scene(fmt::format(R"({{"format": "shadecheck-scene/1", "name": "centres",
        "image": {{"width": 24, "height": 16}},
        "camera": {{"type": "perspective", "position": [0, 0, 5], "look_at": [0, 0, 0],
                    "up": [0, 1, 0], "fov_y_deg": 30}},
        "ambient": [1, 1, 1], "materials": {{{}}}, "objects": [{}]}})",
                                        materials, objects));
}

/// A plane and a sphere under a point light (inverse square) and a sun, with
/// ambient and a highlight of kind `highlight`: every term at once.
scene::Scene busy_scene(const std::string& name, const std::string& highlight) {
    return test::make_scene(R"({"format": "shadecheck-scene/1", "name": ")" + name + R"(",
      "image": {"width": 48, "height": 32},
      "camera": {"type": "perspective", "position": [0, 2, 4], "look_at": [0, 0, 0],
                 "up": [0, 1, 0], "fov_y_deg": 40},
      "ambient": [0.1, 0.1, 0.1],
      "lights": [{"type": "point", "position": [1, 2, 1], "intensity": [2, 2, 2],
                  "attenuation": {"model": "inverse_square"}},
                 {"type": "directional", "direction": [-1, -1, 0], "intensity": [0.4, 0.4, 0.4]}],
      "materials": {"m": {"ka": 0.5, "kd": 0.6, "ks": 0.4, "m": 11, "highlight": ")" +
                            highlight + R"("}},
      "objects": [{"shape": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "size": 6, "material": "m"},
                  {"shape": "sphere", "center": [0, 0.6, 0], "radius": 0.6, "material": "m"}]})");
}

}  // namespace

TEST_CASE(
    "blender facts: point energy 4pi^2 Ip, sun strength pi Ip, the falloff mapping for "
    "each attenuation model, the sample offset, pixel centres and orientation, "
    "determinism") {
    const std::string point = R"({"type": "point", "position": [0.4, 1.2, -0.3],
        "intensity": [0.8, 0.8, 0.8], "shadows": false, "attenuation": )";
    std::vector<scene::Scene> scenes = {
        test::make_scene(floor_scene("none", point + R"({"model": "none"}})")),
        test::make_scene(floor_scene("inverse-square", point + R"({"model": "inverse_square"}})")),
        test::make_scene(floor_scene("quadratic", point + R"({"model": "quadratic",
            "c1": 0.3, "c2": 0.2, "c3": 0.1}})")),
        test::make_scene(floor_scene("sun", R"({"type": "directional", "direction": [0, -1, 0],
            "intensity": [0.7, 0.7, 0.7]})")),
    };
    const std::vector<Dot> dots = {{3, 2, {1, 0, 0}}, {20, 5, {0, 1, 0}}, {11, 13, {0, 0, 1}}};
    scenes.push_back(centres_scene(dots));
    // Determinism: the same multi-light specular scene twice, each built from scratch.
    const scene::Scene busy = busy_scene("busy", "phong");
    scenes.push_back(busy);
    scenes.push_back(busy);
    // Rendered once for all sections (Catch enters the test case once per section);
    // last, the inverse-square floor without the sample-offset compensation.
    static const auto r = [&] {
        test::require_blender();
        std::vector<exporters::blender::Export> exports;
        for (const scene::Scene& s : scenes) exports.push_back(exporters::blender::export_scene(s));
        exporters::blender::Export raw = exports[1];
        auto data = nlohmann::json::parse(raw.data_json);
        data["camera"]["shift_x"] = 0.0;
        data["camera"]["shift_y"] = 0.0;
        raw.data_json = data.dump();
        exports.push_back(raw);
        return reference::render_blender_batch(exports, test::blender_test_options());
    }();
    REQUIRE(r.size() == scenes.size() + 1);

    SECTION(
        "a point light of energy 4pi^2 Ip with Light Falloff gives Ip cos f_att(d) for "
        "none, inverse_square and quadratic (min(., 1) included)") {
        for (int k = 0; k < 3; ++k) {
            const double e = point_light_error(r[k].image, scenes[k].lights[0]);
            INFO(scenes[k].name << ": max relative error " << e);
            std::cout << fmt::format("blender fact: point light, {:<15} max relative {:.2e}\n",
                                     scenes[k].name, e);
            CHECK(e < 3e-6);
        }
        // Both regimes of the quadratic model are seen: clamped (c1 + c2 d + c3 d² < 1)
        // below the light at d = 1.2, unclamped at the farthest corner.
        const scene::Attenuation& a = scenes[2].lights[0].attenuation;
        const auto den = [&](double d) { return a.c1 + a.c2 * d + a.c3 * d * d; };
        CHECK(den(1.2) < 1.0);
        CHECK(den((scenes[2].lights[0].position - floor_point(kW - 1, 0)).norm()) > 1.0);
    }
    SECTION(
        "uncompensated, Cycles' sample lands 0.25/511 px right of and above the pixel "
        "centre; the exporter's camera shift puts it back") {
        const scene::Light& l = scenes[1].lights[0];
        const auto error_at = [&](const reference::LinearImage& img, double dx, double dy) {
            double worst = 0;
            for (int j = 0; j < kH; ++j)
                for (int i = 0; i < kW; ++i) {
                    const Vec3 p = floor_point(i, j) + Vec3(dx, 0, dy) * (kHeight / kH);
                    const Vec3 to = l.position - p;
                    const double d = to.norm();
                    const double expect = l.intensity[0] * (to.y() / d) / (d * d);
                    worst = std::max(worst, std::abs(img.at(i, j, 0) - expect) / expect);
                }
            return worst;
        };
        const double off = exporters::blender::kCyclesSampleOffset;
        const reference::LinearImage& raw = r.back().image;  // the export with shift 0
        const double at_centre = error_at(raw, 0, 0), at_offset = error_at(raw, off, -off);
        std::cout << fmt::format(
            "blender fact: sample offset, uncompensated {:.2e} at the centre, "
            "{:.2e} at +0.25/511 px; compensated {:.2e}\n",
            at_centre, at_offset, error_at(r[1].image, 0, 0));
        CHECK(at_offset < 3e-6);
        CHECK(at_centre > 10 * at_offset);
        CHECK(error_at(r[1].image, 0, 0) < 3e-6);
    }
    SECTION("a sun of strength pi Ip gives Ip cos") {
        double worst = 0;
        for (int j = 0; j < kH; ++j)
            for (int i = 0; i < kW; ++i)
                worst = std::max(worst, std::abs(r[3].image.at(i, j, 0) - 0.7) / 0.7);
        std::cout << fmt::format("blender fact: sun, max relative {:.2e}\n", worst);
        CHECK(worst < 1e-6);
    }
    SECTION("rays pass through pixel centres, the field of view is vertical, nothing is mirrored") {
        for (int j = 0; j < 16; ++j)
            for (int i = 0; i < 24; ++i) {
                Color expect = Color::Zero();
                for (const Dot& d : dots)
                    if (d.i == i && d.j == j) expect = d.c;
                INFO("pixel (" << i << ", " << j << ")");
                for (int c = 0; c < 3; ++c)
                    CHECK(std::abs(r[4].image.at(i, j, c) - expect[c]) < 1e-6);
            }
    }
    SECTION("two renders of a multi-light scene are bit-identical, term by term") {
        REQUIRE(r[5].terms.size() == 3);
        REQUIRE(r[6].terms.size() == 3);
        for (std::size_t t = 0; t < 3; ++t) {
            INFO(r[5].terms[t].name);
            CHECK(r[5].terms[t].image.rgb == r[6].terms[t].image.rgb);
        }
        CHECK(r[5].image.rgb == r[6].image.rgb);
        CHECK(r[5].image.max_value() > 0.1f);
    }
}

TEST_CASE(
    "blender fact: two Blender processes render a multi-light specular scene to "
    "bit-identical images") {
    test::require_blender();
    const scene::Scene s = busy_scene("busy2", "blinn");
    const auto e = exporters::blender::export_scene(s);
    const auto a = reference::render_blender(e, test::blender_test_options());
    const auto b = reference::render_blender(e, test::blender_test_options());
    CHECK(a.image.rgb == b.image.rgb);
    CHECK(a.image.max_value() > 0.1f);
}

TEST_CASE(
    "blender fact: one and two Cycles threads render a multi-light specular scene to "
    "bit-identical images (validate gives its Blender batch every core)") {
    test::require_blender();
    const scene::Scene s = busy_scene("busy-threads", "phong");
    const auto e = exporters::blender::export_scene(s);
    auto one = test::blender_test_options(), two = one;
    one.threads = 1, two.threads = 2;
    const auto a = reference::render_blender(e, one);
    const auto b = reference::render_blender(e, two);
    CHECK(a.image.rgb == b.image.rgb);
    REQUIRE(a.terms.size() == b.terms.size());
    for (std::size_t k = 0; k < a.terms.size(); ++k)
        CHECK(a.terms[k].image.rgb == b.terms[k].image.rgb);
    CHECK(a.image.max_value() > 0.1f);
}
