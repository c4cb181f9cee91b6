#pragma once
/// The illumination equation term by term, as linear RGB images of the native
/// renderer (issue 16): what each term adds to a render, for diagnosing what a
/// user's renderer does differently (validate/diagnose.h) and for `shadecheck
/// render --terms`.
///
/// Every term is a native render of a variant of the scene (one light alone,
/// ka, kd or ks zeroed, the depth-cue colour black, the background black), so
/// the shading path is the renderer's own and untouched:
///
///   ambient              s·Ia·ka·Od
///   lights[k].diffuse    s·S_k·f_att·Ip·kd·Od·(N·L)
///   lights[k].specular   s·S_k·f_att·Ip·ks·Os·spec
///   lights[k].shadowed   what shadows remove from light k: its unshadowed
///                        diffuse + specular minus its shadowed one (only for
///                        a light with `shadows` on, when the render casts shadows)
///   depth_cue            (1 − s)·I_dc (only with a depth cue)
///   background           the background colour on pixels that hit nothing
///                        (only when it is not black)
///
/// s is the depth-cue factor (1 without a depth cue). The terms but
/// `lights[k].shadowed` sum to the full render to float rounding.
/// Each object's shading is pinned to what the full render used, so that
/// `auto` (which looks at the lights) picks the same mode in every variant.
#include <string>
#include <vector>

#include "renderer/render.h"

namespace shadecheck::renderer {

struct TermImage {
    std::string name;  ///< "ambient", "lights[0].diffuse", ...
    Plane rgb;         ///< 3 per pixel, linear, row-major like Render::rgb
    /// False for a term that is not part of the sum (lights[k].shadowed).
    bool summed = true;
};

/// The term images of `scene` rendered with `options` (the same method,
/// shading and shadows for each), in the order above: ambient, then per light
/// diffuse, specular, shadowed, then depth_cue, background. `full`, when
/// given, is the render of `scene` with `options` (its shading choices pin
/// the variants'); otherwise it is rendered first.
std::vector<TermImage> render_terms(const scene::Scene& scene, const RenderOptions& options = {},
                                    const Render* full = nullptr);

/// `scene` with each object's shading set to what `full` used (so that a
/// variant's `auto` cannot choose another mode).
scene::Scene pin_shading(scene::Scene scene, const Render& full);

}  // namespace shadecheck::renderer
