#pragma once
/// OBJ/MTL meshes through tinyobjloader.
#include <filesystem>
#include <string>
#include <vector>

#include "scene/mesh.h"
#include "scene/scene.h"

namespace shadecheck::scene {

struct ObjImport {
    /// Object space as written in the file. material_ids: empty when no face
    /// has an MTL material; otherwise one per triangle, an index into
    /// `materials`, or −1 for a face with none (it takes the object's own
    /// material, like a mesh with no material_ids).
    TriangleMesh mesh;
    /// One per MTL material some face uses, in MTL order, mapped onto the
    /// seed's model as docs/mtl-mapping.md says (highlight: phong).
    std::vector<Material> materials;
    /// Non-fatal findings, each starting with the OBJ file's name: MTL values
    /// clamped or ignored, a missing MTL file, normals dropped.
    std::vector<std::string> warnings;
};

/// Reads an OBJ. Polygons are fan-triangulated (v0, vk, vk+1), keeping the
/// file's winding. Normals are kept, normalised, when every face vertex has
/// one (one mesh vertex per distinct position/normal pair); otherwise there
/// are none, i.e. faceted, with a warning when only some faces had them.
/// Throws Error naming the file (and line where known: a syntax error, a
/// vertex, normal or texture index out of range) for a missing, unreadable or
/// broken file, or a file with no faces.
ObjImport load_obj(const std::filesystem::path& file);

}  // namespace shadecheck::scene
