// The item store (validate/item_store.h): a second run with the same inputs,
// options and executable reuses every item's record and files, exactly; a
// changed scene byte, a changed option, a reference cache entry that is gone
// or a corrupted stored file runs the item again; runs that cannot be
// fingerprinted (a given native renderer) and records with an ERROR are
// never reused.
#include <fmt/format.h>

#include <fstream>

#include "compare/sha256.h"
#include "tests/validate/validate_support.h"
#include "validate/records.h"

using namespace shadecheck;
namespace fs = std::filesystem;
using validate::Json;

namespace {

/// Each scene's item: whether it was reused (has reused_from).
std::map<std::string, bool> reused(const Json& r) {
    std::map<std::string, bool> out;
    for (const Json& s : r["scenes"]) out[s["name"]] = s.contains("reused_from");
    return out;
}

/// Every file under OUT/scenes by relative path, with its SHA-256.
std::map<std::string, std::string> scene_files(const fs::path& out) {
    std::map<std::string, std::string> files;
    for (const auto& e : fs::recursive_directory_iterator(out / "scenes"))
        if (e.is_regular_file())
            files[fs::relative(e.path(), out).string()] = compare::sha256_file(e.path());
    return files;
}

/// A run of `o` into OUT = `out`.
Json run_into(validate::ValidateOptions o, const fs::path& out) {
    o.out = out;
    const Json r = validate::run_validate(o);
    CHECK(validate::exit_code(r) == 0);
    return r;
}

}  // namespace

TEST_CASE("item store: a second run reuses every item: the same records, the same files") {
    if (!test::have_povray()) return;
    const auto dir = test::scratch("items-same");
    auto o = test::small_options(dir / "out1", dir / "cache");
    o.scenes = {fs::path(SHADECHECK_SCENES) / "lambert-sphere.json",
                fs::path(SHADECHECK_SCENES) / "shadow-thin-occluder.json"};
    const Json first = run_into(o, dir / "out1");
    CHECK(first["run"]["reused"] == 0);
    CHECK(reused(first) ==
          std::map<std::string, bool>{{"lambert-sphere", false}, {"shadow-thin-occluder", false}});
    const Json second = run_into(o, dir / "out2");
    CHECK(second["run"]["reused"] == 2);
    CHECK(reused(second) ==
          std::map<std::string, bool>{{"lambert-sphere", true}, {"shadow-thin-occluder", true}});
    // The same document but for what differs between any two runs, and the same files.
    CHECK(validate::without_run_details(first) == validate::without_run_details(second));
    const auto files = scene_files(dir / "out1");
    CHECK(files.size() > 10);
    CHECK(files == scene_files(dir / "out2"));
    // No renderer process and no native render this run; the summary says why.
    for (const Json& r : second["renderers"]) CHECK(r.value("processes", 0) == 0);
    CHECK_THAT(test::slurp(dir / "out2" / "summary.txt"),
               Catch::Contains("reused 2 of 2 items") && Catch::Contains("--no-reuse"));
    CHECK_THAT(test::slurp(dir / "out2" / "index.html"),
               Catch::Contains("Reused 2 item(s) from the item store"));
    // --no-reuse runs them, and so does --no-cache.
    o.reuse = false;
    const Json third = run_into(o, dir / "out3");
    CHECK(!third["run"].contains("reused"));
    CHECK(reused(third) ==
          std::map<std::string, bool>{{"lambert-sphere", false}, {"shadow-thin-occluder", false}});
    o.reuse = true;
    o.use_cache = false;
    CHECK(!run_into(o, dir / "out4")["run"].contains("reused"));
}

TEST_CASE("item store: a changed scene byte, option or reference entry runs the item again") {
    if (!test::have_povray()) return;
    const auto dir = test::scratch("items-changed");
    const fs::path suite = test::small_suite(dir / "scenes", {"lambert-sphere", "phong-m11"});
    auto o = test::small_options(dir / "out", dir / "cache");
    o.scenes = {suite / "lambert-sphere.json", suite / "phong-m11.json"};
    run_into(o, dir / "out1");
    // One byte more in one scene file (a space: the same scene, other bytes).
    std::ofstream(suite / "phong-m11.json", std::ios::app) << " ";
    CHECK(reused(run_into(o, dir / "out2")) ==
          std::map<std::string, bool>{{"lambert-sphere", true}, {"phong-m11", false}});
    CHECK(reused(run_into(o, dir / "out3")) ==
          std::map<std::string, bool>{{"lambert-sphere", true}, {"phong-m11", true}});
    // Another option that changes a record: nothing is reused.
    auto taller = o;
    taller.max_height = 24;
    CHECK(reused(run_into(taller, dir / "out4")) ==
          std::map<std::string, bool>{{"lambert-sphere", false}, {"phong-m11", false}});
    // A reference cache entry removed (to force a new render): its scene runs,
    // and POV-Ray renders it again.
    std::size_t removed = 0;
    for (const auto& e : fs::directory_iterator(dir / "cache" / "povray")) {
        const Json prov = test::read_json(e.path() / "provenance.json");
        if (prov["inputs"]["scene"] == "lambert-sphere") fs::remove_all(e.path()), ++removed;
    }
    REQUIRE(removed >= 1);
    const Json after = run_into(o, dir / "out5");
    CHECK(reused(after) ==
          std::map<std::string, bool>{{"lambert-sphere", false}, {"phong-m11", true}});
    for (const Json& x : after["scenes"][0]["renders"])
        if (x["id"] == "povray") CHECK(x["cache"] == "miss");
    // One flipped byte in a reference image the record was made from: the
    // item runs again, and the reference cache finds the entry corrupted.
    std::size_t flipped = 0;
    for (const auto& e : fs::directory_iterator(dir / "cache" / "povray")) {
        const Json prov = test::read_json(e.path() / "provenance.json");
        if (prov["inputs"]["scene"] != "phong-m11") continue;
        std::string bytes = test::slurp(e.path() / "image.exr");
        bytes[bytes.size() - 10] ^= 0x11;
        std::ofstream(e.path() / "image.exr", std::ios::binary) << bytes;
        ++flipped;
    }
    REQUIRE(flipped >= 1);
    const Json flipped_run = run_into(o, dir / "out6");
    CHECK(reused(flipped_run) ==
          std::map<std::string, bool>{{"lambert-sphere", true}, {"phong-m11", false}});
    for (const Json& x : flipped_run["scenes"][1]["renders"])
        if (x["id"] == "povray")
            CHECK_THAT(x["cache"].get<std::string>(), Catch::StartsWith("corrupted"));
}

TEST_CASE("item store: a corrupted stored file is reported, removed, and its item run again") {
    if (!test::have_povray()) return;
    const auto dir = test::scratch("items-corrupted");
    auto o = test::small_options(dir / "out", dir / "cache");
    o.scenes = {fs::path(SHADECHECK_SCENES) / "lambert-sphere.json"};
    run_into(o, dir / "out1");
    std::size_t flipped = 0;
    for (const auto& e : fs::recursive_directory_iterator(dir / "cache" / "items"))
        if (e.is_regular_file() && e.path().extension() == ".png" && flipped == 0) {
            std::string bytes = test::slurp(e.path());
            bytes[bytes.size() / 2] ^= 0x20;
            std::ofstream(e.path(), std::ios::binary) << bytes;
            ++flipped;
        }
    REQUIRE(flipped == 1);
    const Json second = run_into(o, dir / "out2");
    CHECK(reused(second) == std::map<std::string, bool>{{"lambert-sphere", false}});
    const std::string warnings = second["run"]["warnings"].dump();
    CHECK_THAT(warnings, Catch::Contains("item store: scene lambert-sphere: corrupted") &&
                             Catch::Contains("does not match its SHA-256"));
    // Stored again by that run: the next one reuses it.
    CHECK(reused(run_into(o, dir / "out3")) ==
          std::map<std::string, bool>{{"lambert-sphere", true}});
}

TEST_CASE("item store: a given native renderer and a record with an ERROR are never reused") {
    const auto dir = test::scratch("items-never");
    auto o = test::small_options(dir / "out", dir / "cache");
    o.renderers = {"native"};
    o.scenes = {fs::path(SHADECHECK_SCENES) / "lambert-sphere.json"};
    // A renderer under test given in code cannot be fingerprinted: no store at all.
    o.native_render = [](const scene::Scene& s, const renderer::RenderOptions& ro) {
        return renderer::render(s, ro);
    };
    run_into(o, dir / "out1");
    CHECK(!run_into(o, dir / "out2")["run"].contains("reused"));
    CHECK(!fs::exists(dir / "cache" / "items"));
    // A scene over a limit is an ERROR: never stored, so run again every time.
    o.native_render = nullptr;
    o.limits.max_image_side = 8;
    for (const char* out : {"out3", "out4"}) {
        o.out = dir / out;
        const Json r = validate::run_validate(o);
        CHECK(r["run"]["reused"] == 0);
        CHECK(r["scenes"][0]["verdict"] == "ERROR");
    }
    CHECK(!fs::exists(dir / "cache" / "items"));
}
