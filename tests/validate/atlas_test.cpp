// The failure atlas: each regime's scene fails the way theory says (its
// expectation holds), its images and error maps are written, and nothing
// produces a NaN. One test case per regime, so ctest runs them in parallel.
#include <deque>

#include "tests/validate/validate_support.h"
#include "validate/run_context.h"

using namespace shadecheck;
namespace fs = std::filesystem;
using validate::Json;

namespace {

void check_regime(const validate::Item& item) {
    const auto dir = test::scratch("atlas-" + item.name);
    validate::ValidateOptions o;
    o.out = dir;
    o.scenes_dir = SHADECHECK_SCENES;
    validate::Context c(o, validate::ReferenceCache(dir / "cache", false));
    const Json r = validate::run_atlas(c, item);
    INFO(r.dump(2));
    CHECK(r["verdict"] == "PASS");
    CHECK(!r["expected"].get<std::string>().empty());
    CHECK(!r["why"].get<std::string>().empty());
    CHECK(!r["reason"].get<std::string>().empty());
    REQUIRE(r["images"].size() >= 2);
    bool has_error_map = false;
    for (const Json& img : r["images"]) {
        CHECK(fs::file_size(dir / img["file"].get<std::string>()) > 0);
        has_error_map |= img["label"].get<std::string>().find("|B−A|") != std::string::npos;
    }
    CHECK(has_error_map);
}

struct RegimeCheck : Catch::ITestInvoker {
    validate::Item item;
    explicit RegimeCheck(validate::Item i) : item(std::move(i)) {}
    void invoke() const override { check_regime(item); }
};

const bool registered = [] {
    static std::deque<std::string> names;
    static std::deque<Catch::AutoReg> regs;
    for (const validate::Item& item :
         validate::atlas_items(fs::path(SHADECHECK_SCENES) / "atlas")) {
        names.push_back("atlas: " + item.name + " fails as theory says");
        regs.emplace_back(new RegimeCheck(item), CATCH_INTERNAL_LINEINFO, "",
                          Catch::NameAndTags{names.back(), "[atlas]"});
    }
    return true;
}();

}  // namespace

TEST_CASE("atlas: every regime has a scene file under scenes/atlas") {
    const auto items = validate::atlas_items(fs::path(SHADECHECK_SCENES) / "atlas");
    CHECK(items.size() == 10);
    for (const auto& i : items) CHECK(fs::exists(i.file));
}

TEST_CASE(
    "atlas: gouraud-screen-space without a usable GL says so and lists GL's status, so that the "
    "run can make it an ERROR") {
    const auto dir = test::scratch("atlas-no-gl");
    validate::ValidateOptions o;
    o.out = dir;
    o.scenes_dir = SHADECHECK_SCENES;
    validate::Context c(o, validate::ReferenceCache(dir / "cache", false));
    validate::ReferenceState gl;
    gl.ref = validate::make_gl({dir / "no-such-worker"});
    gl.available = false;
    gl.reason = "the worker is missing";
    c.references.push_back(std::move(gl));
    const validate::Item item{"atlas", "gouraud-screen-space",
                              fs::path(SHADECHECK_SCENES) / "atlas" / "gouraud-screen-space.json"};
    const Json r = validate::run_atlas(c, item);
    INFO(r.dump(2));
    CHECK(r["verdict"] == "PASS");  // native's part holds; run.cpp's require_renderers decides
    CHECK_THAT(r["reason"].get<std::string>(),
               Catch::Contains("GL not compared: the worker is missing"));
    REQUIRE(r["reference_status"].size() == 1);
    CHECK(r["reference_status"][0]["renderer"] == "gl");
    CHECK(r["reference_status"][0]["status"] == "skipped");
}
