#pragma once
/// Loading and validating `shadecheck-scene/1` files (docs/scene-format.md).
#include <cstdint>
#include <filesystem>
#include <string>

#include "scene/scene.h"

namespace shadecheck::scene {

/// Limits checked before the work they guard (docs/scene-format.md#limits).
/// A limit reached is an Error of kind limit whose message names the limit
/// and the command-line flag that raises it (the `*_flag` names below).
struct Limits {
    int max_image_side = 8192;
    std::uintmax_t max_file_bytes = 64u << 20;  ///< each scene, OBJ and MTL file
    std::size_t max_triangles = 20'000'000;     ///< summed over all objects
    std::size_t max_json_values = 2'000'000;    ///< values of any kind in the scene file
    /// The memory a render of the scene may need, by memory_estimate().
    std::uintmax_t max_memory_bytes = std::uintmax_t(2) << 30;
    /// Lights × pixels: the light evaluations of one render (its time).
    double max_light_pixels = 1e9;
};

inline constexpr const char* max_file_bytes_flag = "--max-file-bytes";
inline constexpr const char* max_triangles_flag = "--max-triangles";
inline constexpr const char* max_json_values_flag = "--max-scene-values";
inline constexpr const char* max_memory_flag = "--max-memory";
inline constexpr const char* max_light_pixels_flag = "--max-light-pixels";

/// What a render is estimated to need, in bytes: per triangle (the scene's
/// mesh, the renderer's copy with face normals, the BVH), per pixel (the
/// output channels and the renderer's buffers), and per shadow-mapped light
/// when `shadow_maps`. The constants are measured peaks of the native renderer
/// rounded up (docs/scene-format.md#limits).
struct MemoryEstimate {
    static constexpr double bytes_per_triangle = 256;
    static constexpr double bytes_per_pixel = 80;
    static constexpr double bytes_per_shadow_map = 128.0 * (1 << 20);
    static constexpr double bytes_per_shadow_map_triangle = 160;
    static constexpr double fixed_bytes = 128.0 * (1 << 20);
    double triangles = 0;
    double pixels = 0;
    double shadow_maps = 0;  ///< lights that cast shadows, when rendered with shadow maps
    double extra = 0;        ///< transient: an OBJ file being imported
    double bytes() const {
        return fixed_bytes + triangles * bytes_per_triangle + pixels * bytes_per_pixel +
               shadow_maps * (bytes_per_shadow_map + triangles * bytes_per_shadow_map_triangle) +
               extra;
    }
};

/// The estimate for rendering `scene` (its meshes built) with `shadows`.
MemoryEstimate memory_estimate(const Scene& scene, ShadowMode shadows);

/// Throws Error (kind limit) when memory_estimate(scene, shadows) exceeds
/// limits.max_memory_bytes or lights × pixels exceeds max_light_pixels. The
/// loader checks the scene's own render settings; a command that overrides
/// them (--shadows map) calls this again with the mode it will use.
void check_render_limits(const Scene& scene, ShadowMode shadows, const Limits& limits);

/// Reads and validates a scene file; meshes (plane, box, tessellated sphere,
/// teapot, OBJ) are built in object space. Throws ParseError naming the file,
/// the JSON path, line:column where known, what was expected and what was found.
Scene load_scene(const std::filesystem::path& file, const Limits& limits = {});

/// The same from text; `file_label` is used in messages and `base_dir` to
/// resolve mesh files.
Scene parse_scene(const std::string& text, const std::string& file_label,
                  const std::filesystem::path& base_dir, const Limits& limits = {});

}  // namespace shadecheck::scene
