// Hostile strings in names cannot reach Python code: the driver is the same
// text for every scene, the names travel only as JSON string values, and a
// scene named to break out of a Python string renders exactly as a benign one.
#include <fmt/format.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/blender/blender_support.h"

using namespace shadecheck;
namespace fs = std::filesystem;

namespace {

std::string json_string(const std::string& s) {
    return nlohmann::json(s).dump();
}

scene::Scene named_scene(const std::vector<std::string>& names) {
    std::string materials, objects;
    for (std::size_t k = 0; k < names.size(); ++k) {
        materials += fmt::format(R"({}{}: {{"ka": 0.5, "kd": 0.5, "ks": 0.3, "m": 5,
                                     "diffuse_color": [{}, 0.5, 0.5]}})",
                                 k ? "," : "", json_string(names[k]), 0.2 + 0.2 * double(k));
        objects += fmt::format(R"({}{{"shape": "plane", "point": [{}, 0, 0], "normal": [0, 1, 0],
                                   "size": 0.9, "material": {}}})",
                               k ? "," : "", -1.5 + double(k), json_string(names[k]));
    }
    return test::make_scene(fmt::format(R"({{"format": "shadecheck-scene/1", "name": "hostile",
      "image": {{"width": 64, "height": 24}},
      "camera": {{"type": "orthographic", "position": [0, 5, 0], "look_at": [0, 0, 0],
                 "up": [0, 0, -1], "height": 1.5}},
      "ambient": [0.3, 0.3, 0.3],
      "lights": [{{"type": "point", "position": [0, 2, 0], "intensity": [2, 2, 2]}}],
      "materials": {{{}}}, "objects": [{}]}})",
                                        materials, objects));
}

std::string read(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

}  // namespace

TEST_CASE("blender: hostile strings in material names cannot reach Python code") {
    const fs::path dir = fs::temp_directory_path() / fmt::format("sc-hostile-{}", ::getpid());
    fs::remove_all(dir);
    fs::create_directories(dir);
    const fs::path canary = dir / "CANARY";
    const std::vector<std::string> hostile = {
        "\"\"\"); __import__('os').system('touch " + canary.string() + "') #",
        "'}\n__import__('os').system('touch " + canary.string() + "')\n{'",
        "}]}\"; exec(\"open('" + canary.string() + "', 'w')\") ; \\", "caf\xc3\xa9\t\\u0041"};
    const std::vector<std::string> benign = {"a", "b", "c", "d"};
    const scene::Scene bad = named_scene(hostile), good = named_scene(benign);
    const auto e_bad = exporters::blender::export_scene(bad);

    SECTION("the driver is fixed text and the names are JSON string values only") {
        const auto files = exporters::blender::write_export(e_bad, dir / "export");
        CHECK(read(files.driver) == exporters::blender::driver_source());
        const nlohmann::json data = nlohmann::json::parse(read(files.data));
        std::vector<std::string> seen;
        for (const auto& m : data.at("materials")) seen.push_back(m.at("scene_name"));
        CHECK(seen == hostile);
        for (const std::string& h : hostile)
            CHECK(exporters::blender::driver_source().find(h) == std::string::npos);
    }
    SECTION("rendered, they change nothing and run nothing") {
        const auto r = test::render_blender_all({bad, good});
        CHECK_FALSE(fs::exists(canary));
        CHECK(r[0].image.rgb == r[1].image.rgb);
        CHECK(r[0].image.max_value() > 0.1f);
    }
    fs::remove_all(dir);
}
