// shadecheck validate [SCENE...] [--out DIR]: for now, every scene rendered
// natively (with its own render settings) into DIR, and a table of scene,
// method, shading and time. Comparisons with POV-Ray and Blender come later.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <iostream>

#include "cli/commands.h"
#include "renderer/image_io.h"
#include "renderer/render.h"
#include "scene/atomic_write.h"
#include "scene/error.h"
#include "scene/loader.h"

#include <fstream>

namespace shadecheck::cli {

namespace fs = std::filesystem;

namespace {

struct ValidateArgs {
    std::vector<std::string> scenes;
    std::string out = "report";
    std::string scenes_dir = SHADECHECK_SCENES_DIR;
};

std::vector<fs::path> built_in_scenes(const fs::path& dir) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        throw Error(fmt::format("{}: built-in scene folder not found (use --scenes-dir)", dir.string()));
    std::vector<fs::path> out;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().extension() == ".json") out.push_back(e.path());
    std::sort(out.begin(), out.end());
    return out;
}

struct Row {
    std::string scene, method, shading, choices;
    int width, height;
    double seconds;
};

std::string summarize_choices(const renderer::Render& r) {
    std::string s;
    for (const auto& c : r.choices) {
        if (c.shape == "sphere" || c.shape == "plane" || c.shape == "box") continue;
        if (!s.empty()) s += ", ";
        s += fmt::format("{}:{}", c.shape, scene::to_string(c.used));
    }
    return s.empty() ? "analytic" : s;
}

int run_validate(const ValidateArgs& a) {
    std::vector<fs::path> files(a.scenes.begin(), a.scenes.end());
    if (files.empty()) files = built_in_scenes(a.scenes_dir);
    const fs::path out_dir = fs::path(a.out) / "native";
    std::error_code ec;
    fs::create_directories(out_dir, ec);
    if (ec) throw Error(fmt::format("{}: cannot create output folder: {}", out_dir.string(), ec.message()));

    std::vector<Row> rows;
    for (const fs::path& file : files) {
        const scene::Scene s = scene::load_scene(file);
        const renderer::Render r = renderer::render(s);
        print_warnings(r.warnings);
        renderer::write_exr(r, s.name, out_dir / (s.name + ".exr"));
        renderer::write_png(r, renderer::Display::clamp, out_dir / (s.name + ".png"));
        rows.push_back({s.name, scene::to_string(r.method), scene::to_string(r.shading),
                        summarize_choices(r), r.width, r.height, r.seconds});
    }
    std::string table = fmt::format("{:<34} {:<8} {:<8} {:>9} {:>9}  {}\n", "scene", "method",
                                    "shading", "size", "time [s]", "mesh shading used");
    for (const Row& row : rows)
        table += fmt::format("{:<34} {:<8} {:<8} {:>9} {:>9.4f}  {}\n", row.scene, row.method,
                             row.shading, fmt::format("{}x{}", row.width, row.height),
                             row.seconds, row.choices);
    std::cout << table;
    write_atomically(fs::path(a.out) / "summary.txt", [&](const fs::path& tmp) {
        std::ofstream f(tmp);
        f << table;
        if (!f) throw Error(tmp.string() + ": write failed");
    });
    std::cout << fmt::format("{} scenes rendered into {}\n", rows.size(), out_dir.string());
    return 0;
}

}  // namespace

Run add_validate_command(CLI::App& app) {
    auto args = std::make_shared<ValidateArgs>();
    CLI::App* cmd = app.add_subcommand(
        "validate", "Render the built-in suite (or the given scenes) and report");
    cmd->add_option("scenes", args->scenes, "Scene files (default: the built-in suite)");
    cmd->add_option("--out", args->out, "Output folder")->capture_default_str();
    cmd->add_option("--scenes-dir", args->scenes_dir, "Folder of the built-in suite")
        ->capture_default_str();
    return [args] { return run_validate(*args); };
}

}  // namespace shadecheck::cli
