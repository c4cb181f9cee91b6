#pragma once
/// Math vocabulary shared by every part. Geometry is double precision, world
/// space right-handed with +Y up (docs/design.md). Colours are linear RGB.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace shadecheck {

using Vec3 = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;
/// Linear RGB, component-wise arithmetic.
using Color = Eigen::Array3d;
/// An affine map between two spaces, named a_from_b where it is stored.
using Affine = Eigen::Affine3d;

}  // namespace shadecheck
