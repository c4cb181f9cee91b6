// The diagnosis against a real user's renderer: the example renderer
// (examples/minimal-renderer) with each of its planted mistakes, on a scene
// that exercises it. The diagnosis must name that mistake as the cause, and
// the renderer without a plant must agree with native within the protocol's
// bound (it passes, so it gets no diagnosis).
#include <fmt/format.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "renderer/render.h"
#include "scene/loader.h"
#include "tests/support/command.h"
#include "tests/support/interior.h"
#include "tests/validate/subject_support.h"
#include "util/image_file.h"
#include "validate/diagnose.h"
#include "validate/records.h"
#include "validate/validate.h"

using namespace shadecheck;
namespace fs = std::filesystem;

namespace {

/// The protocol's bound without a fidelity row: 2e-5 absolute and relative.
constexpr double kBound = 2e-5;

/// The scene at `height` rows (as validate's --max-height), written beside the test's scratch.
fs::path small_copy(const std::string& name, int height) {
    auto doc = nlohmann::json::parse(test::slurp(fs::path(SHADECHECK_SCENES) / (name + ".json")));
    const int h = doc["image"]["height"], w = doc["image"]["width"];
    if (h > height) {
        doc["image"]["width"] = std::max(1, int(std::lround(w * double(height) / h)));
        doc["image"]["height"] = height;
    }
    const fs::path out = test::scratch_dir("diagnose-examples") / (name + ".json");
    std::ofstream(out) << doc.dump(2);
    return out;
}

struct Image {
    std::vector<float> rgb, ids;
};

Image run_minimal(const fs::path& scene, const std::string& plant) {
    const fs::path dir = test::scratch_dir("diagnose-examples");
    const fs::path out =
        dir / (scene.stem().string() + "." + (plant.empty() ? "ok" : plant) + ".exr");
    fs::remove(out);
    const std::string args = fmt::format(
        "{}'{}' '{}'", plant.empty() ? "" : "--plant " + plant + " ", scene.string(), out.string());
    const test::CommandResult r = test::run_program(MINIMAL_RENDERER, args, dir);
    INFO("minimal-renderer " << args << "\nstderr: " << r.err);
    REQUIRE(r.exit_code == 0);
    auto in = image_file::open(out);
    const auto& ch = in->header().channels;
    const auto id = std::find(ch.begin(), ch.end(), "objectId");
    REQUIRE(id != ch.end());
    return {in->read(0, 3), in->read(int(id - ch.begin()), 1)};
}

struct Case {
    const char* id;
    const char* scene;
};

/// Each plant on a scene that exercises it (the example renderer's own test
/// uses the same ones to show that the plant changes the image).
constexpr Case kCases[] = {
    {"inverse-distance", "attenuation-inverse-square"},
    {"no-attenuation-clamp", "attenuation-quadratic-clamp"},
    {"unnormalised-half-vector", "blinn-at-infinity"},
    {"swapped-highlights", "phong-m11"},
    {"ambient-with-kd", "ambient-only"},
    {"specular-object-colour", "specular-coloured"},
    {"flipped-light-direction", "blinn-at-infinity"},
    {"shadow-past-light", "shadow-occluder-beyond-light"},
    {"gouraud-screen-space", "tessellated-sphere-gouraud"},
    {"specular-double", "phong-m11"},
    {"second-light-ignored", "coloured-lights"},
};

struct Outcome {
    validate::Diagnosis planted, unplanted;
    double unplanted_abs = 0, unplanted_rel = 0;  ///< the unplanted image against native, interior
};

Outcome diagnose_case(const Case& c, int height) {
    const fs::path file = small_copy(c.scene, height);
    const scene::Scene s = scene::load_scene(file);
    renderer::RenderOptions o;
    o.method = scene::Method::raytrace;
    o.shadows =
        s.render.shadows == scene::ShadowMode::map ? scene::ShadowMode::ray : s.render.shadows;
    const renderer::Render a = renderer::render(s, o);
    const Image good = run_minimal(file, ""), bad = run_minimal(file, c.id);
    // Interior: object pixels whose 3×3 neighbourhood shows the same object in
    // native, and the same object in the user's image.
    validate::DiagnosisInput in;
    in.scene = &s;
    in.options = o;
    in.a = &a;
    in.interior.resize(a.object_id.size());
    for (int j = 0; j < a.height; ++j)
        for (int i = 0; i < a.width; ++i) {
            const std::size_t p = std::size_t(j) * std::size_t(a.width) + std::size_t(i);
            in.interior[p] = a.object_id[p] > 0 && good.ids[p] == a.object_id[p] &&
                             test::same_object_around(a.object_id, a.width, a.height, i, j);
        }
    Outcome out;
    in.b = &bad.rgb;
    out.planted = validate::diagnose(in);
    in.b = &good.rgb;
    out.unplanted = validate::diagnose(in);
    for (std::size_t p = 0; p < in.interior.size(); ++p)
        if (in.interior[p])
            for (std::size_t k = 3 * p; k < 3 * p + 3; ++k) {
                const double d = std::abs(double(good.rgb[k]) - a.rgb[k]);
                out.unplanted_abs = std::max(out.unplanted_abs, d);
                out.unplanted_rel =
                    std::max(out.unplanted_rel, d / std::max(std::abs(double(a.rgb[k])), 0.01));
            }
    return out;
}

}  // namespace

TEST_CASE("diagnosis: each mistake planted in the example renderer is named as the cause") {
    for (const Case& c : kCases) {
        INFO("--plant " << c.id << " on " << c.scene);
        const Outcome o = diagnose_case(c, 96);
        const std::string line = validate::summary_line(o.planted);
        INFO(line);
        std::cout << fmt::format("diagnose examples: --plant {} on {}: {}\n", c.id, c.scene, line);
        REQUIRE(o.planted.cause);
        CHECK(o.planted.cause->entry.id == c.id);
        // The unplanted renderer passes: within the protocol's bound on the
        // interior, and no catalogued mistake explains its float noise.
        CHECK(o.unplanted_abs <= kBound);
        CHECK(!o.unplanted.cause);
        if (std::string(c.id) == "specular-double")
            for (const auto& t : o.planted.terms)
                if (t.term.find(".specular") != std::string::npos)
                    CHECK(t.coefficient == Approx(2).epsilon(1e-3));
        if (std::string(c.id) == "second-light-ignored") {
            bool named = false;
            for (const auto& t : o.planted.terms)
                named |= t.term == "lights[1].diffuse" && std::abs(t.coefficient) < 1e-3;
            CHECK(named);
        }
    }
}

// The measurements behind kCauseShare (docs/your-renderer.md, "When a comparison fails"):
// `diagnose_examples_tests [.measure]`.
TEST_CASE("diagnosis: the example renderer's plants, shares measured", "[.measure]") {
    for (const Case& c : kCases) {
        const Outcome o = diagnose_case(c, 96);
        double own = -1, other = -std::numeric_limits<double>::infinity();
        std::string other_id = "none";
        for (const auto& h : o.planted.hypotheses)
            if (h.entry.id == c.id)
                own = h.share;
            else if (h.share > other)
                other = h.share, other_id = h.entry.id;
        double unplanted_best = -std::numeric_limits<double>::infinity();
        for (const auto& h : o.unplanted.hypotheses)
            unplanted_best = std::max(unplanted_best, h.share);
        fmt::print("| `{}` | {} | 1 − {:.2g} | {:.4f} (`{}`) | {:.4f} | {:.3g} | {:.3g} |\n", c.id,
                   c.scene, 1 - own, other, other_id, o.planted.explained, unplanted_best,
                   o.unplanted_abs);
    }
}

namespace {

const validate::Json* subject_comparison(const validate::Json& results) {
    for (const validate::Json& s : results["scenes"])
        for (const validate::Json& c : s["comparisons"])
            if (c["id"] == "native.raytrace--mini") return &c;
    return nullptr;
}

}  // namespace

TEST_CASE("diagnosis: validate names each planted mistake of the example renderer") {
    const fs::path dir = test::scratch_dir("diagnose-validate");
    std::vector<std::string> scenes;
    for (const Case& c : kCases) {
        INFO("--plant " << c.id << " on " << c.scene);
        scenes.push_back(c.scene);
        const validate::Json results = validate::run_validate(
            test::subject_options(dir / c.id, {test::example_subject(c.id)}, {c.scene}));
        const validate::Json* cmp = subject_comparison(results);
        REQUIRE(cmp);
        CHECK((*cmp)["verdict"] == "FAILURE");
        REQUIRE(cmp->contains("diagnosis"));
        const validate::Json& d = (*cmp)["diagnosis"];
        INFO(d.dump());
        REQUIRE(d["cause"].is_object());
        CHECK(d["cause"]["id"] == c.id);
        CHECK(d["cause"]["share"].get<double>() >= validate::kCauseShare);
        // Read back as merge reads shards, and shown under the scene in the summary.
        const validate::Results back = validate::results_from_json(results);
        CHECK(validate::to_json(back) == results);
        const std::string summary = validate::summary_table(back);
        CHECK_THAT(summary, Catch::Contains("    native.raytrace--mini: diagnosis: ") &&
                                Catch::Contains("cause: " + std::string(c.id) + " ("));
        CHECK_THAT(validate::summary_markdown(results),
                   Catch::Contains("<br>diagnosis: ") &&
                       Catch::Contains("cause: " + std::string(c.id) + " ("));
        CHECK_THAT(test::slurp(dir / c.id / "index.html"),
                   Catch::Contains("<b>Diagnosis</b>: ") &&
                       Catch::Contains("<td><code>" + std::string(c.id) + "</code></td>"));
    }
    // Without a plant the renderer passes those scenes, and nothing is diagnosed.
    std::sort(scenes.begin(), scenes.end());
    scenes.erase(std::unique(scenes.begin(), scenes.end()), scenes.end());
    const validate::Json results = validate::run_validate(
        test::subject_options(dir / "unplanted", {test::example_subject("")}, scenes));
    for (const validate::Json& s : results["scenes"])
        for (const validate::Json& c : s["comparisons"]) {
            INFO(s["name"] << " " << c["id"]);
            CHECK(!c.contains("diagnosis"));
            if (c["id"] == "native.raytrace--mini") CHECK(c["verdict"] == "PASS");
        }
    CHECK(validate::exit_code(results) == 0);
}
