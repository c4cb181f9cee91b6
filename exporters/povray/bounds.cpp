#include "exporters/povray/bounds.h"

#include <algorithm>
#include <limits>

namespace shadecheck::exporters::povray {

namespace {

Box3 transformed_box(const Box3& local, const Affine& world_from_object) {
    Box3 out;
    for (int k = 0; k < 8; ++k)
        out.extend(world_from_object * local.corner(static_cast<Box3::CornerType>(k)));
    return out;
}

}  // namespace

std::vector<Box3> object_bounds(const scene::Scene& scene) {
    std::vector<Box3> out;
    out.reserve(scene.objects.size());
    for (const scene::Object& o : scene.objects) {
        Box3 b;
        if (const auto* s = std::get_if<scene::Sphere>(&o.shape)) {
            const Vec3 r = Vec3::Constant(s->radius);
            b = transformed_box(Box3(s->center - r, s->center + r), o.world_from_object);
        } else {
            for (const Vec3& p : o.mesh.positions) b.extend(o.world_from_object * p);
        }
        out.push_back(b);
    }
    return out;
}

Box3 scene_bounds(const std::vector<Box3>& boxes) {
    Box3 all;
    for (const Box3& b : boxes) all.extend(b);
    return all;
}

DistanceRange distance_range(const std::vector<Box3>& boxes, const Vec3& p) {
    DistanceRange r{std::numeric_limits<double>::infinity(), 0};
    for (const Box3& b : boxes) {
        if (b.isEmpty()) continue;
        r.min = std::min(r.min, b.exteriorDistance(p));
        for (int k = 0; k < 8; ++k)
            r.max = std::max(r.max, (b.corner(static_cast<Box3::CornerType>(k)) - p).norm());
    }
    if (r.max == 0) r.min = 0;
    return r;
}

}  // namespace shadecheck::exporters::povray
