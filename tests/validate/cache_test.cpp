// The reference cache: a hit returns what was stored, any change of a key
// input is a miss, a corrupted entry is detected, removed and rendered again,
// --no-cache reads and writes nothing.
#include <fmt/format.h>

#include "tests/validate/validate_support.h"
#include "validate/cache.h"

using namespace shadecheck;
namespace fs = std::filesystem;
using validate::Json;

namespace {

validate::CacheKeyInputs inputs() {
    return {"povray", "3.7.0.10", "precision=png16", "unit", 1, std::string(64, 'a')};
}

validate::ReferenceRender render() {
    validate::ReferenceRender r;
    r.image = {3, 2, {0, 0.5f, 1, 2, 3, 4, 1e-6f, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17}};
    r.terms.push_back({"ambient", r.image});
    r.fidelity.renderer = "povray";
    r.fidelity.add({"diffuse", "", exporters::Fidelity::exact, "Kd |N.L|", std::nullopt});
    r.version = "3.7.0.10";
    r.seconds = 1.5, r.render_seconds = 0.25;
    return r;
}

}  // namespace

TEST_CASE("cache: a stored render is a verified hit with the same pixels, terms, fidelity and provenance") {
    const auto dir = test::scratch("cache-unit");
    const validate::ReferenceCache cache(dir, true);
    CHECK(cache.find(inputs()).state == "miss");
    cache.store(inputs(), render());
    const validate::CacheLookup hit = cache.find(inputs());
    REQUIRE(hit.state == "hit");
    CHECK(hit.render->image.rgb == render().image.rgb);
    REQUIRE(hit.render->terms.size() == 1);
    CHECK(hit.render->terms[0].name == "ambient");
    CHECK(hit.render->fidelity.entries.size() == 1);
    CHECK(hit.render->render_seconds == Approx(0.25));
    const Json prov = test::read_json(cache.entry(inputs()) / "provenance.json");
    CHECK(prov["inputs"]["renderer_version"] == "3.7.0.10");
    CHECK(prov["inputs"]["exporter_version"] == 1);
    CHECK(prov["key"] == validate::cache_key(inputs()));
}

TEST_CASE("cache: changing the scene content, exporter version, renderer version or settings is a miss") {
    const auto dir = test::scratch("cache-keys");
    const validate::ReferenceCache cache(dir, true);
    cache.store(inputs(), render());
    auto a = inputs(); a.content_sha256 = std::string(64, 'b');
    auto b = inputs(); b.exporter_version = 2;
    auto c = inputs(); c.renderer_version = "3.7.0.11";
    auto d = inputs(); d.settings = "precision=half";
    for (const auto& k : {a, b, c, d}) {
        CHECK(validate::cache_key(k) != validate::cache_key(inputs()));
        CHECK(cache.find(k).state == "miss");
    }
}

TEST_CASE("cache: a corrupted entry is reported, removed and never used") {
    const auto dir = test::scratch("cache-corrupt");
    const validate::ReferenceCache cache(dir, true);
    SECTION("flipped image bytes") {
        cache.store(inputs(), render());
        const fs::path exr = cache.entry(inputs()) / "image.exr";
        std::string bytes = test::slurp(exr);
        bytes[bytes.size() / 2] ^= 0x5a;
        std::ofstream(exr, std::ios::binary) << bytes;
    }
    SECTION("truncated provenance") {
        cache.store(inputs(), render());
        std::ofstream(cache.entry(inputs()) / "provenance.json") << "{\"format\": ";
    }
    SECTION("a missing term file") {
        cache.store(inputs(), render());
        fs::remove(cache.entry(inputs()) / "term-0.exr");
    }
    SECTION("provenance of another key") {
        cache.store(inputs(), render());
        auto other = inputs();
        other.scene = "other";
        fs::create_directories(cache.entry(other).parent_path());
        fs::rename(cache.entry(inputs()), cache.entry(other));
        const auto found = cache.find(other);
        CHECK(found.state.rfind("corrupted", 0) == 0);
        CHECK(!fs::exists(cache.entry(other)));
        return;
    }
    const validate::CacheLookup l = cache.find(inputs());
    INFO(l.state);
    CHECK(l.state.rfind("corrupted", 0) == 0);
    CHECK(!l.render);
    CHECK(!fs::exists(cache.entry(inputs())));
    CHECK(cache.find(inputs()).state == "miss");
}

TEST_CASE("cache: disabled, nothing is read or written") {
    const auto dir = test::scratch("cache-off");
    const validate::ReferenceCache cache(dir / "c", false);
    cache.store(inputs(), render());
    CHECK(cache.find(inputs()).state == "off");
    CHECK(!fs::exists(dir / "c"));
}

TEST_CASE("cache: validate misses, then hits, then re-renders a corrupted entry, and --no-cache renders") {
    if (!test::have_povray()) return;
    const auto dir = test::scratch("cache-run");
    auto o = test::small_options(dir / "out", dir / "cache");
    o.scenes = {fs::path(SHADECHECK_SCENES) / "lambert-sphere.json"};
    auto state = [&] {
        const Json r = validate::run_validate(o);
        CHECK(validate::exit_code(r) == 0);
        for (const Json& x : r["scenes"][0]["renders"])
            if (x["id"] == "povray") return x.value("cache", std::string("?"));
        return std::string("none");
    };
    CHECK(state() == "miss");
    CHECK(state() == "hit");
    for (const auto& e : fs::directory_iterator(dir / "cache" / "povray")) {
        std::string bytes = test::slurp(e.path() / "image.exr");
        bytes[bytes.size() - 10] ^= 0x11;
        std::ofstream(e.path() / "image.exr", std::ios::binary) << bytes;
    }
    const std::string corrupted = state();
    CHECK_THAT(corrupted, Catch::StartsWith("corrupted") && Catch::Contains("SHA-256"));
    CHECK(state() == "hit");  // rendered again and stored
    o.use_cache = false;
    CHECK(state() == "off");
}
