// The per-term diagnosis (issue 16): native's term images sum to its render,
// the term fit names a scaled term, and each catalogue entry names its own
// mistake on a synthetic user image (a native render of the mistaken scene).
#include <fmt/format.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>

#include "renderer/image_io.h"
#include "renderer/render.h"
#include "renderer/terms.h"
#include "scene/loader.h"
#include "tests/support/command.h"
#include "util/image_file.h"
#include "validate/diagnose.h"

using namespace shadecheck;
namespace fs = std::filesystem;

namespace {

scene::Scene small_scene(const std::string& name, int height = 48) {
    scene::Scene s = scene::load_scene(fs::path(SHADECHECK_SCENES) / (name + ".json"));
    if (s.image.height > height) {
        const double f = double(height) / s.image.height;
        s.image.width = std::max(1, int(std::lround(s.image.width * f)));
        s.image.height = height;
    }
    return s;
}

renderer::RenderOptions raytrace() {
    renderer::RenderOptions o;
    o.method = scene::Method::raytrace;
    o.shadows = scene::ShadowMode::ray;
    return o;
}

/// The largest |Σ summed terms − full| / max(|full|, 1e-3) over every value.
double sum_error(const std::vector<renderer::TermImage>& terms, const renderer::Render& full,
                 const std::string& left_out = "") {
    double worst = 0;
    for (std::size_t i = 0; i < full.rgb.size(); ++i) {
        double sum = 0;
        for (const auto& t : terms)
            if (t.summed && t.name != left_out) sum += t.rgb[i];
        worst = std::max(
            worst, std::abs(sum - full.rgb[i]) / std::max(std::abs(double(full.rgb[i])), 1e-3));
    }
    return worst;
}

/// The built-in scenes (scenes/*.json, not the atlas's).
std::vector<std::string> builtin_scenes() {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(SHADECHECK_SCENES))
        if (e.path().extension() == ".json") out.push_back(e.path().stem().string());
    std::sort(out.begin(), out.end());
    return out;
}

validate::Diagnosis diagnose(const scene::Scene& s, const renderer::Render& a,
                             const renderer::Plane& b) {
    static std::vector<float> bv;
    bv.assign(b.begin(), b.end());
    validate::DiagnosisInput in;
    in.scene = &s;
    in.options = raytrace();
    in.a = &a;
    in.b = &bv;
    return validate::diagnose(in);
}

const validate::TermCoefficient* term(const validate::Diagnosis& d, const std::string& name) {
    for (const auto& t : d.terms)
        if (t.term == name) return &t;
    return nullptr;
}

}  // namespace

TEST_CASE("terms: the terms sum to native's render on every built-in scene") {
    const auto scenes = builtin_scenes();
    REQUIRE(scenes.size() >= 20);
    for (const std::string& name : scenes) {
        INFO(name);
        const scene::Scene s = small_scene(name);
        for (const bool traced : {true, false}) {
            INFO((traced ? "raytrace" : "the scene's own method"));
            const renderer::RenderOptions o = traced ? raytrace() : renderer::RenderOptions{};
            const renderer::Render full = renderer::render(s, o);
            const auto terms = renderer::render_terms(s, o, &full);
            CHECK(sum_error(terms, full) <= 1e-6);
            // The check can fail: leaving out the largest summed term breaks the sum.
            std::string largest;
            double most = 0;
            for (const auto& t : terms) {
                double n = 0;
                for (const float v : t.rgb) n += double(v) * v;
                if (t.summed && n > most) most = n, largest = t.name;
            }
            REQUIRE(!largest.empty());
            CHECK(sum_error(terms, full, largest) > 1e-3);
            // The names, in order.
            std::vector<std::string> names;
            for (const auto& t : terms) names.push_back(t.name);
            CHECK(names.front() == "ambient");
            for (std::size_t l = 0; l < s.lights.size(); ++l)
                CHECK(std::count(names.begin(), names.end(),
                                 fmt::format("lights[{}].diffuse", l)) == 1);
            CHECK(std::count(names.begin(), names.end(), "depth_cue") == (s.depth_cue ? 1 : 0));
        }
    }
}

TEST_CASE("terms: lights[k].shadowed is what shadows remove from light k") {
    const scene::Scene s = small_scene("shadow-sphere-on-plane");
    const renderer::Render full = renderer::render(s, raytrace());
    const auto terms = renderer::render_terms(s, raytrace(), &full);
    renderer::RenderOptions none = raytrace();
    none.shadows = scene::ShadowMode::none;
    const renderer::Render unshadowed = renderer::render(s, none);
    double shadowed_sum = 0, worst = 0;
    for (std::size_t i = 0; i < full.rgb.size(); ++i) {
        double sum = 0;
        for (const auto& t : terms) sum += t.rgb[i];  // shadowed included
        for (const auto& t : terms)
            if (!t.summed) shadowed_sum += t.rgb[i];
        worst = std::max(worst, std::abs(sum - unshadowed.rgb[i]) /
                                    std::max(std::abs(double(unshadowed.rgb[i])), 1e-3));
    }
    CHECK(worst <= 1e-6);
    CHECK(shadowed_sum > 1);  // the shadow is there
}

TEST_CASE("terms: render --terms writes each term as three EXR channels") {
    const scene::Scene s = small_scene("shadow-overlapping-lights", 24);
    const renderer::Render full = renderer::render(s, raytrace());
    const auto terms = renderer::render_terms(s, raytrace(), &full);
    const fs::path dir = fs::temp_directory_path() / "shadecheck-diagnose-test";
    fs::create_directories(dir);
    const fs::path file = dir / "terms.exr";
    renderer::write_exr(full, s.name, file, terms);
    auto in = image_file::open(file);
    const auto& ch = in->header().channels;
    for (const auto& t : terms)
        for (const char* c : {".R", ".G", ".B"}) {
            INFO(t.name + c);
            const auto at = std::find(ch.begin(), ch.end(), t.name + c);
            REQUIRE(at != ch.end());
            const std::vector<float> v = in->read(int(at - ch.begin()), 1);
            const std::size_t k = std::string(c) == ".R" ? 0 : std::string(c) == ".G" ? 1 : 2;
            bool same = true;
            for (std::size_t p = 0; p < v.size(); ++p) same &= v[p] == t.rgb[3 * p + k];
            CHECK(same);
        }
    CHECK(std::find(ch.begin(), ch.end(), "lights[1].specular.G") != ch.end());
}

TEST_CASE("terms: shadecheck render --terms adds the term channels, and only with the flag") {
    const fs::path dir = test::scratch_dir("diagnose-render-terms");
    const std::string scene = (fs::path(SHADECHECK_SCENES) / "depth-cue.json").string();
    for (const bool terms : {true, false}) {
        const fs::path out = dir / (terms ? "terms.exr" : "plain.exr");
        const test::CommandResult r = test::run_program(
            SHADECHECK_BINARY,
            fmt::format("render '{}' -o '{}' -q{}", scene, out.string(), terms ? " --terms" : ""),
            dir);
        INFO(r.err);
        REQUIRE(r.exit_code == 0);
        const auto ch = image_file::open(out)->header().channels;
        const auto has = [&](const char* c) {
            return std::find(ch.begin(), ch.end(), c) != ch.end();
        };
        CHECK(has("R"));
        CHECK(has("objectId"));
        CHECK(has("ambient.R") == terms);
        CHECK(has("lights[0].specular.B") == terms);
        CHECK(has("depth_cue.G") == terms);
        CHECK(ch.size() == (terms ? 8u + 3u * 4u : 8u));
    }
}

TEST_CASE("diagnosis: the fit names one light's specular term scaled by 1.94") {
    const scene::Scene s = small_scene("phong-m3");
    const renderer::Render a = renderer::render(s, raytrace());
    scene::Scene wrong = s;
    for (auto& m : wrong.materials) m.ks *= 1.94;
    const renderer::Render b = renderer::render(wrong, raytrace());
    const validate::Diagnosis d = diagnose(s, a, b.rgb);
    INFO(validate::summary_line(d));
    REQUIRE(d.terms.size() == 1);
    CHECK(d.terms[0].term == "lights[0].specular");
    CHECK(d.terms[0].coefficient == Approx(1.94).epsilon(1e-4));
    CHECK(d.explained > 0.9999);
    CHECK(validate::summary_line(d).find("lights[0].specular × 1.94 (expected 1)") !=
          std::string::npos);
    // The same image is no diagnosis: nothing differs.
    const validate::Diagnosis none = diagnose(s, a, a.rgb);
    CHECK(none.terms.empty());
    CHECK(!none.cause);
}

TEST_CASE("diagnosis: the fit names a second light that adds nothing, and only it") {
    const scene::Scene s = small_scene("shadow-overlapping-lights");
    REQUIRE(s.lights.size() >= 2);
    const renderer::Render a = renderer::render(s, raytrace());
    scene::Scene wrong = s;
    wrong.lights[1].intensity = Color::Zero();
    const renderer::Render b = renderer::render(wrong, raytrace());
    const validate::Diagnosis d = diagnose(s, a, b.rgb);
    INFO(validate::summary_line(d));
    REQUIRE(term(d, "lights[1].diffuse"));
    CHECK(term(d, "lights[1].diffuse")->coefficient == Approx(0).margin(1e-4));
    CHECK(!term(d, "lights[0].diffuse"));
    CHECK(d.explained > 0.9999);
    REQUIRE(d.cause);
    CHECK(d.cause->entry.id == "second-light-ignored");
}

namespace {

struct Planted {
    const char* id;
    const char* scene;
};

renderer::Plane render_rgb(const scene::Scene& s, bool past_lights = false) {
    renderer::RenderOptions o = raytrace();
    o.shadow_rays_past_lights = past_lights;
    return renderer::render(s, o).rgb;
}

/// The user's image with mistake `id`: a native render of the scene with the
/// mistake made, another way than the catalogue's hypothesis where one exists.
renderer::Plane planted_image(const std::string& id, scene::Scene s) {
    if (id == "inverse-distance")
        // 1/d as quadratic c2 = 1: the clamp cannot act where d ≥ 1 (the
        // scene's surfaces are farther than 1 from its light).
        for (auto& l : s.lights) l.attenuation = {scene::AttenuationModel::quadratic, 0, 1, 0};
    if (id == "no-attenuation-clamp")
        for (auto& l : s.lights) {
            auto& a = l.attenuation;
            a.c1 *= 1e6, a.c2 *= 1e6, a.c3 *= 1e6;
            l.intensity *= 1e6;
        }
    if (id == "swapped-highlights")
        for (auto& m : s.materials)
            m.highlight = m.highlight == scene::Highlight::blinn ? scene::Highlight::phong
                                                                 : scene::Highlight::blinn;
    if (id == "ambient-with-kd")
        for (auto& m : s.materials) m.ka = m.kd;
    if (id == "specular-object-colour")
        for (auto& m : s.materials) m.Os = m.Od;
    if (id == "flipped-light-direction")
        for (auto& l : s.lights)
            if (l.type == scene::LightType::directional) l.direction = -l.direction;
    if (id == "specular-double")
        for (auto& m : s.materials) m.ks *= 2;
    if (id == "second-light-ignored") s.lights[1].intensity = Color::Zero();
    if (id == "unnormalised-half-vector") {
        // Directional lights and an orthographic camera: L and V are the same
        // at every pixel, so |L + V|^m is one factor of ks per light (one light here).
        REQUIRE(s.camera.type == scene::CameraType::orthographic);
        REQUIRE(s.lights.size() == 1);
        REQUIRE(s.lights[0].type == scene::LightType::directional);
        const Vec3 V = (s.camera.position - s.camera.look_at).normalized();
        const Vec3 L = -s.lights[0].direction;
        for (auto& m : s.materials)
            if (m.highlight == scene::Highlight::blinn) m.ks *= std::pow((L + V).norm(), m.m);
    }
    if (id == "gouraud-screen-space") {
        renderer::RenderOptions o = raytrace();
        o.gouraud_interpolation = renderer::GouraudInterpolation::screen;
        return renderer::render(s, o).rgb;
    }
    return render_rgb(s, id == "shadow-past-light");
}

}  // namespace

/// Each mistake on a scene that exercises it alone, and on the classroom,
/// where every light type, both highlights and ambient light meet.
const std::vector<Planted>& synthetic() {
    static const std::vector<Planted> planted = {
        {"inverse-distance", "attenuation-inverse-square"},
        {"no-attenuation-clamp", "attenuation-quadratic-clamp"},
        {"swapped-highlights", "phong-m3"},
        {"ambient-with-kd", "phong-m3"},
        {"specular-object-colour", "specular-coloured"},
        {"flipped-light-direction", "blinn-at-infinity"},
        {"unnormalised-half-vector", "blinn-at-infinity"},
        {"shadow-past-light", "shadow-occluder-beyond-light"},
        {"specular-double", "phong-m3"},
        {"gouraud-screen-space", "tessellated-sphere-gouraud"},
        {"second-light-ignored", "shadow-overlapping-lights"},
        {"swapped-highlights", "classroom"},
        {"ambient-with-kd", "classroom"},
        {"specular-object-colour", "classroom"},
        {"flipped-light-direction", "classroom"},
        {"specular-double", "classroom"},
        {"second-light-ignored", "classroom"},
    };
    return planted;
}

TEST_CASE("diagnosis: each catalogue entry names its own mistake on a synthetic image") {
    for (const Planted& p : synthetic()) {
        INFO(p.id << " on " << p.scene);
        const scene::Scene s = small_scene(p.scene);
        const renderer::Render a = renderer::render(s, raytrace());
        const validate::Diagnosis d = diagnose(s, a, planted_image(p.id, s));
        INFO(validate::summary_line(d));
        REQUIRE(d.cause);
        CHECK(d.cause->entry.id == p.id);
        CHECK(d.cause->share > 0.99);
        // Named alone: the runner-up explains clearly less.
        if (d.hypotheses.size() > 1) CHECK(d.hypotheses[1].share < d.cause->share - 0.05);
    }
}

// The measurements behind kCauseShare (docs/your-renderer.md, "When a comparison fails"): run by
// hand with `diagnose_tests [.measure]`.
TEST_CASE("diagnosis: shares of the planted mistake and of the best other entry", "[.measure]") {
    for (const Planted& p : synthetic()) {
        const scene::Scene s = small_scene(p.scene);
        const renderer::Render a = renderer::render(s, raytrace());
        const validate::Diagnosis d = diagnose(s, a, planted_image(p.id, s));
        double own = -1, other = -std::numeric_limits<double>::infinity();
        std::string other_id;
        for (const auto& h : d.hypotheses)
            if (h.entry.id == p.id)
                own = h.share;
            else if (h.share > other)
                other = h.share, other_id = h.entry.id;
        fmt::print("| `{}` | {} | {:.4f} | {:.4f} ({}) | {:.4f} |\n", p.id, p.scene, own, other,
                   other_id, d.explained);
    }
}

TEST_CASE("terms: the largest sum error over the built-in scenes", "[.measure]") {
    double worst = 0;
    std::string at;
    for (const std::string& name : builtin_scenes()) {
        const scene::Scene s = small_scene(name);
        for (const bool traced : {true, false}) {
            const renderer::RenderOptions o = traced ? raytrace() : renderer::RenderOptions{};
            const renderer::Render full = renderer::render(s, o);
            const double e = sum_error(renderer::render_terms(s, o, &full), full);
            if (e > worst) worst = e, at = name + (traced ? " (raytrace)" : " (its own method)");
        }
    }
    fmt::print("largest relative sum error {:.3g} on {}\n", worst, at);
}

TEST_CASE(
    "diagnosis: a mistake beside a small difference is still named and two mistakes are not") {
    const scene::Scene s = small_scene("classroom");
    const renderer::Render a = renderer::render(s, raytrace());
    // ambient-with-kd, with the specular terms 5% too strong as well.
    scene::Scene near = s;
    for (auto& m : near.materials) m.ka = m.kd, m.ks *= 1.05;
    const validate::Diagnosis d1 = diagnose(s, a, render_rgb(near));
    INFO(validate::summary_line(d1));
    REQUIRE(d1.cause);
    CHECK(d1.cause->entry.id == "ambient-with-kd");
    CHECK(d1.cause->share < 1);
    // Two mistakes of similar size: neither explains 90%, so no cause; the
    // summary names the best and its share.
    // ambient-with-kd and swapped-highlights together on the classroom: 0.78
    // for the better of the two (the "[.measure]" case below prints each pair).
    scene::Scene two = s;
    for (auto& m : two.materials) {
        m.ka = m.kd;
        m.highlight = m.highlight == scene::Highlight::blinn ? scene::Highlight::phong
                                                             : scene::Highlight::blinn;
    }
    const validate::Diagnosis d2 = diagnose(s, a, render_rgb(two));
    INFO(validate::summary_line(d2));
    CHECK(!d2.cause);
    CHECK_THAT(validate::summary_line(d2), Catch::Contains("no catalogued mistake explains it"));
}

TEST_CASE("diagnosis: two mistakes at once and the best share", "[.measure]") {
    const std::vector<std::string> ids = {"swapped-highlights",     "ambient-with-kd",
                                          "specular-object-colour", "flipped-light-direction",
                                          "specular-double",        "second-light-ignored"};
    for (const char* name : {"classroom", "phong-m3", "shadow-overlapping-lights"}) {
        const scene::Scene s = small_scene(name);
        const renderer::Render a = renderer::render(s, raytrace());
        for (std::size_t i = 0; i < ids.size(); ++i)
            for (std::size_t j = i + 1; j < ids.size(); ++j) {
                // Both mistakes: each one's change added (the mistakes touch different terms).
                const renderer::Plane hi = planted_image(ids[i], s), hj = planted_image(ids[j], s);
                renderer::Plane b = a.rgb;
                for (std::size_t k = 0; k < b.size(); ++k) b[k] = hi[k] + hj[k] - a.rgb[k];
                const validate::Diagnosis d = diagnose(s, a, b);
                if (d.hypotheses.empty()) continue;
                fmt::print("{} + {} on {}: best {} {:.3f}\n", ids[i], ids[j], name,
                           d.hypotheses[0].entry.id, d.hypotheses[0].share);
            }
    }
}
