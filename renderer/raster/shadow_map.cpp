#include "renderer/raster/shadow_map.h"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "renderer/raster/rasterizer.h"
#include "scene/error.h"

namespace shadecheck::renderer::raster {

namespace {

constexpr int kMaxResolution = 8192;  // the loader's largest image side
constexpr int kMaxPcf = 15;
// Bytes of face maps (floats) built at once.
constexpr std::size_t kBufferBudget = std::size_t(1) << 30;

/// The unit axis of cube face f: +X, −X, +Y, −Y, +Z, −Z for f = 0..5.
Vec3 face_axis(int f) {
    Vec3 a = Vec3::Zero();
    a[f / 2] = f % 2 ? -1.0 : 1.0;
    return a;
}

/// A 90° square face looking along face_axis(f) from the light; look_at at
/// the scene's bounding radius R so that the near plane is 1e-4·R.
scene::Camera cube_face_camera(const Vec3& light, int f, double R) {
    scene::Camera c;
    c.type = scene::CameraType::perspective;
    c.position = light;
    c.look_at = light + R * face_axis(f);
    c.up = f / 2 == 1 ? Vec3::UnitZ() : Vec3::UnitY();
    c.fov_y_deg = 90;
    return c;
}

/// An orthographic view along `direction` covering the sphere (center, R),
/// from 2R before its center: every point of the world has depth in [R, 3R].
scene::Camera directional_camera(const Vec3& direction, const Vec3& center, double R) {
    scene::Camera c;
    c.type = scene::CameraType::orthographic;
    c.position = center - 2.0 * R * direction;
    c.look_at = center;
    c.up = std::abs(direction.y()) > 0.9 ? Vec3::UnitZ() : Vec3::UnitY();
    c.height = 2.0 * R;
    return c;
}

/// The linear part of camera_from_world (rows: right, up, forward).
Eigen::Matrix3d camera_rotation(const CameraModel& camera) {
    const Vec3 o = camera.camera_from_world(camera.position());
    Eigen::Matrix3d M;
    for (int j = 0; j < 3; ++j)
        M.col(j) = camera.camera_from_world(camera.position() + Vec3::Unit(j)) - o;
    return M;
}

/// NaN → 0, otherwise clamped to [−limit, limit].
double clamp_slope(double g, double limit) {
    return std::isnan(g) ? 0.0 : std::clamp(g, -limit, limit);
}

/// The receiver plane's depth change per texel step in raster x and y (y
/// down) at camera-space point pc with camera-space normal n; w is the texel
/// pitch at pc. Orthographic: z = z0 − (n_x·x + n_y·y)/n_z. Perspective, with
/// u = x/z, v = y/z: ∂z/∂u = −z·n_x / (n·(u, v, 1)), likewise for v.
void receiver_gradient(bool orthographic, const Vec3& pc, const Vec3& n, double w, double& gx,
                       double& gy) {
    const double den = orthographic ? n.z() : n.dot(pc) / pc.z();
    const double limit = w / kMinBiasCos;
    gx = clamp_slope(-n.x() / den * w, limit);
    gy = clamp_slope(n.y() / den * w, limit);  // raster y grows downwards
}

}  // namespace

void validate(const ShadowMapSettings& s) {
    if (s.resolution < 1 || s.resolution > kMaxResolution)
        throw Error(
            fmt::format("shadow map resolution: expected texels per side in 1..{}, found {}",
                        kMaxResolution, s.resolution));
    if (!(s.bias >= 0) || !std::isfinite(s.bias))
        throw Error(fmt::format("shadow map bias: expected a finite number of texels ≥ 0, found {}",
                                s.bias));
    if (s.pcf < 1 || s.pcf > kMaxPcf)
        throw Error(fmt::format("shadow map pcf: expected a kernel width in 1..{} texels, found {}",
                                kMaxPcf, s.pcf));
}

ShadowMaps::ShadowMaps(const World& world, const ShadowMapSettings& settings)
    : m_settings(settings) {
    validate(settings);
    const Eigen::AlignedBox3d& box = world.bounds();
    if (!box.isEmpty()) {
        m_center = box.center();
        m_radius = 0.5 * box.diagonal().norm();
    }
    // A world of one point (or none) still gets cameras with a usable near plane.
    const double R = m_radius > 0 && std::isfinite(m_radius) ? m_radius : 1.0;
    const int n = settings.resolution;
    const auto& lights = world.scene().lights;
    std::vector<LightMaps> all(lights.size());
    for (std::size_t l = 0; l < lights.size(); ++l) {
        const scene::Light& light = lights[l];
        LightMaps& maps = all[l];
        maps.point = light.type == scene::LightType::point;
        maps.position = light.position;
        maps.direction = light.direction.normalized();
        const bool usable = maps.point ? light.position.allFinite() : maps.direction.allFinite();
        if (!light.shadows || !usable) continue;
        const auto add = [&](const scene::Camera& c) {
            const CameraModel camera(c, n, n);
            maps.faces.push_back({camera, camera_rotation(camera), {}});
        };
        // A light far from the origin still needs look_at ≠ position in floating point.
        const double R_face = std::max(R, 1e-6 * light.position.cwiseAbs().maxCoeff());
        if (maps.point)
            for (int f = 0; f < 6; ++f) add(cube_face_camera(light.position, f, R_face));
        else
            add(directional_camera(maps.direction, m_center, R));
        const bool finite = std::all_of(maps.faces.begin(), maps.faces.end(), [](const Face& f) {
            return f.camera.forward().allFinite() && f.camera_from_world.allFinite();
        });
        if (!finite) maps.faces.clear();  // a degenerate camera: no map, lit
    }
    render_faces(world, n, all);
    m_lights = std::make_shared<const std::vector<LightMaps>>(std::move(all));
}

ShadowMaps ShadowMaps::refiltered(double bias, int pcf) const {
    ShadowMaps out = *this;
    out.m_settings.bias = bias;
    out.m_settings.pcf = pcf;
    validate(out.m_settings);
    return out;
}

void ShadowMaps::render_faces(const World& world, int resolution, std::vector<LightMaps>& lights) {
    std::vector<Face*> faces;
    for (LightMaps& maps : lights)
        for (Face& face : maps.faces) faces.push_back(&face);
    // Each face is rasterized depth-only band by band (the depth test in
    // double, in a band buffer each thread reuses) and each band's depths
    // are stored as floats as it ends: a face holds only its float map, not
    // a double per texel as well (the rounding is monotonic, so the float of
    // the nearest depth is the nearest of the floats: the same map).
    const std::size_t texels = std::size_t(resolution) * std::size_t(resolution);
    const std::size_t per_face = texels * sizeof(float);
    const std::size_t batch = std::max<std::size_t>(1, kBufferBudget / per_face);
    for (std::size_t begin = 0; begin < faces.size(); begin += batch) {
        const std::size_t end = std::min(faces.size(), begin + batch);
        tbb::parallel_for(begin, end, [&](std::size_t k) {
            Face& face = *faces[k];
            const std::size_t W = std::size_t(face.camera.width());
            face.depth.resize(W * std::size_t(face.camera.height()));
            rasterize_streamed(
                world, face.camera,
                [&](const VisibilityBuffer& vb, int x0, int x1, int y0, int y1) {
                    for (int j = y0; j < y1; ++j)
                        for (int i = x0; i < x1; ++i)  // +∞ stays +∞
                            face.depth[std::size_t(j) * W + std::size_t(i)] =
                                float(vb.depth[vb.index(i, j)]);
                },
                nullptr, /*depth_only=*/true);
        });
    }
}

int ShadowMaps::face_count(std::size_t light) const {
    return light < m_lights->size() ? int((*m_lights)[light].faces.size()) : 0;
}

double ShadowMaps::visibility(std::size_t light, const Vec3& P, const Vec3& Ng,
                              std::uint32_t /*primitive*/) const {
    if (face_count(light) == 0 || !P.allFinite()) return 1.0;
    const LightMaps& maps = (*m_lights)[light];
    Vec3 L;  // unit, from P towards the light
    const Face* face = &maps.faces[0];
    if (maps.point) {
        const Vec3 d = P - maps.position;
        const double len = d.norm();
        if (!(len > 0) || !std::isfinite(len)) return 1.0;
        L = -d / len;
        int axis = 0;
        d.cwiseAbs().maxCoeff(&axis);
        face = &maps.faces[std::size_t(2 * axis + (d[axis] < 0 ? 1 : 0))];
    } else {
        L = -maps.direction;
    }
    const CameraModel& camera = face->camera;
    const Vec3 pc = camera.camera_from_world(P);  // as the rasterizer computed the map's depths
    if (!(pc.z() >= camera.near())) return 1.0;   // nothing in the map lies before P
    const Vec2 r = camera.raster_from_camera(pc);
    // Texel pitch at P's depth, across the view axis (world units).
    const double w =
        2.0 * camera.half_height() * (camera.orthographic() ? 1.0 : pc.z()) / m_settings.resolution;
    double cos_l = std::abs(Ng.dot(L));
    if (!(cos_l >= kMinBiasCos)) cos_l = kMinBiasCos;  // also catches a NaN normal
    const double z0 = pc.z() - m_settings.bias * w / cos_l;
    double gx = 0, gy = 0;
    if (m_settings.pcf > 1 && Ng.allFinite())
        receiver_gradient(camera.orthographic(), pc, face->camera_from_world * Ng, w, gx, gy);
    return filter(*face, r.x(), r.y(), z0, gx, gy, maps.point);
}

double ShadowMaps::filter(const Face& face, double x, double y, double z0, double gx, double gy,
                          bool clamp_to_edge) const {
    if (!std::isfinite(x) || !std::isfinite(y) || std::isnan(z0)) return 1.0;
    const int n = m_settings.resolution, k = m_settings.pcf;
    const double half = 0.5 * (k - 1), last = n - 1;
    int lit = 0;
    for (int b = 0; b < k; ++b) {
        const double dy = b - half;
        for (int a = 0; a < k; ++a) {
            const double dx = a - half;
            double tx = std::floor(x + dx), ty = std::floor(y + dy);
            if (tx < 0 || ty < 0 || tx > last || ty > last) {
                if (!clamp_to_edge) {
                    ++lit;  // beyond the orthographic map: not covered, lit
                    continue;
                }
                tx = std::clamp(tx, 0.0, last);
                ty = std::clamp(ty, 0.0, last);
            }
            const float stored = face.depth[std::size_t(ty) * std::size_t(n) + std::size_t(tx)];
            if (z0 + gx * dx + gy * dy <= double(stored)) ++lit;
        }
    }
    return double(lit) / double(k * k);
}

}  // namespace shadecheck::renderer::raster
