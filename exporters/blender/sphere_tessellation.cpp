#include "exporters/blender/sphere_tessellation.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Eigenvalues>

#include "exporters/lobe.h"
#include "exporters/povray/fade.h"
#include "renderer/illumination.h"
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

/// The largest distance along a camera ray from where it enters the sphere
/// (cos_a = N·V there) to where it can meet the mesh: every facet point lies
/// in the shell r − depth ≤ |x − c| ≤ r, so the ray meets the mesh before it
/// reaches the inner sphere, or within its chord when it misses that.
double shell_reach(double r, double depth, double cos_a) {
    const double disc = r * r * cos_a * cos_a - (2 * r * depth - depth * depth);
    return disc >= 0 ? r * cos_a - std::sqrt(disc) : 2 * r * cos_a;
}

/// The native equation at a point P with unit normal N seen along V
/// (depth-cued at view depth z when the scene has a cue).
Color shade(const scene::Scene& s, const scene::Material& mat, const Vec3& P, const Vec3& N,
            const Vec3& V, double z) {
    const Color I = renderer::shade(s, mat, {P, N, V});
    return s.depth_cue ? renderer::apply_depth_cue(*s.depth_cue, I, z) : I;
}

/// What the 16-bit custom normals add at one point: the change of each
/// light's term when N turns by kCustomNormalTurn (R by twice that).
double quantisation_bound(const scene::Scene& s, const scene::Material& mat, const Vec3& p,
                          const Vec3& n, const Vec3& V) {
    Color sum = Color::Zero();
    for (const scene::Light& l : s.lights) {
        const auto [L, f] = povray::native_light_at(l, p);
        const double phi = angle(n, L), d = kCustomNormalTurn;
        const bool phong = mat.highlight == scene::Highlight::phong;
        const double theta =
            phong ? angle(renderer::phong_reflection(n, L, renderer::lambert_cosine(n, L)), V)
                  : angle(n, L + V);
        const double d_spec =
            highlight_change(near_terminator(phi, d), theta, phong ? 2 * d : d, 2 * d, mat.m);
        sum += f * l.intensity *
               (mat.kd * mat.Od * lobe_change(phi, d, 1.0) + mat.ks * mat.Os * d_spec);
    }
    return sum.maxCoeff();
}

/// The bound at one visible sphere point p (unit normal n, unit V towards the
/// eye, view depth z). Along its camera ray Blender shades the facet point
/// q = p − t·V for some t ≤ shell_reach, with the radial normal of q and the
/// same V: the equation is evaluated there exactly for t on a grid of 16
/// steps, and the largest change kept, plus what the stored normals' 16-bit
/// angles add.
double point_bound(const scene::Scene& s, const scene::Material& mat, const Vec3& c, const Vec3& p,
                   const Vec3& n, const Vec3& V, double z, double r, double depth) {
    const double cos_a = std::clamp(n.dot(V), 0.0, 1.0);
    const double t_max = shell_reach(r, depth, cos_a) * 1.001 + 1e-12;
    const Vec3 forward = (s.camera.look_at - s.camera.position).normalized();
    const Color here = shade(s, mat, p, n, V, z);
    double worst = 0;
    constexpr int kSteps = 16;
    for (int k = 1; k <= kSteps; ++k) {
        const double t = t_max * k / kSteps;
        const Vec3 q = p - t * V;
        worst = std::max(worst,
                         (shade(s, mat, q, (q - c).normalized(), V, z - t * V.dot(forward)) - here)
                             .abs()
                             .maxCoeff());
    }
    return worst + quantisation_bound(s, mat, p, n, V);
}

/// The facet depth by latitude band of the UV sphere (facets shrink towards
/// the poles): a ray hitting the sphere at normal n meets the mesh within a
/// band of n's or a neighbour (it moves far less than a band along the reach).
struct BandDepths {
    std::vector<double> band;           ///< world units, per ring band
    Eigen::Matrix3d object_from_world;  ///< directions
    double at(const Vec3& n_world) const {
        const Vec3 n = (object_from_world * n_world).normalized();
        const int rings = int(band.size());
        const int k = std::clamp(
            int(std::acos(std::clamp(n.y(), -1.0, 1.0)) / std::numbers::pi * rings), 0, rings - 1);
        double d = band[std::size_t(k)];
        if (k > 0) d = std::max(d, band[std::size_t(k - 1)]);
        if (k + 1 < rings) d = std::max(d, band[std::size_t(k + 1)]);
        return d;
    }
};

/// Per ring band, the largest facet depth of its triangles (object units).
std::vector<double> band_depths(const scene::TriangleMesh& m, const Vec3& centre, double r,
                                int rings) {
    std::vector<double> out(std::size_t(rings), 0.0);
    for (const auto& t : m.triangles) {
        scene::TriangleMesh one;
        one.positions = {m.positions[t[0]], m.positions[t[1]], m.positions[t[2]]};
        one.triangles = {{0, 1, 2}};
        const Vec3 n =
            ((one.positions[0] + one.positions[1] + one.positions[2]) / 3.0 - centre).normalized();
        const int k = std::clamp(
            int(std::acos(std::clamp(n.y(), -1.0, 1.0)) / std::numbers::pi * rings), 0, rings - 1);
        out[std::size_t(k)] = std::max(out[std::size_t(k)], facet_depth(one, r));
    }
    return out;
}

/// Camera rays through pixel centres, as native (the set of centres is
/// symmetric, so the handedness of `right` does not matter here).
struct PixelRays {
    const scene::Scene& s;
    Vec3 forward, right, up;
    double half_h, half_w;
    explicit PixelRays(const scene::Scene& sc) : s(sc) {
        const scene::Camera& cam = s.camera;
        forward = (cam.look_at - cam.position).normalized();
        right = forward.cross(cam.up).normalized();
        up = right.cross(forward);
        const double aspect = double(s.image.width) / double(s.image.height);
        half_h = cam.type == scene::CameraType::orthographic
                     ? cam.height / 2
                     : std::tan(cam.fov_y_deg * std::numbers::pi / 360.0);
        half_w = half_h * aspect;
    }
    /// The first hit of pixel (i, j)'s ray on the sphere, if any.
    std::optional<Vec3> hit(int i, int j, const Vec3& c, double r) const {
        const double x = (2 * (i + 0.5) / s.image.width - 1) * half_w;
        const double y = (1 - 2 * (j + 0.5) / s.image.height) * half_h;
        Vec3 o = s.camera.position, d = forward;
        if (s.camera.type == scene::CameraType::orthographic)
            o += x * right + y * up;
        else
            d = (forward + x * right + y * up).normalized();
        const Vec3 oc = o - c;
        const double b = oc.dot(d), disc = b * b - (oc.squaredNorm() - r * r);
        if (disc < 0) return std::nullopt;
        const double t = -b - std::sqrt(disc);
        if (t <= 0) return std::nullopt;
        return o + t * d;
    }
};

/// The bound over the sphere's interior pixels, as validate has them: pixels
/// whose ray and all eight neighbours' rays hit the sphere (other objects
/// ignored, so a superset). Counts them in `pixels`.
double shading_bound(const scene::Scene& s, const Vec3& c, double r, const scene::Material& mat,
                     const BandDepths& depth, int& pixels) {
    const scene::Camera& cam = s.camera;
    const PixelRays rays(s);
    const int W = s.image.width, H = s.image.height;
    std::vector<std::optional<Vec3>> hits(std::size_t(W) * std::size_t(H));
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i)
            hits[std::size_t(j) * std::size_t(W) + std::size_t(i)] = rays.hit(i, j, c, r);
    double worst = 0;
    pixels = 0;
    for (int j = 1; j + 1 < H; ++j)
        for (int i = 1; i + 1 < W; ++i) {
            bool inside = true;
            for (int dj = -1; dj <= 1 && inside; ++dj)
                for (int di = -1; di <= 1 && inside; ++di)
                    inside = hits[std::size_t(j + dj) * std::size_t(W) + std::size_t(i + di)]
                                 .has_value();
            if (!inside) continue;
            ++pixels;
            const Vec3 p = *hits[std::size_t(j) * std::size_t(W) + std::size_t(i)];
            const Vec3 n = (p - c).normalized();
            const Vec3 V = cam.type == scene::CameraType::orthographic
                               ? Vec3(-rays.forward)
                               : Vec3((cam.position - p).normalized());
            const double z = (p - cam.position).dot(rays.forward);
            worst = std::max(worst, point_bound(s, mat, c, p, n, V, z, r, depth.at(n)));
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
    BandDepths bands{band_depths(mesh, sphere.center, r_obj, rings), lin.inverse()};
    for (double& d : bands.band) d *= k_max;
    if (similarity)
        out.shading_bound =
            shading_bound(s, c, sphere.radius * k, s.materials[std::size_t(obj.material)], bands,
                          out.interior_pixels);
    return out;
}

}  // namespace shadecheck::exporters::blender
