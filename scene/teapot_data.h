#pragma once
/// The Newell teapot's published control data (scene/teapot_data.cpp), kept
/// apart from the tessellation in scene/teapot.cpp. Internal to `scene`; tests
/// read it to check the data's symmetries.
#include <array>
#include <cstdint>

namespace shadecheck::scene::teapot_data {

inline constexpr std::size_t point_count = 306;
inline constexpr std::size_t patch_count = 32;

/// (x, y, z) in the data's own frame: Z up, the base on z = 0, the spout toward +x.
using ControlPoint = std::array<double, 3>;
/// 0-based indices into control_points, row-major: entry 4·r + c is B_{r,c},
/// where c runs along the patch parameter u and r along v. ∂P/∂u × ∂P/∂v
/// points out of the teapot for all 32 patches (checked by the tests).
using PatchIndices = std::array<std::uint16_t, 16>;

extern const std::array<ControlPoint, point_count> control_points;
/// Rim (0–3), upper body (4–7), lower body (8–11), handle (12–15), spout
/// (16–19), lid knob (20–23), lid (24–27), bottom (28–31). The knob and bottom
/// patches collapse their v = 0 edge to a single point (the poles).
extern const std::array<PatchIndices, patch_count> patches;

}  // namespace shadecheck::scene::teapot_data
