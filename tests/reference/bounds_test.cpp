// POV-Ray's bounds, measured: every built-in scene whose table has an
// approximate row is rendered at full resolution (as `make validate` renders
// it) by POV-Ray and by the native ray tracer, and every bounded row is held
// both ways on the pixels of its subject (tests/reference/bounds_support.h):
// no error beyond its bound, and no bound beyond 3x its worst error unless
// the row says why.
#include <algorithm>

#include "tests/reference/bounds_support.h"

namespace fs = std::filesystem;
using namespace shadecheck;

namespace {

void check_povray_bounds(const fs::path& file) {
    test::require_povray();
    const scene::Scene s = scene::load_scene(file);
    const exporters::povray::Export e = exporters::povray::export_scene(s);
    const reference::PovrayResult full = reference::render_povray(e, test::test_options());
    std::map<int, test::Reference> light_refs;
    for (const int k : test::lights_to_isolate(full.fidelity)) {
        const reference::PovrayResult one = test::render_pov(test::light_only(s, k));
        light_refs[k] = {one.image, one.precision_bound};  // the same objects: the same fit
    }
    for (const std::string& line :
         test::check_scene_bounds(s, full.fidelity, {full.image, full.precision_bound}, light_refs))
        std::cout << line << "\n";
}

}  // namespace

TEST_CASE("povray bounds hold and are tight on the built-in scenes with approximate rows") {
    std::vector<fs::path> files;
    for (const auto& f : fs::directory_iterator(SHADECHECK_SCENES))
        if (f.path().extension() == ".json") files.push_back(f.path());
    std::sort(files.begin(), files.end());
    int checked = 0;
    for (const fs::path& f : files) {
        const exporters::FidelityTable t =
            exporters::povray::export_scene(scene::load_scene(f)).fidelity;
        if (t.with(exporters::Fidelity::approximate).empty()) continue;
        check_povray_bounds(f);
        ++checked;
    }
    CHECK(checked >= 3);
}
