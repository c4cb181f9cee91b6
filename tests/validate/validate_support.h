#pragma once
// Shared by the validate tests: small suites in scratch folders, run through
// the library with a private cache, and a POV-Ray check that fails loudly
// unless SHADECHECK_ALLOW_SKIP=1.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/command.h"
#include "validate/validate.h"

namespace shadecheck::test {

namespace fs = std::filesystem;

inline fs::path scratch(const std::string& name) {
    return fresh_dir("validate-test", name);
}

inline validate::Json read_json(const fs::path& p) {
    return validate::Json::parse(slurp(p));
}

/// A folder holding copies of some built-in scenes: a small "built-in suite".
inline fs::path small_suite(const fs::path& dir, const std::vector<std::string>& names) {
    fs::create_directories(dir);
    for (const auto& n : names)
        fs::copy_file(fs::path(SHADECHECK_SCENES) / (n + ".json"), dir / (n + ".json"));
    return dir;
}

/// Options for a small, quick run: 32 rows, native and POV-Ray, a private cache.
inline validate::ValidateOptions small_options(const fs::path& out, const fs::path& cache) {
    validate::ValidateOptions o;
    o.scenes_dir = SHADECHECK_SCENES;
    o.renderers = {"native", "povray"};
    o.out = out;
    o.cache_dir = cache;
    o.max_height = 32;
    o.jobs = 2;
    o.chart = o.atlas = false;
    return o;
}

/// True when POV-Ray is on PATH; otherwise fails the test unless skipping is allowed.
inline bool have_povray() {
    if (std::system("povray --version >/dev/null 2>&1") == 0) return true;
    const char* allow = std::getenv("SHADECHECK_ALLOW_SKIP");
    if (allow && std::string(allow) == "1") {
        WARN("SKIPPED: POV-Ray not found (SHADECHECK_ALLOW_SKIP=1)");
        return false;
    }
    FAIL("POV-Ray not found: install Debian's povray (make deps), or set SHADECHECK_ALLOW_SKIP=1");
    return false;
}

}  // namespace shadecheck::test
