#pragma once
/// The closed-form answer of a scene, for benchmarks that chart error against
/// time: every pixel-centre ray is intersected exactly with every primitive
/// (brute force, no acceleration structure, nothing shared with the
/// renderer's visibility code), and the seed's equation (renderer/
/// illumination.h) is evaluated at the nearest hit; shadows by exact segment
/// tests against every primitive. Spheres are the analytic quadrics; meshes
/// (and planes and boxes, which are exact as triangles) are their triangles,
/// with barycentric vertex normals renormalised (Phong's model) or face
/// normals for faceted meshes. For a tessellated shape this is the exact
/// answer for the scene's geometry (subdivisions are part of the scene).
///
/// Scenes whose meshes ask for flat or Gouraud shading have no closed form in
/// this sense (the methods are approximations of it): `exact` is then false.
#include <cstdint>
#include <vector>

#include "scene/scene.h"

namespace shadecheck::bench {

struct ClosedForm {
    int width = 0, height = 0;
    std::vector<float> rgb;  ///< 3 per pixel, linear
    /// Pixels whose 3×3 neighbourhood holds no object edge, no crease or
    /// normal break (N·N' < 0.8), no shadow boundary, and no triangle where
    /// the two two-sided rules (by the triangle's seen side, native; by the
    /// interpolated normal per pixel, POV-Ray) disagree: where a one-sample
    /// image can be held to the closed form.
    std::vector<std::uint8_t> interior;
    bool exact = true;  ///< false when a mesh uses flat or Gouraud shading
};

/// Computes the closed form of `scene` at its image size (in parallel).
ClosedForm closed_form(const scene::Scene& scene);

/// Largest |image − closed form| over interior pixels and channels; `rgb`
/// holds 3 floats per pixel in the same layout.
double max_interior_error(const ClosedForm& reference, const float* rgb);

}  // namespace shadecheck::bench
