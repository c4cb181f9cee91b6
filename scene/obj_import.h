#pragma once
/// OBJ/MTL meshes through tinyobjloader.
#include <filesystem>
#include <string>
#include <vector>

#include "scene/mesh.h"
#include "scene/scene.h"

namespace shadecheck::scene {

struct ObjImport {
    TriangleMesh mesh;                ///< material_ids index `materials` (empty: none from MTL)
    std::vector<Material> materials;  ///< one per MTL material used, mapped per docs/scene-format.md
    std::vector<std::string> warnings;
};

/// Reads an OBJ (polygons fan-triangulated; normals kept when every face has
/// them, otherwise none, i.e. faceted). Throws Error naming the file and
/// line for a missing, unreadable or broken file, or indices out of range.
ObjImport load_obj(const std::filesystem::path& file);

}  // namespace shadecheck::scene
