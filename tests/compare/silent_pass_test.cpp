// compare never passes silently (issue 13, "no silent pass"): a gate whose
// mask compared no pixels fails, naming the mask, and a threshold that would
// make a gate that can never fail (NaN anywhere, inf where inf is not "off")
// is refused as bad input before any work.
#include <fmt/format.h>
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "compare/compare.h"
#include "compare_test_images.h"
#include "tests/support/command.h"

namespace fs = std::filesystem;
using namespace compare_test;
using Catch::Detail::Approx;

namespace {

const cmp::Check* find_check(const cmp::CompareResult& r, const std::string& mask,
                             const std::string& test) {
    for (const auto& c : r.evaluation.checks)
        if (c.mask == mask && c.test == test) return &c;
    return nullptr;
}

/// A square scene with its object ids, and B = A plus `e` everywhere.
std::pair<cmp::Image, cmp::Image> square_pair(float e) {
    const SquareScene s = square_scene(32, 32, 0.6f, 0.1f);
    cmp::Image a = cmp::make_image(32, 32, {"R", "G", "B"}, s.rgb);
    a.object_id = s.id;
    cmp::Image b = a;
    for (float& v : b.pixels) v += e;
    return {a, b};
}

using Result = shadecheck::test::CommandResult;

fs::path scratch() {
    static const fs::path dir = shadecheck::test::scratch_dir("compare-silent");
    return dir;
}

Result run(const std::string& args) {
    return shadecheck::test::run_program(SHADECHECK_BINARY, "compare " + args, scratch());
}

std::string path(const std::string& name) {
    return fmt::format("'{}'", (scratch() / name).string());
}

/// A and B (B 0.01 brighter: a FAILURE at --fail 1e-3), 24x16 RGB, and an all-black mask.
std::string failing_pair() {
    cmp::Image a = textured(24, 16), b = a;
    for (float& v : b.pixels) v += 0.01f;
    write_image(scratch() / "a.exr", a);
    write_image(scratch() / "b.exr", b);
    write_image(scratch() / "black.exr", constant(24, 16, 0.0f));
    return path("a.exr") + " " + path("b.exr");
}

}  // namespace

TEST_CASE("gates: a gate whose mask compared no pixels fails, naming the mask") {
    const cmp::Image a = constant(8, 8, 0.5f), b = constant(8, 8, 0.9f);
    cmp::CompareOptions o;
    o.user_mask = std::vector<std::uint8_t>(64, 0);  // an all-black --mask
    const cmp::CompareResult r = cmp::compare_images(a, b, o);
    CHECK(r.evaluation.verdict == cmp::Verdict::fail);
    const cmp::Check* c = find_check(r, "all", "mask");
    REQUIRE(c);
    CHECK(c->outcome == cmp::Verdict::fail);
    CHECK_THAT(c->message,
               Catch::StartsWith("all: compared no pixels (the mask is empty: pixels in --mask"));
    // Its other tests would be vacuous and are not listed as passes.
    CHECK_FALSE(find_check(r, "all", "fail"));
    // One pixel in the mask is enough to be judged on it.
    (*o.user_mask)[9] = 1;
    const cmp::CompareResult one = cmp::compare_images(a, b, o);
    CHECK(one.evaluation.verdict == cmp::Verdict::fail);
    CHECK(find_check(one, "all", "fail")->outcome == cmp::Verdict::fail);
    CHECK_FALSE(find_check(one, "all", "mask"));
}

TEST_CASE("gates: --ignore-edges wider than the image leaves 'all' empty, which fails") {
    auto [a, b] = square_pair(0.0f);  // identical: only the empty mask can fail
    cmp::CompareOptions o;
    o.ignore_edges = 1;
    CHECK(cmp::compare_images(a, b, o).evaluation.verdict == cmp::Verdict::pass);
    o.ignore_edges = 100;
    const cmp::CompareResult r = cmp::compare_images(a, b, o);
    CHECK(r.evaluation.verdict == cmp::Verdict::fail);
    REQUIRE(find_check(r, "all", "mask"));
    CHECK_THAT(
        find_check(r, "all", "mask")->message,
        Catch::Contains("compared no pixels") && Catch::Contains("within 100 px of a silhouette"));
}

TEST_CASE(
    "gates: a per-mask gate on an empty interior fails, an empty mask without a gate does not") {
    // No object covers a pixel: every id is 0, so interior and silhouette are empty.
    cmp::Image a = constant(16, 16, 0.2f);
    a.object_id = std::vector<float>(256, 0.0f);
    const cmp::Image b = a;
    REQUIRE(cmp::compare_images(a, b).evaluation.verdict == cmp::Verdict::pass);
    cmp::GateSet g;
    cmp::apply_gate_spec(g, "interior:fail=1e-5");
    const cmp::CompareResult r = cmp::compare_images(a, b, {}, g);
    CHECK(r.evaluation.verdict == cmp::Verdict::fail);
    REQUIRE(find_check(r, "interior", "mask"));
    CHECK_THAT(find_check(r, "interior", "mask")->message,
               Catch::StartsWith("interior: compared no pixels (the mask is empty"));
    CHECK_FALSE(find_check(r, "silhouette", "mask"));  // no gate on it
}

TEST_CASE("gates: a mask whose every pixel is NaN compared no pixels, even with NaN allowed") {
    const cmp::Image a = constant(4, 4, 0.5f);
    cmp::Image b = a;
    for (float& v : b.pixels) v = std::numeric_limits<float>::quiet_NaN();
    cmp::GateSet g;
    g.allow_nonfinite = true;
    const cmp::CompareResult r = cmp::compare_images(a, b, {}, g);
    CHECK(r.evaluation.verdict == cmp::Verdict::fail);
    REQUIRE(find_check(r, "all", "mask"));
    CHECK_THAT(find_check(r, "all", "mask")->message,
               Catch::Contains("none of its 16 pixels is finite"));
}

TEST_CASE(
    "gates: a NaN threshold set through the library fails its gate instead of passing everything") {
    const cmp::Image a = constant(4, 4, 0.5f), b = constant(4, 4, 0.9f);
    cmp::GateSet g;
    g.masks["all"].fail = std::numeric_limits<double>::quiet_NaN();
    const cmp::CompareResult r = cmp::compare_images(a, b, {}, g);
    CHECK(r.evaluation.verdict == cmp::Verdict::fail);
    REQUIRE(find_check(r, "all", "gate"));
    CHECK_THAT(find_check(r, "all", "gate")->message, Catch::Contains("fail is NaN"));
}

TEST_CASE(
    "gates: a gate value that could never fail is refused, inf and off keep their documented "
    "meaning") {
    for (const char* key :
         {"fail", "warn", "fail-percent", "warn-percent", "hard-fail", "hard-warn", "fail-relative",
          "warn-relative", "fail-flip", "warn-flip"}) {
        INFO(key);
        for (const char* text : {"nan", "NaN", "-nan", "nan(1)", "-1", "", "1e-5x"})
            CHECK_THROWS_AS(cmp::parse_gate_value(key, text), std::invalid_argument);
        CHECK(cmp::parse_gate_value(key, "0.25") == Approx(0.25));
        CHECK(cmp::parse_gate_value(key, "0") == 0.0);
    }
    CHECK_THROWS_WITH(cmp::parse_gate_value("fail", "nan"),
                      Catch::Contains("NaN threshold") && Catch::Contains("got 'nan'"));
    // Tests whose off state is +inf: inf and off switch them off.
    for (const char* key : {"hard-fail", "hard-warn", "fail-flip", "warn-flip"})
        for (const char* text : {"inf", "off", "OFF", "infinity"}) {
            INFO(key << " " << text);
            CHECK(std::isinf(cmp::parse_gate_value(key, text)));
        }
    // The others would never be exceeded at inf.
    for (const char* key :
         {"fail", "warn", "fail-percent", "warn-percent", "fail-relative", "warn-relative"})
        for (const char* text : {"inf", "infinity", "1e999"}) {
            INFO(key << " " << text);
            CHECK_THROWS_WITH(cmp::parse_gate_value(key, text), Catch::Contains("can never fail"));
        }
    for (const char* key : {"fail", "warn", "fail-percent", "warn-percent"})
        CHECK_THROWS_AS(cmp::parse_gate_value(key, "off"), std::invalid_argument);
    // off for a relative limit is its default: no relative test.
    CHECK(cmp::parse_gate_value("fail-relative", "off") == 0.0);
    // A percentage of pixels is at most 100.
    CHECK(cmp::parse_gate_value("fail-percent", "100") == Approx(100));
    CHECK_THROWS_WITH(cmp::parse_gate_value("warn-percent", "100.5"),
                      Catch::Contains("from 0 to 100"));
    // --mask-gate goes through the same rules and says which spec is bad.
    cmp::GateSet g;
    CHECK_THROWS_WITH(cmp::apply_gate_spec(g, "interior:fail=nan"),
                      Catch::Contains("--mask-gate 'interior:fail=nan'") && Catch::Contains("NaN"));
    CHECK_THROWS_AS(cmp::apply_gate_spec(g, "interior:warn=inf"), std::invalid_argument);
    cmp::apply_gate_spec(g, "interior:hard-fail=off,fail-relative=off");
    CHECK(std::isinf(g.masks["interior"].hard_fail));
    CHECK(g.masks["interior"].fail_relative == 0.0);
}

TEST_CASE("compare cli: --fail nan is a usage error before any work, never a WARNING or PASS") {
    const std::string ab = failing_pair();
    REQUIRE(run(ab + " --fail 1e-3").exit_code == 2);  // what NaN turned into a pass
    for (const char* flags : {"--fail nan", "--warn nan --fail 1", "--fail-percent nan --fail 1e-3",
                              "--hard-fail nan", "--fail-relative nan", "--fail-flip nan",
                              "--mask-gate all:fail=nan", "--mask-gate interior:warn=NaN"}) {
        INFO(flags);
        const Result r = run(ab + " " + flags + " --json " + path("nan.json"));
        CHECK(r.exit_code == 105);  // CLI11's validation error: docs/cli.md
        CHECK_THAT(r.err, Catch::Contains("NaN"));
        CHECK(r.out.find("PASS") == std::string::npos);
        CHECK(!fs::exists(scratch() / "nan.json"));  // no work was done
    }
}

TEST_CASE(
    "compare cli: an infinite --fail, --warn or percentage is refused, --hard-fail inf is off") {
    const std::string ab = failing_pair();
    for (const char* flags : {"--fail inf", "--warn inf --fail 1", "--fail-percent inf --fail 1e-3",
                              "--fail-relative inf --fail 1e-3", "--fail-percent 150 --fail 1e-3",
                              "--mask-gate all:fail=off"}) {
        INFO(flags);
        const Result r = run(ab + " " + flags);
        CHECK(r.exit_code == 105);
        CHECK_THAT(r.err, Catch::Contains("expected"));
    }
    // Off where off is documented: the other gates still judge.
    CHECK(run(ab + " --fail 1e-3 --hard-fail inf --fail-flip inf").exit_code == 2);
    CHECK(run(ab + " --fail 1 --warn 1 --hard-fail off --mask-gate all:hard-warn=off").exit_code ==
          0);
}

TEST_CASE(
    "compare cli: an all-black --mask or a huge --ignore-edges fails (exit 2) naming the mask") {
    const std::string ab = failing_pair();
    const Result black = run(ab + " --fail 1 --warn 1 --mask " + path("black.exr"));
    INFO(black.out << black.err);
    CHECK(black.exit_code == 2);
    CHECK_THAT(black.out,
               Catch::Contains("all: compared no pixels") && Catch::EndsWith("FAILURE\n"));

    const SquareScene s = square_scene(24, 16, 0.6f, 0.1f);
    std::vector<float> px;
    for (std::size_t p = 0; p < s.id.size(); ++p) {
        for (int c = 0; c < 3; ++c) px.push_back(s.rgb[p * 3 + std::size_t(c)]);
        px.push_back(s.id[p]);
    }
    write_image(scratch() / "ids.exr", 24, 16, {"R", "G", "B", "objectId"}, px);
    const std::string same = path("ids.exr") + " " + path("ids.exr");
    CHECK(run(same + " --ignore-edges 1").exit_code == 0);
    const Result wide = run(same + " --ignore-edges 1000");
    INFO(wide.out);
    CHECK(wide.exit_code == 2);
    CHECK_THAT(wide.out, Catch::Contains("all: compared no pixels"));
}
