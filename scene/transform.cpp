#include "scene/transform.h"

#include <numbers>

namespace shadecheck::scene {

Affine make_world_from_object(const Vec3& scale, const Vec3& rotate_deg, const Vec3& translate) {
    const Vec3 rad = rotate_deg * (std::numbers::pi / 180.0);
    // Applied right to left: S first, then Rx, Ry, Rz, then T (docs/scene-format.md).
    Affine world_from_object = Affine::Identity();
    world_from_object.translate(translate);
    world_from_object.rotate(Eigen::AngleAxisd(rad.z(), Vec3::UnitZ()));
    world_from_object.rotate(Eigen::AngleAxisd(rad.y(), Vec3::UnitY()));
    world_from_object.rotate(Eigen::AngleAxisd(rad.x(), Vec3::UnitX()));
    world_from_object.scale(scale);
    return world_from_object;
}

}  // namespace shadecheck::scene
