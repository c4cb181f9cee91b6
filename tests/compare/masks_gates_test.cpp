// Masks from object ids, per-mask gates, and gate semantics (warnings are
// always evaluated).
#include <catch2/catch.hpp>

#include "compare/compare.h"
#include "compare_test_images.h"

using namespace compare_test;
using Catch::Detail::Approx;

namespace {

const cmp::Check* find_check(const cmp::CompareResult& r, const std::string& mask,
                             const std::string& test) {
    for (const auto& c : r.evaluation.checks)
        if (c.mask == mask && c.test == test) return &c;
    return nullptr;
}

/// A and B of a square scene; B has error `e` on every silhouette pixel only.
std::pair<cmp::Image, cmp::Image> silhouette_error_pair(float e) {
    const SquareScene s = square_scene(32, 32, 0.6f, 0.1f);
    cmp::Image a = cmp::make_image(32, 32, {"R", "G", "B"}, s.rgb);
    a.object_id = s.id;
    cmp::Image b = a;
    const std::vector<cmp::Mask> masks = cmp::masks_from_object_id(s.id, 32, 32);
    for (std::size_t p = 0; p < a.pixel_count(); ++p)
        if (masks[1].in[p])
            for (int c = 0; c < 3; ++c) b.pixels[p * 3 + std::size_t(c)] += e;
    return {a, b};
}

}  // namespace

TEST_CASE("masks: object ids split pixels into disjoint interior, silhouette and background") {
    const SquareScene s = square_scene(16, 16, 1.0f, 0.0f);
    const std::vector<cmp::Mask> m = cmp::masks_from_object_id(s.id, 16, 16);
    REQUIRE(m.size() == 3);
    // The square is 8x8 at [4,12): silhouette = its border ring and the ring outside it.
    CHECK(m[0].count() == 6 * 6);
    CHECK(m[1].count() == 8 * 8 - 6 * 6 + 10 * 10 - 8 * 8);
    CHECK(m[2].count() == 256 - 10 * 10);
    for (std::size_t p = 0; p < 256; ++p) REQUIRE(m[0].in[p] + m[1].in[p] + m[2].in[p] == 1);
}

TEST_CASE(
    "masks: an error confined to silhouettes fails the silhouette gate and passes the interior "
    "gate") {
    auto [a, b] = silhouette_error_pair(0.05f);
    cmp::GateSet gates;
    cmp::apply_gate_spec(gates, "interior:fail=1e-4,warn=1e-4");
    cmp::apply_gate_spec(gates, "silhouette:fail=1e-2,fail-percent=10");
    const cmp::CompareResult r = cmp::compare_images(a, b, {}, gates);
    REQUIRE(find_check(r, "interior", "fail"));
    REQUIRE(find_check(r, "silhouette", "fail"));
    CHECK(find_check(r, "interior", "fail")->outcome == cmp::Verdict::pass);
    CHECK(find_check(r, "interior", "warn")->outcome == cmp::Verdict::pass);
    CHECK(find_check(r, "silhouette", "fail")->outcome == cmp::Verdict::fail);
    CHECK(r.evaluation.verdict == cmp::Verdict::fail);
    CHECK(cmp::find_mask(r, "interior")->metrics.max_abs.error == 0.0);
    CHECK(cmp::find_mask(r, "silhouette")->metrics.max_abs.error == Approx(0.05).epsilon(1e-4));
}

TEST_CASE("masks: --ignore-edges leaves pixels near silhouettes out of 'all'") {
    auto [a, b] = silhouette_error_pair(0.05f);
    cmp::CompareOptions o;
    o.ignore_edges = 1;
    const cmp::CompareResult r = cmp::compare_images(a, b, o);
    CHECK(cmp::find_mask(r, "all")->metrics.max_abs.error == 0.0);
    CHECK(r.evaluation.verdict == cmp::Verdict::pass);
    CHECK(cmp::find_mask(r, "silhouette")->metrics.max_abs.error == Approx(0.05).epsilon(1e-4));
}

TEST_CASE("masks: --ignore-edges without object ids is an input error") {
    cmp::CompareOptions o;
    o.ignore_edges = 2;
    CHECK_THROWS_AS(cmp::compare_images(constant(8, 8, 0), constant(8, 8, 0), o),
                    shadecheck::Error);
}

TEST_CASE("masks: a user mask restricts every metric to its pixels") {
    cmp::Image a = constant(4, 4, 0.0f), b = constant(4, 4, 0.0f);
    b.pixels[0] = 1.0f;  // pixel (0,0) differs
    cmp::CompareOptions o;
    o.user_mask = std::vector<std::uint8_t>(16, 1);
    (*o.user_mask)[0] = 0;
    const cmp::CompareResult r = cmp::compare_images(a, b, o);
    CHECK(cmp::find_mask(r, "all")->metrics.mask_pixels == 15);
    CHECK(r.evaluation.verdict == cmp::Verdict::pass);
}

TEST_CASE("masks: a gate on a mask that does not exist fails, naming why") {
    cmp::GateSet gates;
    cmp::apply_gate_spec(gates, "interior:fail=1");
    const cmp::CompareResult r =
        cmp::compare_images(constant(8, 8, 0), constant(8, 8, 0), {}, gates);
    REQUIRE(find_check(r, "interior", "mask"));
    CHECK(r.evaluation.verdict == cmp::Verdict::fail);
    CHECK_THAT(find_check(r, "interior", "mask")->message, Catch::Contains("no object ids"));
}

TEST_CASE("gates: warnings are evaluated even when nothing fails") {
    const cmp::Image a = constant(10, 10, 0.5f);
    cmp::Image b = a;
    b.pixels[0] = 0.51f;  // one pixel of 100 off by 0.01
    cmp::GateSet g;
    g.masks["all"].fail = 0.1;
    g.masks["all"].warn = 0.001;
    CHECK(cmp::compare_images(a, b, {}, g).evaluation.verdict == cmp::Verdict::warn);
    g.masks["all"].warn_percent = 1.0;  // 1% allowed: exactly one pixel is not more than 1%
    CHECK(cmp::compare_images(a, b, {}, g).evaluation.verdict == cmp::Verdict::pass);
}

TEST_CASE("gates: a failure does not hide the warnings") {
    const cmp::Image a = constant(10, 10, 0.5f), b = constant(10, 10, 0.6f);
    cmp::GateSet g;
    g.masks["all"].fail = 0.01;
    g.masks["all"].hard_warn = 0.05;
    const cmp::CompareResult r = cmp::compare_images(a, b, {}, g);
    CHECK(r.evaluation.verdict == cmp::Verdict::fail);
    REQUIRE(find_check(r, "all", "hard-warn"));
    CHECK(find_check(r, "all", "hard-warn")->outcome == cmp::Verdict::warn);
}

TEST_CASE("gates: hard-fail fails on one pixel even when the percentage is allowed") {
    const cmp::Image a = constant(10, 10, 0.5f);
    cmp::Image b = a;
    b.pixels[3] = 0.9f;
    cmp::GateSet g;
    g.masks["all"].fail = 0.01;
    g.masks["all"].fail_percent = 5;
    g.masks["all"].warn = 1;
    CHECK(cmp::compare_images(a, b, {}, g).evaluation.verdict == cmp::Verdict::pass);
    g.masks["all"].hard_fail = 0.2;
    CHECK(cmp::compare_images(a, b, {}, g).evaluation.verdict == cmp::Verdict::fail);
}

TEST_CASE("gates: --fail-relative lets large values differ by a small fraction") {
    const cmp::Image a = constant(4, 4, 10.0f), b = constant(4, 4, 10.01f);
    cmp::GateSet g;
    g.masks["all"].fail = 1e-3;
    g.masks["all"].warn = 1;
    CHECK(cmp::compare_images(a, b, {}, g).evaluation.verdict == cmp::Verdict::fail);
    g.masks["all"].fail_relative = 0.01;  // 0.1% < 1%
    CHECK(cmp::compare_images(a, b, {}, g).evaluation.verdict == cmp::Verdict::pass);
}

TEST_CASE("gates: NaN or Inf pixels fail unless allowed, and are reported either way") {
    const cmp::Image a = constant(4, 4, 0.5f);
    cmp::Image b = a;
    b.pixels[5] = std::numeric_limits<float>::quiet_NaN();
    cmp::GateSet g;
    const cmp::CompareResult r = cmp::compare_images(a, b, {}, g);
    CHECK(r.evaluation.verdict == cmp::Verdict::fail);
    CHECK_FALSE(r.findings.empty());
    g.allow_nonfinite = true;
    CHECK(cmp::compare_images(a, b, {}, g).evaluation.verdict == cmp::Verdict::pass);
}

TEST_CASE("gates: --mask-gate starts from the global gate and rejects unknown keys and values") {
    cmp::GateSet g;
    g.masks["all"].fail = 0.5;
    g.masks["all"].fail_percent = 3;
    cmp::apply_gate_spec(g, "interior:fail=1e-5,hard-fail=inf");
    CHECK(g.masks["interior"].fail == Approx(1e-5));
    CHECK(g.masks["interior"].fail_percent == Approx(3));
    CHECK(std::isinf(g.masks["interior"].hard_fail));
    CHECK_THROWS_AS(cmp::apply_gate_spec(g, "interior"), std::invalid_argument);
    CHECK_THROWS_AS(cmp::apply_gate_spec(g, "interior:tolerance=1"), std::invalid_argument);
    CHECK_THROWS_AS(cmp::apply_gate_spec(g, "interior:fail=-1"), std::invalid_argument);
    CHECK_THROWS_AS(cmp::apply_gate_spec(g, "interior:fail=1e-5x"), std::invalid_argument);
}
