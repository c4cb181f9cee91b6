#pragma once
/// What the exporter decides before it writes SDL (internal to
/// exporters/povray): bounds, the mapping of every light and material, the
/// shadow plan, and the fidelity rows these decisions produce.
#include <string>
#include <vector>

#include "exporters/povray/bounds.h"
#include "exporters/povray/exporter.h"
#include "exporters/povray/fade.h"
#include "exporters/povray/finish.h"
#include "exporters/povray/mesh_shading.h"

namespace shadecheck::exporters::povray {

/// Which lights cast shadows, and whether that takes two passes.
struct ShadowPlan {
    std::vector<bool> shadowed;  ///< per light
    bool any_shadowed = false, any_unshadowed = false;
    bool two_passes() const { return any_shadowed && any_unshadowed; }
};

struct Context {
    const scene::Scene& scene;
    ExportOptions options;
    std::vector<Box3> bounds;                       ///< per object, world space
    Box3 all;                                       ///< their union
    std::vector<LightFade> fades;                   ///< per light (directional: none)
    std::vector<FinishMapping> finishes;            ///< per material
    std::vector<MeshShading> mesh_shading;          ///< per object (meaningful for meshes)
    std::vector<scene::TriangleMesh> world_meshes;  ///< per object; empty for analytic shapes
    ShadowPlan shadows;
    FidelityTable table;

    Context(const scene::Scene& s, const ExportOptions& o);
};

/// Shortened, comment-safe rendering of the table for the .pov header.
std::string fidelity_comment(const FidelityTable& table);

// The .pov, section by section (sdl_scene.cpp, sdl_objects.cpp).
std::string header_sdl(const Context& ctx);
std::string settings_sdl(const Context& ctx);
std::string camera_sdl(const Context& ctx);
std::string lights_sdl(const Context& ctx);
std::string textures_sdl(const Context& ctx);
std::string objects_sdl(const Context& ctx);

/// The generated identifier of material k's texture: "SC_Material_k".
std::string texture_name(std::size_t material);

}  // namespace shadecheck::exporters::povray
