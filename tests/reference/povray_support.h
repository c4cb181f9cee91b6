#pragma once
// Shared by the tests that run the real POV-Ray: finding it (or skipping,
// when the run allows it), rendering scenes small, and comparing with the
// native renderer on interior pixels.
#include <array>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>

#include "exporters/povray/exporter.h"
#include "reference/povray.h"
#include "renderer/render.h"
#include "scene/error.h"
#include "scene/loader.h"

namespace shadecheck::test {

/// The native method compared against POV-Ray by the fact tests (one place to switch).
inline constexpr scene::Method kNativeMethod = scene::Method::raster;

/// The built-in scenes are held against each of these (a method this build
/// lacks is skipped with a warning).
inline constexpr std::array kBuiltinMethods = {scene::Method::raster, scene::Method::raytrace};

/// ctest's SKIP_RETURN_CODE for these tests.
inline constexpr int kSkipExitCode = 77;

/// Fails the test loudly when POV-Ray is missing, unless SHADECHECK_ALLOW_SKIP=1,
/// in which case the whole process exits with kSkipExitCode (ctest: skipped).
inline reference::PovrayInstall require_povray() {
    static const std::optional<reference::PovrayInstall> found = [] {
        try {
            return std::optional(reference::find_povray({}));
        } catch (const Error& e) {
            const char* allow = std::getenv("SHADECHECK_ALLOW_SKIP");
            if (allow && std::string(allow) == "1") {
                std::cerr << "SKIPPED (SHADECHECK_ALLOW_SKIP=1): " << e.what() << "\n";
                std::exit(kSkipExitCode);
            }
            std::cerr << "POV-Ray is required by this test (set SHADECHECK_ALLOW_SKIP=1 to skip): "
                      << e.what() << "\n";
            return std::optional<reference::PovrayInstall>();
        }
    }();
    REQUIRE(found.has_value());
    return *found;
}

inline reference::PovrayOptions test_options() {
    reference::PovrayOptions o;
    o.threads = 2;
    o.timeout_seconds = 120;
    return o;
}

/// Keeps the aspect, sets the height to `height` pixels.
inline void shrink(scene::Scene& s, int height) {
    const double aspect = double(s.image.width) / double(s.image.height);
    s.image.height = height;
    s.image.width = std::max(1, int(std::lround(height * aspect)));
}

inline scene::Scene load_data_scene(const std::string& relative) {
    return scene::load_scene(std::filesystem::path(SHADECHECK_TEST_DATA) / relative);
}

inline reference::PovrayResult render_pov(const scene::Scene& s,
                                          const exporters::povray::ExportOptions& eo = {},
                                          const reference::PovrayOptions& po = test_options()) {
    require_povray();
    return reference::render_povray(exporters::povray::export_scene(s, eo), po);
}

inline renderer::Render render_native(const scene::Scene& s,
                                      std::optional<scene::ShadowMode> shadows = std::nullopt,
                                      scene::Method method = kNativeMethod) {
    renderer::RenderOptions o;
    o.method = method;
    o.shadows = shadows;
    return renderer::render(s, o);
}

/// Interior: no edge in the 3×3 neighbourhood, from the native AOVs: no
/// object-id change, no shading-normal break within an object (creases,
/// self-intersections, internal silhouettes: N·N' < 0.8) and, when
/// `shadowed` is given, no change of it either (no shadow edge).
std::vector<bool> interior_mask(const renderer::Render& native,
                                const std::vector<bool>* shadowed = nullptr);

/// Pixels where the native render with shadows is darker than without.
std::vector<bool> shadow_mask(const scene::Scene& s, scene::Method method = kNativeMethod);

struct Agreement {
    double max_interior = 0;  ///< max |pov − native| over interior pixels and channels
    int worst_i = 0, worst_j = 0;
    double native_at_worst = 0, pov_at_worst = 0;
    std::size_t interior = 0;
    std::size_t interior_over = 0;    ///< interior pixels beyond the tolerance
    std::size_t differing_edges = 0;  ///< edge pixels beyond the tolerance
    std::size_t pixels = 0;
};

/// |pov − native| ≤ tolerance + relative·|native| counts as agreeing.
Agreement agreement(const renderer::Render& native, const reference::LinearImage& pov,
                    const std::vector<bool>& interior, double tolerance, double relative = 0);

}  // namespace shadecheck::test
