// The facts the GL mapping relies on (docs/gl.md), each against a closed form
// computed here, pixel by pixel, independently of the native renderer: the
// camera and pixel-centre convention, perspective-correct per-vertex colours,
// two-sided lighting, the local viewer, attenuation, unclamped colours (and
// that the compatibility profile does clamp vertex colours by default), more
// than 8 lights, the provoking vertex of GL_FLAT, the depth cue through the
// depth pass, the background and the object ids.
#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>

#include "tests/gl/gl_support.h"

namespace shadecheck::test {
namespace {

/// A 3 × 2 quad in the plane z = 0, two triangles, normals tilted strongly
/// across it (so that colours change fast: a quarter-pixel shift shows), seen
/// obliquely from `eye`, Blinn material, no shadows.
scene::Scene quad_scene(const Vec3& eye, bool ortho = false,
                        scene::Shading shading = scene::Shading::gouraud) {
    scene::Scene s;
    s.name = "gl-quad";
    s.image = {64, 48};
    s.camera.type = ortho ? scene::CameraType::orthographic : scene::CameraType::perspective;
    s.camera.position = eye;
    s.camera.look_at = {0.1, -0.05, 0};
    s.camera.fov_y_deg = 38;
    s.camera.height = 2.6;
    s.ambient = {0.1, 0.2, 0.3};
    s.render.shadows = scene::ShadowMode::none;
    scene::Material m;
    m.ka = 0.5, m.kd = 0.7, m.ks = 0.4, m.m = 12;
    m.Od = {0.9, 0.6, 0.3};
    m.Os = {1, 0.8, 0.5};
    m.highlight = scene::Highlight::blinn;
    s.materials.push_back(m);
    scene::Light p;
    p.type = scene::LightType::point;
    p.position = {2, 3, 2.5};
    p.intensity = {14, 12, 10};
    p.shadows = false;
    p.attenuation.model = scene::AttenuationModel::inverse_square;
    s.lights.push_back(p);
    scene::Light d;
    d.type = scene::LightType::directional;
    d.direction = Vec3(0.3, -0.2, -1).normalized();
    d.intensity = {0.3, 0.4, 0.5};
    d.shadows = false;
    s.lights.push_back(d);
    scene::Object o;
    o.shape = scene::MeshFile{};
    o.shading = shading;
    scene::TriangleMesh& mesh = o.mesh;
    mesh.positions = {{-1.5, -1, 0}, {1.5, -1, 0}, {1.5, 1, 0}, {-1.5, 1, 0}};
    for (const Vec3& q : mesh.positions)
        mesh.normals.push_back(Vec3(0.45 * q.x(), -0.5 * q.y(), 1).normalized());
    mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
    s.objects.push_back(o);
    return s;
}

/// The camera of docs/design.md, written out again.
struct Camera {
    Vec3 eye, f, r, u;
    double hw, hh;
    bool ortho;
    int W, H;
    explicit Camera(const scene::Scene& s)
        : eye(s.camera.position), W(s.image.width), H(s.image.height) {
        f = (s.camera.look_at - eye).normalized();
        r = f.cross(s.camera.up).normalized();
        u = r.cross(f);
        ortho = s.camera.type == scene::CameraType::orthographic;
        hh = ortho ? 0.5 * s.camera.height
                   : std::tan(0.5 * s.camera.fov_y_deg * std::numbers::pi / 180);
        hw = hh * W / H;
    }
    /// Where the ray through raster position (x, y) meets z = 0.
    Vec3 hit(double x, double y) const {
        const double sx = (2 * x / W - 1) * hw, sy = (1 - 2 * y / H) * hh;
        const Vec3 o = ortho ? Vec3(eye + sx * r + sy * u) : eye;
        const Vec3 d = ortho ? f : Vec3((f + sx * r + sy * u).normalized());
        return o - (o.z() / d.z()) * d;
    }
    Vec3 to_viewer(const Vec3& P) const { return ortho ? Vec3(-f) : Vec3((eye - P).normalized()); }
};

/// GL's (and the seed's Blinn) equation at one point, per channel.
Color closed_form(const scene::Scene& s, const Camera& cam, const Vec3& P, const Vec3& N) {
    const scene::Material& m = s.materials[0];
    Color I = s.ambient * m.ka * m.Od;
    const Vec3 V = cam.to_viewer(P);
    for (const scene::Light& l : s.lights) {
        Vec3 L;
        double att = 1;
        if (l.type == scene::LightType::directional) {
            L = -l.direction;
        } else {
            const double d = (l.position - P).norm();
            L = (l.position - P) / d;
            if (l.attenuation.model == scene::AttenuationModel::inverse_square) att = 1 / (d * d);
            if (l.attenuation.model == scene::AttenuationModel::quadratic)
                att = 1 / (l.attenuation.c1 + l.attenuation.c2 * d + l.attenuation.c3 * d * d);
        }
        const double nl = N.dot(L);
        if (nl <= 0) continue;
        const double nh = std::max(0.0, N.dot((L + V).normalized()));
        I += att * l.intensity * (m.kd * m.Od * nl + m.ks * m.Os * std::pow(nh, m.m));
    }
    return I;
}

/// Barycentrics of P (in z = 0) in triangle t of the quad.
std::array<double, 3> barycentric(const scene::TriangleMesh& mesh, int t, const Vec3& P) {
    const auto& tri = mesh.triangles[std::size_t(t)];
    const Vec3 &a = mesh.positions[tri[0]], &b = mesh.positions[tri[1]],
               &c = mesh.positions[tri[2]];
    const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
    const double b1 = ((P.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (P.y() - a.y())) / det;
    const double b2 = ((b.x() - a.x()) * (P.y() - a.y()) - (P.x() - a.x()) * (b.y() - a.y())) / det;
    return {1 - b1 - b2, b1, b2};
}

struct Expected {
    bool inside = false, outside = false;  ///< by a margin (edges are neither)
    Color rgb = Color::Zero();
};

/// The closed-form pixel at raster position (x, y): Gouraud interpolates the
/// vertex colours with the hit point's barycentrics (perspective-correct);
/// flat takes the last vertex's colour with the face normal; the seen side's
/// normals (Ng·V < 0: negated).
Expected expected_at(const scene::Scene& s, const Camera& cam, double x, double y) {
    const scene::TriangleMesh& mesh = s.objects[0].mesh;
    const bool flat = s.objects[0].shading == scene::Shading::flat;
    const Vec3 P = cam.hit(x, y);
    Expected e;
    e.outside = std::abs(P.x()) > 1.5 + 0.05 || std::abs(P.y()) > 1 + 0.05;
    for (int t = 0; t < 2; ++t) {
        const auto b = barycentric(mesh, t, P);
        if (std::min({b[0], b[1], b[2]}) < 0.03) continue;
        e.inside = true;
        const auto& tri = mesh.triangles[std::size_t(t)];
        const Vec3 Ng = Vec3::UnitZ();
        const double side = Ng.dot(cam.to_viewer(P)) < 0 ? -1 : 1;
        if (flat) {
            e.rgb = closed_form(s, cam, mesh.positions[tri[2]], side * Ng);
        } else {
            for (int k = 0; k < 3; ++k)
                e.rgb +=
                    b[std::size_t(k)] * closed_form(s, cam, mesh.positions[tri[std::size_t(k)]],
                                                    side * mesh.normals[tri[std::size_t(k)]]);
        }
    }
    return e;
}

Color pixel(const reference::LinearImage& img, int i, int j) {
    return {img.at(i, j, 0), img.at(i, j, 1), img.at(i, j, 2)};
}

/// Every pixel inside the quad (by a margin) equals the closed form to
/// `tolerance`·max(1, value); returns how many were checked. Also proves that
/// the check would see a quarter-pixel shift of the camera.
int check_closed_form(const scene::Scene& s, const reference::GlResult& r, double tolerance,
                      bool varies = true) {
    const Camera cam(s);
    int checked = 0;
    double worst = 0, shift_effect = 0;
    for (int j = 0; j < s.image.height; ++j)
        for (int i = 0; i < s.image.width; ++i) {
            const Expected e = expected_at(s, cam, i + 0.5, j + 0.5);
            if (!e.inside) continue;
            const Expected shifted = expected_at(s, cam, i + 0.75, j + 0.5);
            if (shifted.inside)
                shift_effect = std::max(shift_effect, (shifted.rgb - e.rgb).abs().maxCoeff());
            const Color gl = pixel(r.image, i, j);
            const double err = ((gl - e.rgb).abs() / e.rgb.abs().max(1.0)).maxCoeff();
            worst = std::max(worst, err);
            if (err > tolerance)
                FAIL_CHECK(
                    fmt::format("pixel ({}, {}): GL ({}, {}, {}) against the closed form "
                                "({}, {}, {})",
                                i, j, gl.x(), gl.y(), gl.z(), e.rgb.x(), e.rgb.y(), e.rgb.z()));
            ++checked;
        }
    INFO("worst relative error " << worst << ", a quarter-pixel shift changes up to "
                                 << shift_effect);
    if (varies) CHECK(shift_effect > 100 * tolerance);
    CHECK(checked > 300);
    return checked;
}

constexpr double kTolerance = 2e-6;

TEST_CASE(
    "gl facts: Gouraud pixels are the perspective-correct interpolation of the vertex "
    "colours, at native's pixel centres") {
    const scene::Scene s = quad_scene({0.4, 2.2, 4.5});
    const auto r = render_gl(s);
    check_closed_form(s, r, kTolerance);
    REQUIRE(r.renderer.find("llvmpipe") != std::string::npos);
}

TEST_CASE(
    "gl facts: an orthographic camera (no local viewer) and the back side (two-sided "
    "lighting with the seen side's normals negated)") {
    SECTION("orthographic, front") {
        const scene::Scene s = quad_scene({0.4, 2.2, 4.5}, true);
        check_closed_form(s, render_gl(s), kTolerance);
    }
    SECTION("perspective, back") {
        const scene::Scene s = quad_scene({-0.3, 1.9, -4.2});
        check_closed_form(s, render_gl(s), kTolerance);
    }
}

TEST_CASE(
    "gl facts: colours above 1 come back unclamped, and the compatibility profile's default "
    "clamps vertex colours to [0, 1]") {
    scene::Scene s = quad_scene({0.4, 2.2, 4.5});
    s.lights[1].intensity = {6, 5, 4};  // the directional light alone lifts every vertex above 1
    const auto r = render_gl(s);
    check_closed_form(s, r, kTolerance);
    CHECK(r.image.max_value() > 2.0f);
    reference::GlOptions o = gl_test_options();
    o.default_clamping = true;
    const auto clamped = render_gl(s, {}, o);
    // GL_CLAMP_VERTEX_COLOR defaults to GL_TRUE: each vertex colour is clamped
    // to 1 before interpolation, so the whole quad is exactly 1 where every
    // vertex is above 1, never more.
    REQUIRE(clamped.passes.size() == 1);
    float most = 0;
    for (float v : clamped.passes[0].rgb) most = std::max(most, v);
    CHECK(most == 1.0f);
}

TEST_CASE("gl facts: more than 8 lights are drawn in additive passes of 8") {
    scene::Scene s = quad_scene({0.4, 2.2, 4.5});
    for (int k = 0; k < 9; ++k) {
        scene::Light l = s.lights[0];
        l.position = {-2 + 0.5 * k, 1 + 0.3 * k, 1.5 + 0.2 * (k % 3)};
        l.intensity = {0.5 + 0.1 * k, 0.6, 0.7 - 0.05 * k};
        l.attenuation = {scene::AttenuationModel::quadratic, 1, 0.2, 0.05};
        s.lights.push_back(l);
    }
    REQUIRE(s.lights.size() == 11);
    const auto r = render_gl(s);
    CHECK(r.passes.size() == 2);
    check_closed_form(s, r, kTolerance);
}

TEST_CASE(
    "gl facts: GL_FLAT takes the provoking (last) vertex's colour, lit there with the face "
    "normal, not the centroid's") {
    const scene::Scene s = quad_scene({0.4, 2.2, 4.5}, false, scene::Shading::flat);
    const auto r = render_gl(s);
    check_closed_form(s, r, kTolerance, false);  // one colour per face: no gradient to shift
    // And the centroid's colour (native flat) is measurably different here.
    const Camera cam(s);
    const auto& mesh = s.objects[0].mesh;
    const auto& tri = mesh.triangles[0];
    const Vec3 c = (mesh.positions[tri[0]] + mesh.positions[tri[1]] + mesh.positions[tri[2]]) / 3;
    const Color at_centroid = closed_form(s, cam, c, Vec3::UnitZ());
    const Color at_last = closed_form(s, cam, mesh.positions[tri[2]], Vec3::UnitZ());
    CHECK((at_centroid - at_last).abs().maxCoeff() > 1e-2);
}

TEST_CASE(
    "gl facts: the depth cue from GL's linear fog at GL's interpolated depth, s_near and s_far "
    "both inside "
    "(0, 1), with the background and the object ids") {
    scene::Scene s = quad_scene({0.4, 2.2, 4.5});
    // near and far inside the quad's depth range, so both clamps act.
    const Camera frame(s);
    double lo = 1e9, hi = 0;
    for (const Vec3& q : s.objects[0].mesh.positions) {
        lo = std::min(lo, (q - frame.eye).dot(frame.f));
        hi = std::max(hi, (q - frame.eye).dot(frame.f));
    }
    s.depth_cue =
        scene::DepthCue{lo + 0.2 * (hi - lo), hi - 0.2 * (hi - lo), 0.9, 0.2, {0.2, 0.3, 0.4}};
    s.background = {0.05, 0.1, 0.15};
    s.image = {64, 64};
    s.camera.fov_y_deg = 50;  // some background around the quad
    const auto r = render_gl(s);
    const Camera cam(s);
    int inside = 0, outside = 0, cued_low = 0, cued_high = 0;
    for (int j = 0; j < s.image.height; ++j)
        for (int i = 0; i < s.image.width; ++i) {
            const Expected e = expected_at(s, cam, i + 0.5, j + 0.5);
            const float id =
                r.object_id[std::size_t(j) * std::size_t(s.image.width) + std::size_t(i)];
            const Color gl = pixel(r.image, i, j);
            if (e.outside) {
                ++outside;
                CHECK(id == 0.0f);
                CHECK((gl - s.background).abs().maxCoeff() < 1e-7);
            }
            if (!e.inside) continue;
            ++inside;
            CHECK(id == 1.0f);
            const Vec3 P = cam.hit(i + 0.5, j + 0.5);
            const double z = (P - cam.eye).dot(cam.f);
            const auto& q = *s.depth_cue;
            const double t = std::clamp((z - q.near) / (q.far - q.near), 0.0, 1.0);
            cued_low += t == 0, cued_high += t == 1;
            const double sc = q.s_near + t * (q.s_far - q.s_near);
            const Color want = sc * e.rgb + (1 - sc) * q.color;
            const double err = ((gl - want).abs() / want.abs().max(1.0)).maxCoeff();
            if (err > kTolerance)
                FAIL_CHECK(fmt::format("pixel ({}, {}) at depth {}: GL {} against {}", i, j, z,
                                       gl.x(), want.x()));
        }
    CHECK(inside > 300);
    CHECK(outside > 100);
    CHECK(cued_low > 0);   // the quad reaches in front of near ...
    CHECK(cued_high > 0);  // ... and beyond far
}

TEST_CASE("gl facts: the EXR has R, G, B and objectId, and the fidelity table lies beside it") {
    const scene::Scene s = quad_scene({0.4, 2.2, 4.5});
    const auto r = render_gl(s);
    const auto dir =
        std::filesystem::temp_directory_path() / fmt::format("shadecheck-gl-exr-{}", ::getpid());
    std::filesystem::create_directories(dir);
    reference::write_gl_result(r, s.name, dir / "out.exr");
    auto in = OIIO::ImageInput::open((dir / "out.exr").string());
    REQUIRE(in);
    const OIIO::ImageSpec spec = in->spec();
    CHECK(spec.channelnames == std::vector<std::string>{"R", "G", "B", "objectId"});
    std::vector<float> px(4 * std::size_t(spec.width) * std::size_t(spec.height));
    REQUIRE(in->read_image(OIIO::TypeDesc::FLOAT, px.data()));
    const std::size_t centre = std::size_t(24 * 64 + 32);
    CHECK(px[4 * centre + 3] == r.object_id[centre]);
    CHECK(px[4 * centre] == r.image.rgb[3 * centre]);
    CHECK(std::filesystem::is_regular_file(dir / "out.fidelity.json"));
    std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace shadecheck::test

namespace shadecheck::test {
namespace {

/// The interior pixels of object 0 in a native render.
std::vector<bool> interior_of_quad(const renderer::Render& native) {
    std::vector<bool> m = interior_mask(native);
    for (std::size_t p = 0; p < m.size(); ++p) m[p] = m[p] && native.object_id[p] == 1.0f;
    return m;
}

const exporters::FidelityEntry* row(const reference::GlResult& r, const std::string& feature) {
    for (const auto& e : r.fidelity.entries)
        if (e.feature == feature) return &e;
    return nullptr;
}

TEST_CASE(
    "gl rows: quadratic attenuation whose clamp acts at a vertex stays within its "
    "relative bound, and the bound is not loose") {
    scene::Scene s = quad_scene({0.4, 2.2, 4.5});
    s.lights[0].position = {1.4, 0.9, 0.4};  // 0.42 from the corner (1.5, 1, 0): the clamp acts
    s.lights[0].intensity = {0.6, 0.5, 0.4};
    s.lights[1].intensity = {0.02, 0.02, 0.02};
    s.ambient = {0.01, 0.01, 0.01};
    s.lights[0].attenuation = {scene::AttenuationModel::quadratic, 0.3, 0, 0.8};
    const auto r = render_gl(s);
    check_closed_form(s, r, kTolerance);  // GL has no clamp: the closed form has none either
    const auto* a = row(r, "attenuation.quadratic");
    REQUIRE(a);
    REQUIRE(a->status == exporters::Fidelity::approximate);
    const renderer::Render native = render_native(s, std::nullopt, scene::Method::raytrace);
    const Error2 e = measure(native, r.image, interior_of_quad(native));
    std::cout << fmt::format(
        "gl rows: attenuation.quadratic clamp: measured {:.3g} relative, "
        "bound {:.3g}\n",
        e.relative, a->bound->value);
    CHECK(e.relative <= a->bound->value);
    CHECK(e.relative > a->bound->value / 3);
}

TEST_CASE("gl rows: flat shading with directional lights and an orthographic camera is exact") {
    scene::Scene s = quad_scene({0.4, 2.2, 4.5}, true, scene::Shading::flat);
    s.lights.erase(s.lights.begin());  // the directional light alone
    const auto r = render_gl(s);
    const auto* f = row(r, "shading.flat");
    REQUIRE(f);
    CHECK(f->status == exporters::Fidelity::exact);
    const renderer::Render native = render_native(s, std::nullopt, scene::Method::raytrace);
    const Error2 e = measure(native, r.image, interior_of_quad(native));
    CHECK(e.pixels > 300);
    CHECK(e.relative <= exporters::gl::kFloatResidual);
}

}  // namespace
}  // namespace shadecheck::test
