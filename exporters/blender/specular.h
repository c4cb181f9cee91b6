#pragma once
/// The specular mapping for Cycles (internal to exporters/blender).
///
/// Cycles has no Phong lobe; a Glossy BSDF with a roughness fit is only an
/// approximation. shadecheck instead computes the classical term in material
/// nodes: per light pass the Diffuse BSDF's colour is
/// Kd·Od + Ks·Os·spec/(N·L), with spec = max(R·V,0)^m (Phong, R = 2N(N·L) − L)
/// or max(N·H,0)^m (Blinn) from the Geometry node (Position, Normal,
/// Incoming = V) and the pass's light. Cycles' own light evaluation then
/// multiplies by (N·L)·Ip·f_att·S/π·π, so the pixel is exactly the seed's
/// Ip·f_att·S·[Kd·Od·(N·L) + Ks·Os·spec], shadows included, up to single
/// precision. This needs one light per render, which shadecheck does anyway.
///
/// The residual was measured on a plane lit by a point light (inverse
/// square) and a sun, ks = 0.6, kd = 0.3, for each m and highlight
/// (tests/blender/specular_test.cpp, which asserts it does not grow).
namespace shadecheck::exporters::blender {

struct SpecularResidual {
    double m;
    double phong, blinn;  ///< max |Blender − native| / max(native, 1e-2) on interior pixels
};

/// Measured by tests/blender/specular_test.cpp (Blender 3.4.1): the table and
/// the test's limits are these very numbers.
/// Measured 8.1e-7, 8.3e-7, 1.8e-6, 5.4e-6 (Phong) and 6.1e-7, 6.5e-7, 1.2e-6,
/// 5.0e-6 (Blinn), rounded up to one significant digit.
inline constexpr SpecularResidual kSpecularResidual[] = {
    {1, 9e-7, 7e-7},
    {3, 9e-7, 7e-7},
    {11, 2e-6, 2e-6},
    {50, 6e-6, 6e-6},
};

/// The largest residual over the measured exponents, for a highlight.
double specular_residual(bool blinn);

}  // namespace shadecheck::exporters::blender
