#pragma once
// Shared by the renderer-protocol tests: scratch folders, small copies of
// built-in scenes, and OpenEXR files a "renderer" can copy to {out}.
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "reference/linear_image.h"
#include "renderer/render.h"
#include "scene/scene.h"
#include "tests/support/command.h"

namespace shadecheck::test {

namespace fs = std::filesystem;

inline fs::path scratch(const std::string& name) {
    return fresh_dir("command-test", name);
}

/// The built-in scene `name` at width x height, as DIR/NAME.json; `edit`
/// may change its JSON (a wrong renderer's scene).
template <class Edit>
fs::path small_scene(const fs::path& dir, const std::string& name, int width, int height,
                     const Edit& edit, const std::string& file = "") {
    auto j = nlohmann::ordered_json::parse(slurp(fs::path(SHADECHECK_SCENES) / (name + ".json")));
    j["image"] = {{"width", width}, {"height", height}};
    edit(j);
    const fs::path out = dir / ((file.empty() ? name : file) + ".json");
    std::ofstream(out) << j.dump(2);
    return out;
}

inline fs::path small_scene(const fs::path& dir, const std::string& name, int width, int height) {
    return small_scene(dir, name, width, height, [](auto&) {});
}

/// Runs `command` through /bin/sh (a test's own command line, not the
/// protocol's), stderr through a file in `dir`.
using CliResult = CommandResult;
inline CliResult run_cli(const std::string& command, const fs::path& dir) {
    return run_command(command, dir);
}

enum class Ids { none, native, shifted };

/// Native raytrace of `s` written as OpenEXR R, G, B and, unless Ids::none,
/// objectId: native's, or every id plus one (wrong ids).
inline fs::path prepared_exr(const fs::path& file, const scene::Scene& s, Ids ids) {
    renderer::RenderOptions ro;
    ro.method = scene::Method::raytrace;
    const renderer::Render r = renderer::render(s, ro);
    reference::LinearImage img{s.image.width, s.image.height,
                               std::vector<float>(r.rgb.begin(), r.rgb.end())};
    if (ids == Ids::none) {
        reference::write_linear_exr(img, file);
        return file;
    }
    std::vector<float> id(r.object_id.begin(), r.object_id.end());
    if (ids == Ids::shifted)
        for (float& v : id) v += 1;
    reference::write_linear_exr(img, id, file);
    return file;
}

}  // namespace shadecheck::test
