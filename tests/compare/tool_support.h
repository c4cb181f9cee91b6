#pragma once
// The tests that run another program (Debian's idiff, POV-Ray) find it or
// fail loudly; with SHADECHECK_ALLOW_SKIP=1 the process exits 77 instead,
// which ctest counts as skipped.
#include <cstdlib>
#include <iostream>
#include <string>

#include "tests/support/command.h"

namespace compare_test {

inline void require_tool(const std::string& name, const std::string& package) {
    if (std::system(("command -v '" + name + "' >/dev/null 2>&1").c_str()) == 0) return;
    const char* allow = std::getenv("SHADECHECK_ALLOW_SKIP");
    if (allow && std::string(allow) == "1") {
        std::cerr << "SKIPPED (SHADECHECK_ALLOW_SKIP=1): " << name << " not found (Debian "
                  << package << ")\n";
        std::exit(77);
    }
    FAIL(name << " is required by this test: apt-get install " << package
              << " (or set SHADECHECK_ALLOW_SKIP=1 to skip)");
}

}  // namespace compare_test
