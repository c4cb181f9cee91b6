// The example renderer (examples/minimal-renderer, written from the docs
// alone) against the native ray tracer on every built-in scene its fidelity
// file does not exclude, and each of its planted mistakes: it changes a scene
// that exercises it and leaves a scene it does not concern as it was.
#include <fmt/format.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "exporters/fidelity.h"
#include "renderer/render.h"
#include "scene/loader.h"
#include "tests/support/command.h"
#include "tests/support/interior.h"
#include "tests/support/scenes.h"
#include "util/image_file.h"

namespace shadecheck::test {
namespace {

namespace fs = std::filesystem;

/// The bound of the protocol: a subject without a fidelity row must match
/// native within 2e-5 absolute and relative.
constexpr double kBound = 2e-5;

fs::path scene_file(const std::string& name) {
    return fs::path(SHADECHECK_SCENES) / (name + ".json");
}

/// What minimal-renderer wrote: RGB and objectId, row-major.
struct Image {
    int width = 0, height = 0;
    std::vector<float> rgb, ids;
};

Image run_minimal(const fs::path& scene, const std::string& tag, const std::string& plant = "") {
    const fs::path dir = scratch_dir("examples");
    const fs::path out = dir / (tag + ".exr");
    fs::remove(out);
    const std::string args = fmt::format(
        "{}'{}' '{}'", plant.empty() ? "" : "--plant " + plant + " ", scene.string(), out.string());
    const CommandResult r = run_program(MINIMAL_RENDERER, args, dir);
    INFO("minimal-renderer " << args << "\nstderr: " << r.err);
    REQUIRE(r.exit_code == 0);
    const auto reader = image_file::open(out);
    const image_file::Header& h = reader->header();
    const auto channel = [&](const char* name) {
        const auto it = std::find(h.channels.begin(), h.channels.end(), name);
        REQUIRE(it != h.channels.end());
        return int(it - h.channels.begin());
    };
    REQUIRE(channel("R") == 0);
    REQUIRE(channel("G") == 1);
    REQUIRE(channel("B") == 2);
    CHECK(h.pixel_type == "float");
    Image img{h.width, h.height, reader->read(0, 3), reader->read(channel("objectId"), 1)};
    return img;
}

/// The shapes fidelity.json marks unsupported (shape.NAME → why).
std::vector<std::pair<std::string, std::string>> unsupported_shapes() {
    const auto doc = nlohmann::json::parse(slurp(MINIMAL_RENDERER_FIDELITY));
    REQUIRE(doc.at("format") == "shadecheck-fidelity/1");
    std::vector<std::pair<std::string, std::string>> out;
    for (const auto& row : doc.at("entries")) {
        const std::string feature = row.at("feature");
        if (row.at("status") == "unsupported" && feature.rfind("shape.", 0) == 0)
            out.emplace_back(feature.substr(6), row.at("why").get<std::string>());
        else
            FAIL("fidelity.json: only shape.* unsupported rows are expected, got " << row.dump());
    }
    return out;
}

TEST_CASE("examples: fidelity.json marks the teapot and OBJ meshes unsupported, with a why") {
    const auto rows = unsupported_shapes();
    REQUIRE(rows.size() == 2);
    CHECK(rows[0].first == "teapot");
    CHECK(rows[1].first == "mesh");
    for (const auto& [shape, why] : rows) CHECK(why.size() > 20);
    // shadecheck's own reader of fidelity tables takes it as written.
    const exporters::FidelityTable t =
        exporters::fidelity_from_json(slurp(MINIMAL_RENDERER_FIDELITY), "fidelity.json");
    REQUIRE(t.entries.size() == 2);
    for (const auto& e : t.entries) {
        CHECK(e.status == exporters::Fidelity::unsupported);
        CHECK(e.subject.empty());
    }
}

struct Agreement {
    std::size_t interior = 0, edge = 0;
    double absolute = 0, relative = 0;  ///< over interior pixels
    std::size_t edge_over = 0;          ///< edge pixels with a channel past the bound
    std::size_t id_mismatch = 0;        ///< pixels off the edge band with another id
    int worst_i = 0, worst_j = 0;
    double native_at_worst = 0, minimal_at_worst = 0;
    std::string first_id_mismatch;
};

/// Interior: the 3×3 neighbourhood shows native's object and no crease
/// (renderer::normals_crease), as the other reference tests count them;
/// the rest is the edge band, counted apart. Object ids are compared off the
/// object-id edge band (the pixels whose 3×3 neighbourhood has one id).
Agreement measure(const renderer::Render& native, const Image& img) {
    REQUIRE(img.width == native.width);
    REQUIRE(img.height == native.height);
    const int W = native.width, H = native.height;
    const auto interior = interior_mask(W, H, [&](std::size_t p, std::size_t q) {
        return native.object_id[p] == native.object_id[q] && !normals_crease(native, p, q);
    });
    Agreement a;
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i) {
            const std::size_t p = std::size_t(j) * std::size_t(W) + std::size_t(i);
            if (same_object_around(native.object_id, W, H, i, j) &&
                img.ids[p] != native.object_id[p]) {
                if (a.id_mismatch++ == 0)
                    a.first_id_mismatch = fmt::format("({}, {}): native {}, minimal {}", i, j,
                                                      native.object_id[p], img.ids[p]);
            }
            bool over = false;
            for (std::size_t c = 0; c < 3; ++c) {
                const double n = native.rgb[3 * p + c], m = img.rgb[3 * p + c];
                const double abs = std::abs(n - m), rel = abs / std::max(std::abs(n), 0.01);
                over |= abs > kBound && rel > kBound;
                if (!interior[p]) continue;
                a.absolute = std::max(a.absolute, abs);
                if (rel >= a.relative) {
                    a.relative = rel;
                    a.worst_i = i, a.worst_j = j, a.native_at_worst = n, a.minimal_at_worst = m;
                }
            }
            if (interior[p])
                ++a.interior;
            else
                ++a.edge, a.edge_over += over;
        }
    return a;
}

renderer::Render render_native(const scene::Scene& s) {
    renderer::RenderOptions o;
    o.method = scene::Method::raytrace;
    o.shadows = scene::ShadowMode::ray;
    return renderer::render(s, o);
}

/// Renders `file` with both, prints the measures and checks them.
void check_agrees(const fs::path& file) {
    const scene::Scene s = scene::load_scene(file);
    const renderer::Render native = render_native(s);
    const Image img = run_minimal(file, s.name);
    const Agreement a = measure(native, img);
    std::cout << fmt::format(
        "examples: {}: {} interior pixels, max absolute {:.3g}, max relative {:.3g} "
        "(to max(|native|, 0.01)); edge band {} pixels, {} past 2e-5; {} object ids differ off "
        "the edge band\n",
        s.name, a.interior, a.absolute, a.relative, a.edge, a.edge_over, a.id_mismatch);
    INFO(s.name << ": worst at (" << a.worst_i << ", " << a.worst_j << ") native "
                << a.native_at_worst << " minimal " << a.minimal_at_worst << "; first id mismatch "
                << a.first_id_mismatch);
    CHECK(a.interior > 1000);
    CHECK(a.absolute <= kBound);
    CHECK(a.relative <= kBound);
    CHECK(a.id_mismatch == 0);
}

/// Why fidelity.json excludes a scene (a row of a shape it uses), or "".
std::string excluded(const fs::path& file) {
    const scene::Scene s = scene::load_scene(file);
    for (const auto& o : s.objects)
        for (const auto& [shape, why] : unsupported_shapes())
            if (scene::shape_name(o.shape) == shape)
                return fmt::format("shape.{} unsupported: {}", shape, why);
    return "";
}

std::vector<fs::path> builtin_scenes() {
    return shadecheck::test::scene_files_in(SHADECHECK_SCENES);
}

TEST_CASE("examples: minimal-renderer equals native raytrace on every built-in scene it supports") {
    const std::vector<fs::path> files = builtin_scenes();
    REQUIRE(files.size() >= 20);
    int compared = 0;
    for (const fs::path& file : files) {
        const std::string why = excluded(file);
        if (!why.empty()) {
            std::cout << fmt::format("examples: {}: SKIPPED ({})\n", file.stem().string(), why);
            continue;
        }
        check_agrees(file);
        ++compared;
    }
    CHECK(compared >= 20);
}

TEST_CASE(
    "examples: minimal-renderer equals native raytrace on every transform and on the excluded "
    "scenes less their unsupported objects") {
    // Uneven scales, rotations and a mirror on every shape kind, perspective
    // and orthographic (the built-in scenes rotate only the teapot).
    for (const char* name : {"example-transforms", "example-transforms-ortho"})
        check_agrees(fs::path(EXAMPLES_TEST_SCENES) / (std::string(name) + ".json"));
    // The excluded scenes without their teapots and meshes (so the classroom
    // is compared: boxes, planes, spheres, a Gouraud sphere, three lights).
    const auto unsupported = unsupported_shapes();
    int compared = 0;
    for (const fs::path& file : builtin_scenes()) {
        if (excluded(file).empty()) continue;
        nlohmann::json doc = nlohmann::json::parse(slurp(file));
        nlohmann::json kept = nlohmann::json::array();
        for (const auto& o : doc.at("objects"))
            if (std::none_of(unsupported.begin(), unsupported.end(),
                             [&](const auto& row) { return o.at("shape") == row.first; }))
                kept.push_back(o);
        if (kept.empty()) {
            std::cout << fmt::format("examples: {}: nothing left without its unsupported shapes\n",
                                     file.stem().string());
            continue;
        }
        doc["objects"] = kept;
        doc["name"] = doc.at("name").get<std::string>() + "-supported";
        const fs::path variant =
            scratch_dir("examples") / (doc["name"].get<std::string>() + ".json");
        {
            std::ofstream f(variant);
            f << doc.dump(2);
        }
        check_agrees(variant);
        ++compared;
    }
    CHECK(compared >= 1);
}

/// The largest |a − b| over every pixel and channel.
double max_difference(const Image& a, const Image& b) {
    REQUIRE(a.rgb.size() == b.rgb.size());
    double d = 0;
    for (std::size_t k = 0; k < a.rgb.size(); ++k)
        d = std::max(d, double(std::abs(a.rgb[k] - b.rgb[k])));
    return d;
}

struct PlantCase {
    const char* id;
    const char* exercised;  ///< a scene the mistake changes
    const char* untouched;  ///< a scene it does not concern: the image stays bit for bit
};

constexpr PlantCase kPlants[] = {
    {"inverse-distance", "attenuation-inverse-square", "attenuation-quadratic"},
    {"no-attenuation-clamp", "attenuation-quadratic-clamp", "attenuation-inverse-square"},
    {"unnormalised-half-vector", "blinn-at-infinity", "phong-m11"},
    {"swapped-highlights", "phong-m11", "lambert-sphere"},
    {"ambient-with-kd", "ambient-only", "lambert-sphere"},
    {"specular-object-colour", "specular-coloured", "lambert-sphere"},
    {"flipped-light-direction", "blinn-at-infinity", "phong-m11"},
    {"shadow-past-light", "shadow-occluder-beyond-light", "shadow-sphere-on-plane"},
    {"gouraud-screen-space", "tessellated-sphere-gouraud", "tessellated-sphere-phong"},
    {"specular-double", "phong-m11", "lambert-sphere"},
    {"second-light-ignored", "coloured-lights", "phong-m11"},
};

TEST_CASE("examples: each planted mistake changes a scene that exercises it and no other") {
    for (const PlantCase& c : kPlants) {
        const Image good = run_minimal(scene_file(c.exercised), std::string(c.exercised));
        const Image bad =
            run_minimal(scene_file(c.exercised), std::string(c.exercised) + "." + c.id, c.id);
        const Image same = run_minimal(scene_file(c.untouched), std::string(c.untouched));
        const Image same_planted =
            run_minimal(scene_file(c.untouched), std::string(c.untouched) + "." + c.id, c.id);
        const double changed = max_difference(good, bad);
        const double unchanged = max_difference(same, same_planted);
        // What validate would see: the planted image against native raytrace
        // on the interior pixels, past the protocol's bound.
        const Agreement against_native =
            measure(render_native(scene::load_scene(scene_file(c.exercised))), bad);
        std::cout << fmt::format(
            "examples: --plant {}: {} changes by up to {:.3g} (against native raytrace on "
            "interior pixels: {:.3g} absolute, {:.3g} relative); {} by {:.3g}\n",
            c.id, c.exercised, changed, against_native.absolute, against_native.relative,
            c.untouched, unchanged);
        INFO("--plant " << c.id);
        CHECK(changed > 1e-3);
        CHECK(against_native.absolute > kBound);
        CHECK(against_native.relative > kBound);
        CHECK(unchanged == 0);
        CHECK(good.ids == bad.ids);
    }
}

TEST_CASE(
    "examples: minimal-renderer refuses an unknown plant or option, a bad or missing scene and an "
    "unwritable output with exit 1") {
    const fs::path dir = scratch_dir("examples");
    const CommandResult plant = run_program(
        MINIMAL_RENDERER,
        fmt::format("--plant no-such-mistake '{}' x.exr", scene_file("phong-m11").string()), dir);
    CHECK(plant.exit_code == 1);
    CHECK(plant.err.find("unknown --plant 'no-such-mistake'") != std::string::npos);
    CHECK(plant.err.find("second-light-ignored") != std::string::npos);
    const fs::path bad = dir / "bad.json";
    {
        std::ofstream f(bad);
        f << R"({"format": "shadecheck-scene/1", "name": "bad", "objects": [{"shape": "sphere"}]})";
    }
    const CommandResult scene =
        run_program(MINIMAL_RENDERER, fmt::format("'{}' x.exr", bad.string()), dir);
    CHECK(scene.exit_code == 1);
    CHECK(scene.err.find("objects[0]: missing required key 'material'") != std::string::npos);
    const CommandResult args = run_program(MINIMAL_RENDERER, "only-one-argument", dir);
    CHECK(args.exit_code == 1);
    CHECK(args.err.find("usage: minimal-renderer") != std::string::npos);
    const CommandResult option = run_program(MINIMAL_RENDERER, "--fast a.json b.exr", dir);
    CHECK(option.exit_code == 1);
    CHECK(option.err.find("unknown option '--fast'") != std::string::npos);
    const CommandResult missing =
        run_program(MINIMAL_RENDERER, fmt::format("'{}' x.exr", (dir / "none.json").string()), dir);
    CHECK(missing.exit_code == 1);
    CHECK(missing.err.find("cannot open the scene file") != std::string::npos);
    const fs::path broken = dir / "broken.json";
    {
        std::ofstream f(broken);
        f << R"({"format": "shadecheck-scene/1", "name": )";
    }
    const CommandResult syntax =
        run_program(MINIMAL_RENDERER, fmt::format("'{}' x.exr", broken.string()), dir);
    CHECK(syntax.exit_code == 1);
    CHECK(syntax.err.find("parse error") != std::string::npos);
    const fs::path nowhere = dir / "no-such-folder" / "x.exr";
    const CommandResult unwritable = run_program(
        MINIMAL_RENDERER,
        fmt::format("'{}' '{}'", scene_file("phong-m11").string(), nowhere.string()), dir);
    CHECK(unwritable.exit_code == 1);
    CHECK(unwritable.err.find("no-such-folder") != std::string::npos);
    CHECK(!fs::exists(nowhere));
}

}  // namespace
}  // namespace shadecheck::test
