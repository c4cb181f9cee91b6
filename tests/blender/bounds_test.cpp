// Blender's bounds, measured: every built-in scene whose table has an
// approximate row is rendered at full resolution (as `make validate` renders
// it) by Cycles and by the native ray tracer, and every bounded row is held
// both ways on the pixels of its subject (tests/reference/bounds_support.h):
// no error beyond its bound, and no bound beyond 3x its worst error unless
// the row says why. Two test cases (analytic spheres; meshes), one Blender
// process each.
#include <filesystem>

#include "tests/blender/blender_support.h"
#include "tests/reference/bounds_support.h"

namespace fs = std::filesystem;
using namespace shadecheck;

namespace {

bool has_row(const exporters::FidelityTable& t, const std::string& feature) {
    return std::any_of(t.entries.begin(), t.entries.end(),
                       [&](const exporters::FidelityEntry& e) { return e.feature == feature; });
}

/// The built-in scenes with an approximate Blender row, with or without an analytic sphere.
std::vector<scene::Scene> builtin_scenes(bool spheres) {
    std::vector<fs::path> files;
    for (const auto& f : fs::directory_iterator(SHADECHECK_SCENES))
        if (f.path().extension() == ".json") files.push_back(f.path());
    std::sort(files.begin(), files.end());
    std::vector<scene::Scene> out;
    for (const fs::path& f : files) {
        scene::Scene s = scene::load_scene(f);
        const exporters::FidelityTable t = exporters::blender::export_scene(s).fidelity;
        if (t.with(exporters::Fidelity::approximate).empty()) continue;
        if (has_row(t, "shape.sphere") == spheres) out.push_back(std::move(s));
    }
    return out;
}

void check_blender_bounds(const std::vector<scene::Scene>& suite) {
    // The light rows above the exact gate are rendered on their own, in the same process.
    std::vector<scene::Scene> scenes = suite;
    std::vector<std::map<int, std::size_t>> light_at(suite.size());
    for (std::size_t k = 0; k < suite.size(); ++k)
        for (const int l :
             test::lights_to_isolate(exporters::blender::export_scene(suite[k]).fidelity)) {
            light_at[k][l] = scenes.size();
            scenes.push_back(test::light_only(suite[k], l));
        }
    const auto results = test::render_blender_all(scenes);
    for (std::size_t k = 0; k < suite.size(); ++k) {
        std::map<int, test::Reference> light_refs;  // float images: no output precision
        for (const auto& [l, at] : light_at[k]) light_refs[l] = {results[at].image, 0.0};
        for (const std::string& line : test::check_scene_bounds(
                 suite[k], results[k].fidelity, {results[k].image, 0.0}, light_refs))
            std::cout << line << "\n";
    }
}

}  // namespace

TEST_CASE("blender bounds hold and are tight on the built-in scenes with analytic spheres") {
    const std::vector<scene::Scene> suite = builtin_scenes(true);
    REQUIRE(suite.size() >= 10);
    check_blender_bounds(suite);
}

TEST_CASE("blender bounds hold and are tight on the built-in scenes with approximate meshes") {
    const std::vector<scene::Scene> suite = builtin_scenes(false);
    REQUIRE(suite.size() >= 4);
    check_blender_bounds(suite);
}
