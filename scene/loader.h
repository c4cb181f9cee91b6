#pragma once
/// Loading and validating `shadecheck-scene/1` files (SCENE_FORMAT.md).
#include <cstdint>
#include <filesystem>
#include <string>

#include "scene/scene.h"

namespace shadecheck::scene {

/// Limits checked before any work starts.
struct Limits {
    int max_image_side = 8192;
    std::uintmax_t max_file_bytes = 64u << 20;  ///< scene and OBJ files
    std::size_t max_triangles = 20'000'000;     ///< summed over all objects
};

/// Reads and validates a scene file; meshes (plane, box, tessellated sphere,
/// teapot, OBJ) are built in object space. Throws ParseError naming the file,
/// the JSON path, line:column where known, what was expected and what was found.
Scene load_scene(const std::filesystem::path& file, const Limits& limits = {});

/// The same from text; `file_label` is used in messages and `base_dir` to
/// resolve mesh files.
Scene parse_scene(const std::string& text, const std::string& file_label,
                  const std::filesystem::path& base_dir, const Limits& limits = {});

}  // namespace shadecheck::scene
