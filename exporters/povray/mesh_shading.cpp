#include "exporters/povray/mesh_shading.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "exporters/lobe.h"
#include "exporters/povray/fade.h"
#include "renderer/illumination.h"

namespace shadecheck::exporters::povray {

using scene::Shading;

Shading requested_shading(const scene::Scene& scene, const scene::Object& object,
                          std::optional<Shading> override_shading) {
    return object.shading.value_or(override_shading.value_or(scene.render.shading));
}

namespace {

/// The largest angle under which a ball of radius r at distance D is seen.
double angular_radius(double r, double D) {
    return D > r ? std::asin(r / D) : std::numbers::pi;
}

struct Face {
    Vec3 c;    ///< centroid
    double r;  ///< radius of a ball about c holding the face
    Vec3 N;    ///< unit face normal on the side the viewer sees
};

Face face_at(const scene::TriangleMesh& m, std::size_t t, const Vec3& eye, const Vec3& forward,
             bool orthographic) {
    const auto& tri = m.triangles[t];
    const Vec3 &a = m.positions[tri[0]], &b = m.positions[tri[1]], &c = m.positions[tri[2]];
    Face f{(a + b + c) / 3.0, 0, (b - a).cross(c - a)};
    for (const Vec3* p : {&a, &b, &c}) f.r = std::max(f.r, (*p - f.c).norm());
    const double len = f.N.norm();
    f.N = len > 0 ? Vec3(f.N / len) : Vec3::Zero();
    const Vec3 V = orthographic ? Vec3(-forward) : Vec3((eye - f.c).normalized());
    if (f.N.dot(V) < 0) f.N = -f.N;
    return f;
}

/// One light's bound on |term(x) − term(centroid)| over the face, per colour
/// channel. N is fixed; L turns by at most theta_l and V by theta_v, so the
/// angle of N·L moves by ≤ theta_l, that of R·V by ≤ theta_l + theta_v (a
/// reflection turns R as far as L), and that of N·H by ≤ π/2 times the chord
/// 2(theta_l + theta_v)/|L + V|; each term changes by at most the range of
/// max(cos, 0)^m over its angle's interval, f_att by its range over the ball.
Color light_bound(const scene::Light& light, const scene::Material& mat, const Face& f,
                  const Vec3& V, double theta_v) {
    double theta_l = 0, f_max = 1, df = 0;
    const renderer::LightVector lv = renderer::light_vector(light, f.c);
    const Vec3& L = lv.L;
    if (light.type == scene::LightType::point) {
        const double D = lv.d;
        theta_l = angular_radius(f.r, D);
        const double here = renderer::attenuation_factor(light.attenuation, D);
        f_max = renderer::attenuation_factor(light.attenuation, std::max(D - f.r, 0.0));
        df =
            std::max(f_max - here, here - renderer::attenuation_factor(light.attenuation, D + f.r));
    }
    const double phi = angle(f.N, L);
    double theta, dtheta;
    if (mat.highlight == scene::Highlight::phong) {
        theta = angle(renderer::phong_reflection(f.N, L, renderer::lambert_cosine(f.N, L)), V);
        dtheta = theta_l + theta_v;
    } else {
        const double u = (L + V).norm();
        theta = u > 0 ? angle(f.N, L + V) : std::numbers::pi / 2;
        dtheta = u > 0 ? std::min(std::numbers::pi, std::numbers::pi * (theta_l + theta_v) / u)
                       : std::numbers::pi;
    }
    // spec = 0 where N·L ≤ 0: where that changes sign across the face the
    // highlight can jump on or off.
    const double spec = lobe(theta - dtheta, mat.m);
    const double d_spec =
        highlight_change(near_terminator(phi, theta_l), theta, dtheta, dtheta, mat.m);
    const double d_diffuse = lobe_change(phi, theta_l, 1.0);
    const Color kd = mat.kd * mat.Od, ks = mat.ks * mat.Os;
    return light.intensity * (f_max * (kd * d_diffuse + ks * d_spec) +
                              df * (kd * lobe(phi - theta_l, 1.0) + ks * spec));
}

}  // namespace

double flat_shading_bound(const scene::Scene& scene, int index, const scene::TriangleMesh& world) {
    const scene::Object& object = scene.objects[std::size_t(index)];
    const scene::Camera& cam = scene.camera;
    const bool ortho = cam.type == scene::CameraType::orthographic;
    const Vec3 forward = (cam.look_at - cam.position).normalized();
    double worst = 0;
    for (std::size_t t = 0; t < world.triangle_count(); ++t) {
        const Face f = face_at(world, t, cam.position, forward, ortho);
        const Vec3 V = ortho ? Vec3(-forward) : Vec3((cam.position - f.c).normalized());
        const double theta_v = ortho ? 0.0 : angular_radius(f.r, (cam.position - f.c).norm());
        const int mi = world.material_ids.empty() ? object.material : world.material_ids[t];
        const scene::Material& mat = scene.materials[std::size_t(mi)];
        Color sum = Color::Zero();
        for (const scene::Light& l : scene.lights) sum += light_bound(l, mat, f, V, theta_v);
        worst = std::max(worst, sum.maxCoeff());
    }
    return worst;
}

std::size_t equal_normal_triangles(const scene::TriangleMesh& world) {
    if (!world.has_vertex_normals()) return 0;
    std::size_t count = 0;
    for (std::size_t t = 0; t < world.triangle_count(); ++t) {
        const auto& tri = world.triangles[t];
        const Vec3 &n0 = world.normals[tri[0]], &n1 = world.normals[tri[1]],
                   &n2 = world.normals[tri[2]];
        // POV-Ray's test (mesh.cpp): squared differences below 1e-10.
        if ((n0 - n1).squaredNorm() >= 1e-10 || (n0 - n2).squaredNorm() >= 1e-10) continue;
        const Vec3 &a = world.positions[tri[0]], &b = world.positions[tri[1]],
                   &c = world.positions[tri[2]];
        const Vec3 ng = (b - a).cross(c - a).normalized();
        if (std::abs(ng.dot(n0.normalized())) < 1 - 1e-12) ++count;
    }
    return count;
}

MeshShading map_mesh_shading(const scene::Scene& scene, int index, const scene::TriangleMesh& world,
                             Shading mode) {
    const std::string subject = fmt::format("objects[{}]", index);
    MeshShading out;
    const bool smooth = world.has_vertex_normals();
    switch (mode) {
        case Shading::flat: {
            const double bound = flat_shading_bound(scene, index, world);
            out.entry = {
                "shading.flat", subject, bound == 0 ? Fidelity::exact : Fidelity::approximate,
                "mesh2 without normals: POV-Ray evaluates the face normal per pixel, native "
                "flat evaluates once per face at its centroid; they differ as L, V and "
                "f_att vary across a face (bound from each face's bounding ball)",
                Bound{bound, BoundKind::absolute}};
            if (!std::isfinite(bound)) {
                out.entry.status = Fidelity::unsupported;
                out.entry.bound.reset();
            }
            return out;
        }
        case Shading::gouraud:
            out.write_normals = smooth;
            out.entry = {"shading.gouraud", subject, Fidelity::unsupported,
                         "POV-Ray has no Gouraud shading: exported with Phong shading (mesh2 "
                         "normal_vectors, interpolated per pixel), which differs wherever lighting "
                         "is not linear across a triangle (highlights most)",
                         std::nullopt};
            return out;
        case Shading::automatic:
            out.write_normals = smooth;
            out.entry = {"shading.auto", subject, Fidelity::unsupported,
                         "auto is decided per mesh by the native renderer at render time: exported "
                         "with Phong shading; compare with an explicit shading mode",
                         std::nullopt};
            return out;
        case Shading::phong:
            break;
    }
    out.write_normals = smooth;
    out.entry = {"shading.phong", subject, Fidelity::exact,
                 smooth ? "mesh2 normal_vectors: interpolated barycentrically and renormalised per "
                          "pixel, as native Phong; POV-Ray flips the interpolated normal per pixel "
                          "where native flips by the seen side (differs at silhouettes only); "
                          "vertices and normals single precision (~6e-8 relative)"
                        : "faceted mesh (no vertex normals): the face normal per pixel, as native",
                 std::nullopt};
    if (const std::size_t n = equal_normal_triangles(world)) {
        out.entry.status = Fidelity::approximate;
        out.entry.why += fmt::format(
            "; {} triangles have three equal vertex normals unlike their "
            "face normal, which POV-Ray replaces by the face normal",
            n);
    }
    return out;
}

}  // namespace shadecheck::exporters::povray
