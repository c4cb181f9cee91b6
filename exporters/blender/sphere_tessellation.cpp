#include "exporters/blender/sphere_tessellation.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Eigenvalues>

#include "exporters/povray/fade.h"
#include "scene/tessellate.h"

namespace shadecheck::exporters::blender {

double facet_depth(const scene::TriangleMesh& m, double r) {
    double worst = 0;
    for (const auto& t : m.triangles) {
        const Vec3 &a = m.positions[t[0]], &b = m.positions[t[1]], &c = m.positions[t[2]];
        const Vec3 ab = b - a, ac = c - a;
        const Vec3 n = ab.cross(ac);
        const double n2 = n.squaredNorm();
        if (n2 <= 0) continue;
        // Circumcentre offset from a: (|ac|² (n × ab) + |ab|² (ac × n)) / (2 |n|²).
        const Vec3 o = (ac.squaredNorm() * n.cross(ab) + ab.squaredNorm() * ac.cross(n)) / (2 * n2);
        const double rho2 = std::min(o.squaredNorm(), r * r);
        worst = std::max(worst, r - std::sqrt(r * r - rho2));
    }
    return worst;
}

namespace {

/// Pixels per world unit at view depth z (perspective) or everywhere (orthographic).
double pixels_per_unit(const scene::Scene& s, double z) {
    const scene::Camera& cam = s.camera;
    if (cam.type == scene::CameraType::orthographic) return s.image.height / cam.height;
    const double half = std::tan(cam.fov_y_deg * std::numbers::pi / 360.0);
    return s.image.height / (2 * half * std::max(z, 1e-9));
}

/// |Δspec| for spec = c^m, c ≤ c_hi ≤ 1, changing by ≤ dc (as the POV-Ray flat bound).
double spec_change(double dc, double c_hi, double m) {
    const double cap = std::pow(c_hi, m);
    return std::min(cap, m >= 1 ? m * std::pow(c_hi, m - 1) * dc : std::pow(dc, m));
}

/// The bound at one visible sphere point p (normal n, unit V towards the eye).
double point_bound(const scene::Scene& s, const scene::Material& mat, const Vec3& p, const Vec3& n,
                   const Vec3& V, double eye_distance, double r, double depth) {
    const double cos_a = n.dot(V);
    const double t = depth / cos_a * 1.01 + 1e-12;  // along the ray, facet to sphere
    const double sin_a = std::sqrt(std::max(0.0, 1 - cos_a * cos_a));
    const double dN = t * sin_a / (r - depth);
    const double dV = s.camera.type == scene::CameraType::orthographic
                          ? 0.0
                          : t / std::max(eye_distance - t, 1e-12);
    const double kd = mat.kd * mat.Od.maxCoeff(), ks = mat.ks * mat.Os.maxCoeff();
    double sum = 0;
    for (const scene::Light& l : s.lights) {
        Vec3 L = -l.direction;
        double dL = 0, f = 1, df = 0;
        if (l.type == scene::LightType::point) {
            const double D = (l.position - p).norm();
            L = (l.position - p) / D;
            dL = t / std::max(D - t, 1e-12);
            f = povray::native_attenuation(l.attenuation, std::max(D - t, 1e-12));
            df = f - povray::native_attenuation(l.attenuation, D + t);
        }
        const double n_dot_l = n.dot(L);
        const double dNL = dN + dL;
        if (n_dot_l < -dNL) continue;  // unlit here and anywhere within reach
        double c, dc;
        if (mat.highlight == scene::Highlight::phong) {
            c = (2 * n_dot_l * n - L).dot(V);
            dc = 4 * dN + 3 * dL + dV;
        } else {
            const Vec3 h = L + V;
            const double u = h.norm();
            c = u > 0 ? n.dot(h) / u : 0.0;
            dc = dN + std::min(2.0, 2 * (dL + dV) / std::max(u, 1e-12));
        }
        const double c_hi = std::clamp(std::max(c, 0.0) + dc, 0.0, 1.0);
        const double dspec =
            std::abs(n_dot_l) <= dNL ? std::pow(c_hi, mat.m) : spec_change(dc, c_hi, mat.m);
        const double Ip = l.intensity.maxCoeff();
        sum += Ip * (f * (kd * std::min(dNL, 2.0) + ks * dspec) + df * (kd + ks));
    }
    return sum;
}

/// The bound over the visible sphere, sampled on a fine grid of normals.
double shading_bound(const scene::Scene& s, const Vec3& c, double r, const scene::Material& mat,
                     double depth) {
    const scene::Camera& cam = s.camera;
    const Vec3 forward = (cam.look_at - cam.position).normalized();
    constexpr int kTheta = 128, kPhi = 256;
    double worst = 0;
    for (int a = 0; a <= kTheta; ++a)
        for (int b = 0; b < kPhi; ++b) {
            const double theta = std::numbers::pi * a / kTheta;
            const double phi = 2 * std::numbers::pi * b / kPhi;
            const Vec3 n(std::sin(theta) * std::cos(phi), std::cos(theta),
                         std::sin(theta) * std::sin(phi));
            const Vec3 p = c + r * n;
            const Vec3 V = cam.type == scene::CameraType::orthographic
                               ? Vec3(-forward)
                               : Vec3((cam.position - p).normalized());
            if (n.dot(V) < kSphereMinCosine) continue;
            worst =
                std::max(worst, point_bound(s, mat, p, n, V, (cam.position - p).norm(), r, depth));
        }
    return worst;
}

}  // namespace

SphereTessellation tessellate_sphere(const scene::Scene& s, int object_index) {
    const scene::Object& obj = s.objects[std::size_t(object_index)];
    const auto& sphere = std::get<scene::Sphere>(obj.shape);
    const Eigen::Matrix3d lin = obj.world_from_object.linear();
    // A similarity (uniform scale, rotation) keeps it a sphere of radius r·k.
    const Eigen::Matrix3d gram = lin.transpose() * lin;
    const double k = std::sqrt(gram.trace() / 3);
    const bool similarity = (gram - k * k * Eigen::Matrix3d::Identity()).norm() <= 1e-9 * k * k;
    const double k_max =
        std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(gram).eigenvalues().maxCoeff());
    const Vec3 c = obj.world_from_object * sphere.center;
    const double r_world = sphere.radius * k_max;

    // Pixels per unit at the sphere's nearest view depth.
    const scene::Camera& cam = s.camera;
    const Vec3 forward = (cam.look_at - cam.position).normalized();
    const double z_near = (c - cam.position).dot(forward) - r_world;
    const double ppu = pixels_per_unit(s, z_near);

    // depth ≈ r·π²/(4·rings²) for the UV grid with segments = 2·rings; start
    // there, grow until the measured depth meets the bound, then take the
    // fewest rings that still meet it.
    const double r_obj = sphere.radius;
    const double target = kSphereTolerancePixels / (ppu * k_max);  // object units
    int rings = std::clamp(int(std::ceil(std::numbers::pi * std::sqrt(r_obj / (4 * target)))), 2,
                           kSphereMaxRings);
    scene::TriangleMesh mesh;
    double depth = 0;
    for (;;) {
        mesh = scene::uv_sphere_mesh({sphere.center, r_obj, 2 * rings, rings});
        depth = facet_depth(mesh, r_obj);
        if (depth <= target || rings >= kSphereMaxRings) break;
        rings = std::min(kSphereMaxRings, int(std::ceil(rings * 1.1)));
    }
    while (rings > 2 && depth <= target) {
        scene::TriangleMesh fewer =
            scene::uv_sphere_mesh({sphere.center, r_obj, 2 * rings - 2, rings - 1});
        const double d = facet_depth(fewer, r_obj);
        if (d > target) break;
        mesh = std::move(fewer);
        depth = d;
        --rings;
    }
    SphereTessellation out;
    out.rings = rings;
    out.segments = 2 * rings;
    out.depth = depth * k_max;
    out.depth_pixels = out.depth * ppu;
    out.world = scene::transformed(mesh, obj.world_from_object);
    if (similarity)
        out.shading_bound = shading_bound(s, c, sphere.radius * k,
                                          s.materials[std::size_t(obj.material)], out.depth);
    return out;
}

}  // namespace shadecheck::exporters::blender
