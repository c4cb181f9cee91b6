// `shadecheck compare --fidelity`: native against POV-Ray of one built-in
// scene, gated by the table `reference` wrote, reaches validate's verdict
// on the same scene, where compare's default gate (1e-6 everywhere) fails.
#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include <catch2/catch.hpp>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tool_support.h"

namespace fs = std::filesystem;

namespace {

fs::path scratch() {
    static const fs::path dir = shadecheck::test::scratch_dir("compare-fidelity");
    return dir;
}

std::string q(const fs::path& p) {
    return "'" + p.string() + "'";
}

shadecheck::test::CommandResult shadecheck_run(const std::string& args) {
    return shadecheck::test::run_program(SHADECHECK_BINARY, args, scratch());
}

/// The gating comparison of native raytrace against POV-Ray in results.json.
nlohmann::json validate_comparison(const fs::path& results) {
    const auto j = nlohmann::json::parse(shadecheck::test::slurp(results));
    for (const auto& item : j.at("scenes"))
        for (const auto& c : item.value("comparisons", nlohmann::json::array()))
            if (c.at("a") == "native.raytrace" && c.at("b") == "povray") return c;
    FAIL("no native.raytrace--povray comparison in " << results);
    return {};
}

}  // namespace

TEST_CASE("compare --fidelity: native against POV-Ray agrees with validate") {
    compare_test::require_tool("povray", "povray");
    const fs::path scene = fs::path(SHADECHECK_SCENES) / "lambert-sphere.json";
    const fs::path native = scratch() / "native.exr", pov = scratch() / "pov.exr",
                   table = scratch() / "pov.fidelity.json", out = scratch() / "validate";
    REQUIRE(shadecheck_run(fmt::format("render {} --method raytrace -q -o {}", q(scene), q(native)))
                .exit_code == 0);
    const auto ref = shadecheck_run(fmt::format("reference povray {} -q -o {}", q(scene), q(pov)));
    INFO(ref.out << ref.err);
    REQUIRE(ref.exit_code == 0);
    REQUIRE(fs::exists(table));
    const auto v = shadecheck_run(fmt::format(
        "validate {} --renderers native,povray --no-cache --no-chart --no-atlas -q --out {}",
        q(scene), q(out)));
    INFO(v.out << v.err);
    const nlohmann::json rec = validate_comparison(out / "results.json");
    const std::string verdict = rec.at("verdict");
    const int expected = verdict == "PASS" ? 0 : verdict == "WARNING" ? 1 : 2;
    CHECK(expected == 0);  // the scene is one validate passes

    const std::string pair = q(native) + " " + q(pov);
    const auto plain = shadecheck_run("compare " + pair);
    INFO(plain.out << plain.err);
    CHECK(plain.exit_code == 2);

    for (const std::string& scene_flag : {std::string(), " --scene " + q(scene)}) {
        const auto fid = shadecheck_run("compare " + pair + " --fidelity " + q(table) + scene_flag +
                                        " --json " + q(scratch() / "fid.json"));
        INFO(scene_flag << "\n" << fid.out << fid.err);
        CHECK(fid.exit_code == expected);
        const auto j = nlohmann::json::parse(shadecheck::test::slurp(scratch() / "fid.json"));
        bool region = false;
        for (const auto& c : j.at("checks")) region |= c.at("mask") == "fidelity";
        CHECK(region);
    }
    // The table's bounds are what gate: B off by 1e-4 everywhere fails this
    // table and passes one with a scene-wide absolute bound of 1e-3 added.
    auto in = OIIO::ImageInput::open(pov.string());
    REQUIRE(in);
    const OIIO::ImageSpec spec = in->spec();
    std::vector<float> px(std::size_t(spec.image_pixels()) * std::size_t(spec.nchannels));
    REQUIRE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data()));
    for (float& value : px) value += 1e-4f;
    const fs::path off = scratch() / "pov-off.exr";
    auto writer = OIIO::ImageOutput::create(off.string());
    REQUIRE((writer && writer->open(off.string(), spec) &&
             writer->write_image(OIIO::TypeDesc::FLOAT, px.data()) && writer->close()));
    const std::string off_pair = q(native) + " " + q(off);
    CHECK(shadecheck_run("compare " + off_pair + " --fidelity " + q(table)).exit_code == 2);
    auto t = nlohmann::json::parse(shadecheck::test::slurp(table));
    t["entries"].push_back({{"feature", "test.slack"},
                            {"subject", ""},
                            {"status", "approximate"},
                            {"why", "a bound added by the test"},
                            {"bound", {{"value", 1e-3}, {"kind", "absolute"}}}});
    std::ofstream(scratch() / "loose.fidelity.json") << t.dump();
    const auto loose = shadecheck_run("compare " + off_pair + " --fidelity " +
                                      q(scratch() / "loose.fidelity.json"));
    INFO(loose.out << loose.err);
    CHECK(loose.exit_code == 0);
    // --fidelity replaces the global gates: both together are a usage error.
    CHECK(shadecheck_run("compare " + pair + " --fidelity " + q(table) + " --fail 1").exit_code >=
          100);
}
