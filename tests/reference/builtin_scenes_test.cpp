// Every built-in scene against POV-Ray, one test case per scene (registered
// from scenes/*.json at start-up so that ctest runs them in parallel), with
// native raster and raytrace each held to one POV-Ray render:
// exact scenes to 2e-5 plus the output precision on interior pixels, with at
// most 0.5% of the pixels differing on edges; approximate scenes within their
// declared bounds; unsupported ones skipped with their reason.
#include <fmt/format.h>
#include <algorithm>
#include <deque>

#include "tests/reference/povray_support.h"

namespace fs = std::filesystem;
using namespace shadecheck;
using exporters::Fidelity;

namespace {

constexpr int kTestHeight = 96;           ///< pixels; small keeps the suite fast
constexpr double kExactTolerance = 2e-5;  ///< on top of the output precision
constexpr double kEdgeFraction = 0.005;

bool any_shadowed_light(const scene::Scene& s) {
    if (s.render.shadows == scene::ShadowMode::none) return false;
    return std::any_of(s.lights.begin(), s.lights.end(),
                       [](const scene::Light& l) { return l.shadows; });
}

/// Absolute and relative slack from the approximate rows' bounds (summed: conservative).
std::pair<double, double> approximate_slack(const exporters::FidelityTable& t) {
    double abs = 0, rel = 0;
    for (const exporters::FidelityEntry& e : t.entries)
        if (e.status == Fidelity::approximate && e.bound)
            (e.bound->kind == exporters::BoundKind::absolute ? abs : rel) += e.bound->value;
    return {abs, rel};
}

/// Holds one native render to the table's tolerances and prints what it found.
void check_against(const scene::Scene& s, const exporters::FidelityTable& table,
                   const renderer::Render& native, const reference::PovrayResult& pov,
                   const std::vector<bool>& interior) {
    const auto [abs_slack, rel_slack] = approximate_slack(table);
    const double tolerance = kExactTolerance + pov.precision_bound + abs_slack;
    const test::Agreement a = test::agreement(native, pov.image, interior, tolerance, rel_slack);
    const std::string summary = fmt::format(
        "{} ({}): {}; interior max |error| {:.3g} at ({}, {}) (native {:.7g}, POV-Ray {:.7g}); "
        "allowed {:.3g}{}; {} of {} edge pixels differ ({} allowed)",
        s.name, scene::to_string(native.method), exporters::to_string(table.overall()),
        a.max_interior, a.worst_i, a.worst_j, a.native_at_worst, a.pov_at_worst, tolerance,
        rel_slack > 0 ? fmt::format(" + {:.3g} relative", rel_slack) : "", a.differing_edges,
        a.pixels - a.interior, std::size_t(kEdgeFraction * double(a.pixels)));
    std::cout << summary << "\n";
    INFO(summary);
    CHECK(a.interior > a.pixels / 10);  // the comparison covers a real part of the image
    CHECK(a.interior_over == 0);
    CHECK(double(a.differing_edges) <= kEdgeFraction * double(a.pixels));
}

void check_builtin_scene(const fs::path& file) {
    test::require_povray();
    scene::Scene s = scene::load_scene(file);
    test::shrink(s, kTestHeight);
    const bool shadowed = any_shadowed_light(s);
    exporters::povray::Export e = exporters::povray::export_scene(s);
    const auto unsupported = e.fidelity.with(Fidelity::unsupported);
    if (!unsupported.empty() && std::all_of(unsupported.begin(), unsupported.end(), [](auto* row) {
            return row->feature == "shading.gouraud";
        })) {
        // POV-Ray has no Gouraud: as validate does, its Phong export of the
        // meshes is checked against native's Phong render of them.
        for (scene::Object& o : s.objects)
            if (!scene::is_analytic(o.shape) &&
                o.shading.value_or(s.render.shading) == scene::Shading::gouraud)
                o.shading = scene::Shading::phong;
        e = exporters::povray::export_scene(s);
    }
    if (e.fidelity.overall() == Fidelity::unsupported) {
        std::string why;
        for (const auto* row : e.fidelity.with(Fidelity::unsupported))
            why += "\n  " + row->feature + " " + row->subject + ": " + row->why;
        // Every built-in scene is meant to be checked against POV-Ray: one that
        // POV-Ray cannot render at all would pass this test unchecked, so it fails.
        FAIL(s.name << ": POV-Ray cannot render this built-in scene, so nothing checks it "
                       "against POV-Ray:"
                    << why);
    }
    const reference::PovrayResult pov = reference::render_povray(e, test::test_options());
    for (const scene::Method method : test::kBuiltinMethods) {
        INFO(s.name << ": native " << scene::to_string(method));
        // A native render that throws fails the test (Catch2 reports the message).
        const renderer::Render native = test::render_native(s, std::nullopt, method);
        const std::vector<bool> shadow =
            shadowed ? test::shadow_mask(s, method) : std::vector<bool>();
        check_against(s, e.fidelity, native, pov,
                      test::interior_mask(native, shadow.empty() ? nullptr : &shadow));
    }
}

struct SceneCheck : Catch::ITestInvoker {
    fs::path file;
    explicit SceneCheck(fs::path f) : file(std::move(f)) {}
    void invoke() const override { check_builtin_scene(file); }
};

/// One Catch test case per built-in scene.
const bool registered = [] {
    static std::deque<std::string> names;  // Catch keeps string references
    std::vector<fs::path> files;
    for (const auto& f : fs::directory_iterator(SHADECHECK_SCENES))
        if (f.path().extension() == ".json") files.push_back(f.path());
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files) {
        names.push_back("povray agrees with native: " + f.stem().string());
        static std::deque<Catch::AutoReg> regs;
        regs.emplace_back(new SceneCheck(f), CATCH_INTERNAL_LINEINFO, "",
                          Catch::NameAndTags{names.back(), "[povray][builtin]"});
    }
    return true;
}();

}  // namespace
