#pragma once
/// OBJ/MTL meshes through tinyobjloader.
#include <cstdint>
#include <filesystem>
#include <functional>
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

/// What a first pass over an OBJ's text counts before anything is built.
struct ObjCounts {
    std::size_t vertices = 0, normals = 0, texcoords = 0;
    std::size_t faces = 0;      ///< faces of three or more corners
    std::size_t corners = 0;    ///< summed over those faces
    std::size_t triangles = 0;  ///< after fan triangulation
    /// Bytes the import needs while it runs (tinyobjloader's arrays and ours),
    /// on top of the finished mesh.
    double transient_bytes() const {
        return 48.0 * corners + 96.0 * faces + 40.0 * (vertices + normals + texcoords);
    }
};

struct ObjOptions {
    /// Each OBJ file, and all MTL files of one OBJ together, at most this many bytes.
    std::uintmax_t max_file_bytes = 64u << 20;
    std::size_t max_materials = 65'536;  ///< MTL materials of one OBJ
    std::string how_to_raise;            ///< e.g. "raise it with --max-file-bytes"
    /// Called with the counts before the mesh is built; may throw to refuse.
    std::function<void(const ObjCounts&)> before_build;
};

/// Reads an OBJ. Polygons are fan-triangulated (v0, vk, vk+1), keeping the
/// file's winding, whatever their number of corners. Normals are kept,
/// normalised, when every face vertex has one (one mesh vertex per distinct
/// position/normal pair); otherwise there are none, i.e. faceted, with a
/// warning when only some faces had them. The OBJ and its MTL files are read
/// only if they are regular files (never a FIFO or a device) within
/// options.max_file_bytes; MTL files are found beside the OBJ, as `mtllib`
/// names them. Throws Error naming the file (and line where known: a syntax
/// error, a vertex, normal or texture index out of range, including one that
/// does not fit in 32 bits) for a missing, unreadable or broken file, or a
/// file with no faces; Error of kind limit past a limit.
ObjImport load_obj(const std::filesystem::path& file, const ObjOptions& options = {});

/// The same from text: `obj_text` as the file `file` (named in messages),
/// with MTL files looked up beside it unless `mtl_text` is given, in which
/// case every `mtllib` reads that text (for fuzzing and tests).
ObjImport parse_obj(std::string obj_text, const std::filesystem::path& file,
                    const ObjOptions& options = {}, const std::string* mtl_text = nullptr);

}  // namespace shadecheck::scene
