#pragma once
// Shared by the tests that run the real Blender: finding it (or skipping,
// when the run allows it), rendering many small scenes in one Blender process
// (start-up costs seconds), and comparing with the native renderer.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <iostream>
#include <optional>

#include "exporters/blender/exporter.h"
#include "reference/blender.h"
#include "tests/reference/povray_support.h"

namespace shadecheck::test {

/// Fails the test loudly when Blender is missing, unless SHADECHECK_ALLOW_SKIP=1,
/// in which case the whole process exits with kSkipExitCode (ctest: skipped).
inline void require_blender() {
    static const bool found = [] {
        try {
            reference::locate_blender({});
            return true;
        } catch (const Error& e) {
            const char* allow = std::getenv("SHADECHECK_ALLOW_SKIP");
            if (allow && std::string(allow) == "1") {
                std::cerr << "SKIPPED (SHADECHECK_ALLOW_SKIP=1): " << e.what() << "\n";
                std::exit(kSkipExitCode);
            }
            std::cerr << "Blender is required by this test (set SHADECHECK_ALLOW_SKIP=1 to skip): "
                      << e.what() << "\n";
            return false;
        }
    }();
    REQUIRE(found);
}

inline reference::BlenderOptions blender_test_options() {
    reference::BlenderOptions o;
    o.threads = 2;
    o.timeout_seconds = 300;
    return o;
}

inline scene::Scene make_scene(const std::string& json, const std::string& label = "test.json") {
    return scene::parse_scene(json, label, SHADECHECK_TEST_DATA);
}

/// Every scene exported and rendered in one Blender process.
inline std::vector<reference::BlenderResult> render_blender_all(
    const std::vector<scene::Scene>& scenes, const exporters::blender::ExportOptions& eo = {}) {
    require_blender();
    std::vector<exporters::blender::Export> exports;
    for (const scene::Scene& s : scenes) exports.push_back(exporters::blender::export_scene(s, eo));
    return reference::render_blender_batch(exports, blender_test_options());
}

/// The largest |blender − native| / max(|native|, floor) over interior pixels.
struct Relative {
    double max_relative = 0;
    int worst_i = 0, worst_j = 0;
    double native_at_worst = 0, blender_at_worst = 0;
    std::size_t interior = 0;
};

inline Relative relative_error(const renderer::Render& native, const reference::LinearImage& b,
                               const std::vector<bool>& mask, double floor) {
    REQUIRE(b.width == native.width);
    REQUIRE(b.height == native.height);
    Relative r;
    for (int j = 0; j < native.height; ++j)
        for (int i = 0; i < native.width; ++i) {
            const std::size_t p = std::size_t(j) * std::size_t(native.width) + std::size_t(i);
            if (!mask[p]) continue;
            ++r.interior;
            for (std::size_t c = 0; c < 3; ++c) {
                const double n = native.rgb[3 * p + c], x = b.rgb[3 * p + c];
                const double e = std::abs(n - x) / std::max(std::abs(n), floor);
                if (e > r.max_relative) r = {e, i, j, n, x, r.interior};
            }
        }
    return r;
}

}  // namespace shadecheck::test
