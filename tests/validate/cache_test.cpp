// The reference cache: a hit returns what was stored, any change of a key
// input is a miss, a corrupted entry is detected, removed and rendered again,
// --no-cache reads and writes nothing.
#include <fmt/format.h>

#include "tests/validate/validate_support.h"
#include "validate/cache.h"

#include <sys/stat.h>

#include <chrono>

#include "exporters/blender/exporter.h"
#include "reference/runner_identity.h"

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

TEST_CASE(
    "cache: a stored render is a verified hit with the same pixels, terms, fidelity and "
    "provenance") {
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

TEST_CASE(
    "cache: changing the scene content, exporter version, renderer version or settings is a miss") {
    const auto dir = test::scratch("cache-keys");
    const validate::ReferenceCache cache(dir, true);
    cache.store(inputs(), render());
    auto a = inputs();
    a.content_sha256 = std::string(64, 'b');
    auto b = inputs();
    b.exporter_version = 2;
    auto c = inputs();
    c.renderer_version = "3.7.0.11";
    auto d = inputs();
    d.settings = "precision=half";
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

TEST_CASE(
    "cache: validate misses, then hits, then re-renders a corrupted entry, and --no-cache "
    "renders") {
    if (!test::have_povray()) return;
    const auto dir = test::scratch("cache-run");
    auto o = test::small_options(dir / "out", dir / "cache");
    o.scenes = {fs::path(SHADECHECK_SCENES) / "lambert-sphere.json"};
    // Each run looks the reference up: no record reused from the item store
    // (item_store_test shows that a reuse checks these entries too).
    o.reuse = false;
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

namespace {

validate::CacheKeyInputs blender_inputs() {
    return {"blender", "3.4.1", "cycles", "unit", 1, std::string(64, 'a')};
}

/// The built-in driver with one byte changed.
std::string changed_driver() {
    std::string d = exporters::blender::driver_source();
    d[d.size() / 2] ^= 0x01;
    return d;
}

}  // namespace

TEST_CASE("cache: the key covers the Blender driver text, so one changed byte of it is a miss") {
    const auto dir = test::scratch("cache-driver");
    const std::string driver = exporters::blender::driver_source();
    const validate::ReferenceCache current(dir, true);
    const validate::ReferenceCache changed(dir, true, [](const std::string& renderer) {
        return renderer == "blender" ? reference::blender_runner_identity(changed_driver())
                                     : reference::runner_identity(renderer);
    });
    // The default key is the one of the built-in driver.
    CHECK(validate::cache_key(blender_inputs()) ==
          validate::cache_key(blender_inputs(), reference::blender_runner_identity(driver)));
    CHECK(validate::cache_key(blender_inputs(), reference::blender_runner_identity(driver)) !=
          validate::cache_key(blender_inputs(),
                              reference::blender_runner_identity(changed_driver())));
    current.store(blender_inputs(), render());
    CHECK(current.find(blender_inputs()).state == "hit");
    CHECK(changed.find(blender_inputs()).state == "miss");  // never the old driver's image
    CHECK(current.entry(blender_inputs()) != changed.entry(blender_inputs()));
    const Json prov = test::read_json(current.entry(blender_inputs()) / "provenance.json");
    CHECK(prov["inputs"]["runner_sha256"].get<std::string>().size() == 64);
}

TEST_CASE("cache: the key covers the runner's version and the POV-Ray runner's settings") {
    const std::string base = reference::povray_runner_identity();
    CHECK_THAT(base, Catch::Contains(fmt::format("povray-runner/{}", reference::kRunnerVersion)));
    reference::PovrayOptions half;
    half.precision = reference::Precision::half;
    reference::PovrayOptions given;
    given.exposure = 2.5;
    reference::PovrayOptions threads;
    threads.threads = 7;  // threads and timeouts do not change an image
    threads.timeout_seconds = 5;
    const auto key = [](const std::string& runner) {
        return validate::cache_key(inputs(), runner);
    };
    CHECK(key(base) == validate::cache_key(inputs()));
    CHECK(key(reference::povray_runner_identity(half)) != key(base));
    CHECK(key(reference::povray_runner_identity(given)) != key(base));
    CHECK(key(reference::povray_runner_identity(threads)) == key(base));
    std::string older = base;
    older.replace(older.find("povray-runner/"), 15,
                  fmt::format("povray-runner/{}", reference::kRunnerVersion - 1));
    CHECK(key(older) != key(base));
}

TEST_CASE(
    "cache: a FIFO, a link to /dev/zero or an oversized file in an entry is refused at once and "
    "the entry rendered again") {
    const auto dir = test::scratch("cache-hostile");
    const validate::ReferenceCache cache(dir, true);
    const auto replace = [&](const std::string& name, const std::string& how) {
        cache.store(inputs(), render());
        const fs::path f = cache.entry(inputs()) / name;
        fs::remove(f);
        if (how == "fifo") REQUIRE(mkfifo(f.c_str(), 0600) == 0);
        if (how == "zero") fs::create_symlink("/dev/zero", f);
        if (how == "huge") {
            std::ofstream(f).close();
            fs::resize_file(f, std::uintmax_t(3) << 30);  // sparse: no disk used
        }
    };
    for (const std::string name : {"provenance.json", "image.exr", "term-0.exr"}) {
        for (const std::string how : {"fifo", "zero", "huge"}) {
            INFO(name << " as " << how);
            replace(name, how);
            const auto start = std::chrono::steady_clock::now();
            const validate::CacheLookup l = cache.find(inputs());
            const double seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            INFO(l.state);
            CHECK(l.state.rfind("corrupted", 0) == 0);
            CHECK_THAT(l.state,
                       Catch::Contains(how == "fifo"   ? "it is a FIFO, not a regular file"
                                       : how == "zero" ? "it is a symbolic link, not a regular file"
                                                       : "more than the limit of"));
            CHECK(seconds < 5);
            CHECK(!fs::exists(fs::symlink_status(cache.entry(inputs()))));
        }
    }
    // An entry folder that is a link is never followed.
    const fs::path elsewhere = dir / "elsewhere";
    fs::create_directories(elsewhere);
    fs::create_directories(cache.entry(inputs()).parent_path());
    fs::create_directory_symlink(elsewhere, cache.entry(inputs()));
    CHECK(cache.find(inputs()).state.rfind("corrupted", 0) == 0);
    CHECK(fs::exists(elsewhere));
}
