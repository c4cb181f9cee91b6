// One Blender process for many scenes (reference::render_blender_each), with
// results, errors and timeouts per scene: a scene that makes Blender fail, or
// one that makes it hang, costs only itself; the scenes before it keep their
// results, the scenes after it are rendered by a new process, and every
// result equals that of a clean batch, bit for bit.
#include <chrono>
#include <nlohmann/json.hpp>

#include "tests/blender/blender_support.h"

using namespace shadecheck;
namespace fs = std::filesystem;

namespace {

exporters::blender::Export small_export(const std::string& file, int rows = 8) {
    scene::Scene s = scene::load_scene(fs::path(SHADECHECK_SCENES) / file);
    test::shrink(s, rows);
    return exporters::blender::export_scene(s);
}

}  // namespace

TEST_CASE("blender batch: a scene that fails and one that hangs cost the others nothing") {
    test::require_blender();
    const exporters::blender::Export a = small_export("lambert-sphere.json"),
                                     d = small_export("phong-m3.json");
    // Hangs: the driver renders the ambient term again and again, far past the timeout.
    exporters::blender::Export hang = a;
    hang.name = "hangs";
    nlohmann::json data = nlohmann::json::parse(hang.data_json);
    data["terms"] = std::vector<std::string>(100000, "ambient");
    hang.data_json = data.dump();
    // Fails: the driver refuses data of another format (exit 2).
    exporters::blender::Export broken = a;
    broken.name = "broken";
    data = nlohmann::json::parse(broken.data_json);
    data["format"] = "something-else/1";
    broken.data_json = data.dump();

    reference::BlenderOptions o = test::blender_test_options();
    o.timeout_seconds = 20;  // per scene: it starts again as each scene finishes
    reference::BlenderBatchStats stats;
    const std::vector<reference::BlenderBatchItem> items =
        reference::render_blender_each({a, hang, broken, d}, o, &stats);
    REQUIRE(items.size() == 4);
    CHECK_FALSE(items[1].result);
    CHECK_THAT(items[1].error, Catch::Contains("scene 'hangs'"));
    CHECK_THAT(items[1].error, Catch::Contains("timed out after 20 s"));
    CHECK_FALSE(items[2].result);
    CHECK_THAT(items[2].error, Catch::Contains("scene 'broken'"));
    CHECK_THAT(items[2].error, Catch::Contains("something-else/1"));
    // a, then the hang; broken and d; d alone.
    CHECK(stats.processes == 3);

    const std::vector<reference::BlenderResult> clean = reference::render_blender_batch({a, d}, o);
    for (std::size_t k : {0u, 3u}) {
        INFO(k << ": " << items[k].error);
        REQUIRE(items[k].result);
        const reference::BlenderResult& want = clean[k == 0 ? 0 : 1];
        CHECK(items[k].result->image.rgb == want.image.rgb);
        REQUIRE(items[k].result->terms.size() == want.terms.size());
        for (std::size_t t = 0; t < want.terms.size(); ++t)
            CHECK(items[k].result->terms[t].image.rgb == want.terms[t].image.rgb);
    }
}

TEST_CASE("blender batch: every scene in one process when none fails") {
    test::require_blender();
    const std::vector<exporters::blender::Export> exports = {
        small_export("lambert-sphere.json"), small_export("phong-m3.json"),
        small_export("shadow-mixed-lights.json")};
    reference::BlenderBatchStats stats;
    const std::vector<reference::BlenderBatchItem> items =
        reference::render_blender_each(exports, test::blender_test_options(), &stats);
    CHECK(stats.processes == 1);
    const reference::BlenderResult alone =
        reference::render_blender(exports[2], test::blender_test_options());
    for (const auto& item : items) CHECK(item.result);
    REQUIRE(items[2].result);
    CHECK(items[2].result->image.rgb == alone.image.rgb);
}

TEST_CASE(
    "blender batch: each scene is handed over as its result.json appears, the process "
    "still running, equal to what the batch returns") {
    test::require_blender();
    // Big enough (64 rows) that the three scenes after the first take Blender
    // well over the 0.2 s asked for below.
    const std::vector<exporters::blender::Export> exports = {
        small_export("lambert-sphere.json", 64), small_export("phong-m3.json", 64),
        small_export("shadow-mixed-lights.json", 64), small_export("coloured-lights.json", 64)};
    using Clock = std::chrono::steady_clock;
    std::vector<Clock::time_point> when;
    std::vector<std::size_t> order;
    std::vector<std::vector<float>> images;
    reference::BlenderBatchStats stats;
    const std::vector<reference::BlenderBatchItem> items = reference::render_blender_each(
        exports, test::blender_test_options(), &stats,
        [&](std::size_t k, const reference::BlenderBatchItem& item) {
            when.push_back(Clock::now());
            order.push_back(k);
            images.push_back(item.result ? item.result->image.rgb : std::vector<float>{});
        });
    const Clock::time_point returned = Clock::now();
    CHECK(stats.processes == 1);
    CHECK(order == std::vector<std::size_t>{0, 1, 2, 3});
    REQUIRE(images.size() == 4);
    for (std::size_t k = 0; k < 4; ++k) {
        REQUIRE(items[k].result);
        CHECK(images[k] == items[k].result->image.rgb);
    }
    // The first scene was handed over while Blender went on with three more,
    // and ended its process (the hand-overs are not all at the end).
    CHECK(std::chrono::duration<double>(returned - when.front()).count() > 0.2);
}
