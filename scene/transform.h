#pragma once
#include "scene/math.h"

namespace shadecheck::scene {

/// world_from_object for a scene `transform`: scale, then rotations about X,
/// Y, Z (degrees, right-handed), then translation.
Affine make_world_from_object(const Vec3& scale, const Vec3& rotate_deg, const Vec3& translate);

}  // namespace shadecheck::scene
