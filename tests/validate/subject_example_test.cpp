// End to end: the example renderer (examples/minimal-renderer) as the user's
// renderer of a validate run, with its fidelity file: it passes every
// built-in scene it implements (the others are SKIPPED with its rows' why),
// and with a planted mistake it fails the scenes that mistake changes.
#include <fmt/format.h>

#include <catch2/catch.hpp>
#include <string>

#include "tests/reference/command_support.h"
#include "tests/validate/subject_support.h"
#include "validate/validate.h"

using namespace shadecheck;
namespace fs = std::filesystem;
using validate::Json;

TEST_CASE("validate subject: the example renderer passes every built-in scene it implements") {
    const fs::path dir = test::scratch("example-pass");
    const Json results =
        validate::run_validate(test::subject_options(dir / "out", {test::example_subject("")}));
    int passed = 0, skipped = 0;
    for (const Json& s : results["scenes"]) {
        const std::string name = s["name"];
        INFO(name);
        for (const Json& c : s["comparisons"]) {
            const std::string id = c["id"], verdict = c["verdict"];
            if (id == "native.raytrace--mini") {
                INFO(c["reason"].get<std::string>());
                if (verdict == "SKIPPED") {
                    ++skipped;
                    // Only for the shapes its fidelity file says it lacks.
                    CHECK_THAT(c["reason"].get<std::string>(),
                               Catch::Contains("unsupported in mini: shape.teapot") ||
                                   Catch::Contains("unsupported in mini: shape.mesh"));
                } else {
                    CHECK(verdict == "PASS");
                    passed += verdict == "PASS";
                }
            }
            if (id == "native.raytrace--mini.objectId") CHECK(verdict == "PASS");
        }
    }
    std::printf("example renderer: %d built-in scenes passed, %d skipped (teapot or mesh)\n",
                passed, skipped);
    // Every scene with no teapot or OBJ mesh passes; the others are skipped.
    int without = 0, total = 0;
    for (const auto& f : fs::directory_iterator(SHADECHECK_SCENES)) {
        if (f.path().extension() != ".json") continue;
        ++total;
        const std::string text = test::slurp(f.path());
        without += text.find("\"teapot\"") == std::string::npos &&
                   text.find("\"mesh\"") == std::string::npos;
    }
    CHECK(passed == without);
    CHECK(passed + skipped == total);
    CHECK(passed > 0);
    CHECK(validate::exit_code(results) == 0);
}

TEST_CASE("validate subject: the example renderer with specular-double planted fails") {
    const fs::path dir = test::scratch("example-plant");
    validate::ValidateOptions o =
        test::subject_options(dir / "out", {test::example_subject("specular-double")});
    // phong-m11 has a highlight the plant doubles; lambert-sphere has none (ks = 0).
    o.scenes = {fs::path(SHADECHECK_SCENES) / "phong-m11.json",
                fs::path(SHADECHECK_SCENES) / "lambert-sphere.json"};
    const Json results = validate::run_validate(o);
    std::string phong, lambert;
    for (const Json& s : results["scenes"])
        for (const Json& c : s["comparisons"])
            if (c["id"] == "native.raytrace--mini")
                (s["name"] == "phong-m11" ? phong : lambert) = c["verdict"].get<std::string>();
    CHECK(phong == "FAILURE");
    CHECK(lambert == "PASS");
    CHECK(validate::exit_code(results) == 2);
}
