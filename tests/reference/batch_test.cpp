// Batched POV-Ray (reference::render_povray_each): scenes of one size as
// frames of one animation, each frame declaring its scene's pass and exposure
// and including that scene's SDL. What POV-Ray 3.7 does with that is pinned
// here: every frame's image is the one a process of its own makes, bit for
// bit, and the frame files are named as frame_file() expects (otherwise every
// scene would fall back, which the process counts would show).
#include <algorithm>
#include <chrono>
#include <mutex>
#include <optional>

#include "tests/reference/povray_support.h"

using namespace shadecheck;
namespace fs = std::filesystem;

namespace {

exporters::povray::Export small_export(const std::string& file, int height) {
    scene::Scene s = scene::load_scene(fs::path(SHADECHECK_SCENES) / file);
    test::shrink(s, height);
    return exporters::povray::export_scene(s);
}

void check_same(const reference::PovrayResult& batch, const reference::PovrayResult& alone) {
    CHECK(batch.image.width == alone.image.width);
    CHECK(batch.image.height == alone.image.height);
    CHECK(batch.image.rgb == alone.image.rgb);
    CHECK(batch.precision_bound == alone.precision_bound);
    CHECK(exporters::to_json(batch.fidelity, "x") == exporters::to_json(alone.fidelity, "x"));
    REQUIRE(batch.runs.size() == alone.runs.size());
    for (std::size_t k = 0; k < batch.runs.size(); ++k) {
        CHECK(batch.runs[k].pass == alone.runs[k].pass);
        CHECK(batch.runs[k].probe == alone.runs[k].probe);
        CHECK(batch.runs[k].exposure == alone.runs[k].exposure);
    }
}

}  // namespace

TEST_CASE("povray batch: frames of one animation equal renders of their own, bit for bit") {
    test::require_povray();
    // Three scenes of 12x12, two of 16x12 (shadow-mixed-lights has two
    // passes), and one alone at its size, which is rendered on its own.
    const std::vector<exporters::povray::Export> exports = {
        small_export("lambert-sphere.json", 12),
        small_export("shadow-mixed-lights.json", 12),
        small_export("phong-m3.json", 12),
        small_export("depth-cue.json", 12),
        small_export("attenuation-quadratic-clamp.json", 12),
        small_export("phong-m11.json", 10)};
    REQUIRE(exports[1].passes.size() == 2);
    REQUIRE(exports[1].width == exports[4].width);
    REQUIRE(exports[1].width != exports[0].width);
    reference::PovrayOptions o = test::test_options();
    o.batch_processes = 1;
    reference::PovrayBatchStats stats;
    const std::vector<reference::PovrayBatchItem> items =
        reference::render_povray_each(exports, o, &stats);
    REQUIRE(items.size() == exports.size());
    for (std::size_t k = 0; k < exports.size(); ++k) {
        INFO(exports[k].name << ": " << items[k].error);
        REQUIRE(items[k].result);
        check_same(*items[k].result, reference::render_povray(exports[k], o));
    }
    // Per size, one process for the probe frames and one for the 16-bit
    // frames; the last scene's own probe and render.
    CHECK(stats.fallbacks == 1);
    CHECK(stats.processes == 2 * 2 + int(items[5].result->runs.size()));
}

TEST_CASE("povray batch: a scene that makes POV-Ray fail costs the others nothing") {
    test::require_povray();
    std::vector<exporters::povray::Export> exports = {small_export("lambert-sphere.json", 8),
                                                      small_export("phong-m3.json", 8),
                                                      small_export("phong-m11.json", 8)};
    // Within the vocabulary, but POV-Ray stops parsing it: no closing brace.
    exporters::povray::Export broken = exports[0];
    broken.name = "broken";
    broken.pov = "#version 3.7;\ncamera { location <0, 0, -5> look_at <0, 0, 0> }\nsphere { 0, 1\n";
    exports.insert(exports.begin() + 1, broken);
    reference::PovrayOptions o = test::test_options();
    o.batch_processes = 1;
    reference::PovrayBatchStats stats;
    const std::vector<reference::PovrayBatchItem> items =
        reference::render_povray_each(exports, o, &stats);
    REQUIRE(items.size() == 4);
    CHECK_FALSE(items[1].result);
    CHECK_THAT(items[1].error, Catch::Contains("scene 'broken'"));
    CHECK_THAT(items[1].error, Catch::Contains("failed"));
    for (std::size_t k : {0u, 2u, 3u}) {
        INFO(exports[k].name << ": " << items[k].error);
        REQUIRE(items[k].result);
        check_same(*items[k].result, reference::render_povray(exports[k], o));
    }
    CHECK(stats.fallbacks >= 1);
}

TEST_CASE(
    "povray batch: each scene is handed over once, as its chunk ends, before the batch "
    "returns, and a lone-size scene renders in a lane of its own") {
    test::require_povray();
    // Two chunks of one size (four scenes, two lanes) and a scene alone at its size.
    const std::vector<exporters::povray::Export> exports = {
        small_export("lambert-sphere.json", 8), small_export("phong-m3.json", 8),
        small_export("phong-m11.json", 8), small_export("depth-cue.json", 8),
        small_export("ambient-only.json", 10)};
    reference::PovrayOptions o = test::test_options();
    o.batch_processes = 2;
    using Clock = std::chrono::steady_clock;
    std::mutex m;
    std::vector<int> calls(exports.size());
    std::vector<Clock::time_point> when(exports.size());
    std::vector<std::optional<reference::PovrayBatchItem>> handed(exports.size());
    reference::PovrayBatchStats stats;
    const std::vector<reference::PovrayBatchItem> items = reference::render_povray_each(
        exports, o, &stats, [&](std::size_t k, const reference::PovrayBatchItem& item) {
            std::lock_guard lock(m);
            ++calls.at(k);
            when[k] = Clock::now();
            handed[k] = item;
        });
    const Clock::time_point returned = Clock::now();
    CHECK(calls == std::vector<int>(exports.size(), 1));
    for (std::size_t k = 0; k < exports.size(); ++k) {
        INFO(exports[k].name << ": " << items[k].error);
        REQUIRE(items[k].result);
        REQUIRE(handed[k]->result);
        CHECK(handed[k]->result->image.rgb == items[k].result->image.rgb);
    }
    // The earliest hand-over comes well before the end: a POV-Ray process
    // takes at least half a second here, and the lanes run two or more.
    const Clock::time_point first = *std::min_element(when.begin(), when.end());
    CHECK(std::chrono::duration<double>(returned - first).count() > 0.3);
    CHECK(stats.fallbacks == 1);  // the lone 10-row scene, on its own
}
