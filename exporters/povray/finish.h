#pragma once
/// The seed's material (docs/design.md) as a POV-Ray texture (docs/povray.md, the
/// mapping's finish rows):
///
///   pigment { rgb Od }
///   finish { ambient ka  diffuse kd  brilliance 1
///            phong ks·s  phong_size m        (Phong: (R·V)^m)
///            specular ks·s  roughness 1/m }  (Blinn: (N·H)^m)
///
/// with ambient_light Ia in global_settings. POV-Ray's highlight takes the
/// light's colour, so Os enters only as a scalar s: exact when Os is grey.
#include <optional>

#include "exporters/fidelity.h"
#include "scene/scene.h"

namespace shadecheck::exporters::povray {

struct FinishMapping {
    Color pigment = Color::Ones();  ///< Od
    double ambient = 0;             ///< ka (times ambient_light Ia)
    double diffuse = 0;             ///< kd
    double phong = 0, phong_size = 1;
    double specular = 0, roughness = 1;
    /// The scalar standing for Os: Os itself when grey, else the midpoint of
    /// its channels (which minimises the largest per-channel error).
    double os_scale = 1;
    /// Set for a coloured Os (approximate), with the bound ks·(max−min)/2·reach.
    std::optional<FidelityEntry> colour_entry;
};

/// `light_reach` bounds Σ_lights f_att·max_c(Ip) at any surface point (∞
/// when unbounded); `subject` names the material ("materials[2]").
FinishMapping map_finish(const scene::Material& material, double light_reach,
                         const std::string& subject);

}  // namespace shadecheck::exporters::povray
