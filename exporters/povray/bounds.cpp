#include "exporters/povray/bounds.h"

#include <algorithm>
#include <limits>

#include "renderer/illumination.h"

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

std::optional<double> radiance_bound(const scene::Scene& scene) {
    const std::vector<Box3> boxes = object_bounds(scene);
    // Each light's largest Ip·f_att over the surfaces it can reach.
    std::vector<Color> reach;
    for (const scene::Light& l : scene.lights) {
        // f_att falls with d for every model, so its value at the nearest
        // reach bounds it: 1 for directional and none, at most 1 for
        // quadratic (clamped), 1/d² for inverse square (unbounded at d = 0).
        double f = 1;
        if (l.type == scene::LightType::point) {
            const double d = distance_range(boxes, l.position).min;
            f = l.attenuation.model == scene::AttenuationModel::inverse_square && !(d > 0)
                    ? std::numeric_limits<double>::infinity()
                    : renderer::attenuation_factor(l.attenuation, d);
        }
        reach.push_back(f * l.intensity);
    }
    Color lit = Color::Zero();  // the brightest surface, per channel
    for (const scene::Material& m : scene.materials) {
        Color I = scene.ambient.cwiseProduct(m.ka * m.Od);
        for (const Color& r : reach) I += r.cwiseProduct(m.kd * m.Od + m.ks * m.Os);
        lit = lit.cwiseMax(I);
    }
    if (scene.depth_cue) lit = lit.cwiseMax(scene.depth_cue->color);
    const double bound = lit.cwiseMax(scene.background).maxCoeff();
    if (!(bound < double(std::numeric_limits<float>::max()))) return std::nullopt;
    return bound;
}

}  // namespace shadecheck::exporters::povray
