// The closed-form flat and Gouraud checks (closed_form_shading.h): each mode
// evaluated from its definition at each pixel, apart from the renderer's
// shading path.
#include "validate/closed_form_shading.h"

#include <algorithm>
#include <cmath>

#include "renderer/illumination.h"
#include "renderer/parallel.h"
#include "renderer/raytrace/bvh.h"
#include "renderer/raytrace/raytracer.h"
#include "renderer/surface_shader.h"
#include "renderer/world.h"

namespace shadecheck::validate {

namespace {

/// The colour of one pixel on triangle `t` of a flat or Gouraud mesh, hit at weights (b1, b2).
Color shaded_pixel(const renderer::World& world, const renderer::MeshInstance& inst,
                   std::uint32_t t, double b1, double b2, scene::Shading mode) {
    const scene::TriangleMesh& mesh = inst.mesh;
    const auto& tri = mesh.triangles[t];
    const Vec3 &p0 = mesh.positions[tri[0]], &p1 = mesh.positions[tri[1]],
               &p2 = mesh.positions[tri[2]];
    const double b0 = 1.0 - b1 - b2;
    const Vec3 P = b0 * p0 + b1 * p1 + b2 * p2;
    // The side the eye sees, from the counter-clockwise face normal: one sign
    // over the whole plane of the triangle.
    const Vec3 cross = (p1 - p0).cross(p2 - p0);
    const Vec3 Ng = cross.norm() > 0 ? Vec3(cross.normalized()) : Vec3(Vec3::Zero());
    const double side = Ng.dot(world.camera().to_viewer(P)) < 0 ? -1.0 : 1.0;
    const scene::Material& material = world.material(inst, t);
    Color I = Color::Zero();
    if (mode == scene::Shading::flat) {
        I = renderer::evaluate_at(world, material, (p0 + p1 + p2) / 3.0, side * Ng);
    } else {
        const double weight[3] = {b0, b1, b2};
        for (std::size_t c = 0; c < 3; ++c) {
            const Vec3 N = mesh.has_vertex_normals() ? mesh.normals[tri[c]] : Ng;
            I += weight[c] *
                 renderer::evaluate_at(world, material, mesh.positions[tri[c]], side * N);
        }
    }
    const auto& cue = world.scene().depth_cue;
    return cue ? renderer::apply_depth_cue(*cue, I, world.camera().view_depth(P)) : I;
}

}  // namespace

std::vector<ClosedFormShading> closed_form_shading(const scene::Scene& s) {
    // One World and one primary trace serve every mode the scene's meshes use.
    const renderer::World world(s, s.render.shading);
    std::vector<ClosedFormShading> out;
    for (const scene::Shading mode : {scene::Shading::flat, scene::Shading::gouraud})
        for (const auto& m : world.meshes())
            if (!m.analytic && m.shading == mode) {
                out.push_back({mode, {}, {}, 0});
                break;
            }
    if (out.empty()) return out;
    const renderer::raytrace::Bvh bvh(world);
    const renderer::raster::VisibilityBuffer vis = renderer::raytrace::trace_primary(world, bvh);
    const int W = s.image.width, H = s.image.height;
    const std::size_t n = std::size_t(W) * std::size_t(H);
    std::vector<std::vector<float>> rgb(out.size(), std::vector<float>(3 * n, 0.0f));
    for (ClosedFormShading& f : out) f.covered.assign(n, 0);
    renderer::parallel_chunks(0, H, 1, [&](int j) {
        for (int i = 0; i < W; ++i) {
            const std::size_t p = vis.index(i, j);
            const renderer::SurfaceHit& hit = vis.hits[p];
            if (!std::isfinite(vis.depth[p]) || hit.primitive >= world.triangle_count()) continue;
            const renderer::PrimitiveRef ref = world.resolve(hit.primitive);
            if (ref.mesh->analytic) continue;
            for (std::size_t k = 0; k < out.size(); ++k) {
                if (ref.mesh->shading != out[k].mode) continue;
                const Color I =
                    shaded_pixel(world, *ref.mesh, ref.triangle, hit.b1, hit.b2, out[k].mode);
                for (int c = 0; c < 3; ++c) rgb[k][3 * p + std::size_t(c)] = float(I[c]);
                out[k].covered[p] = 1;
            }
        }
    });
    for (std::size_t k = 0; k < out.size(); ++k) {
        for (const std::uint8_t c : out[k].covered) out[k].pixels += c;
        out[k].image = compare::make_image(W, H, {"R", "G", "B"}, std::move(rgb[k]));
    }
    return out;
}

void fill_uncovered(ClosedFormShading& form, const renderer::Render& native) {
    for (std::size_t p = 0; p < form.covered.size(); ++p)
        if (!form.covered[p])
            for (std::size_t c = 0; c < 3; ++c)
                form.image.pixels[3 * p + c] = native.rgb[3 * p + c];
}

ScreenWeights screen_weights(const renderer::CameraModel& camera, const std::array<Vec3, 3>& world,
                             double x, double y) {
    ScreenWeights w;
    for (std::size_t k = 0; k < 3; ++k) {
        const Vec3 pc = camera.camera_from_world(world[k]);
        w.raster[k] = camera.raster_from_camera(pc);
        w.z[k] = pc.z();
    }
    const auto cross = [](const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); };
    const Vec2 c(x, y), e1 = w.raster[1] - w.raster[0], e2 = w.raster[2] - w.raster[0];
    w.den = cross(e1, e2);
    const double l1 = cross(c - w.raster[0], e2) / w.den, l2 = cross(e1, c - w.raster[0]) / w.den;
    w.screen = {1 - l1 - l2, l1, l2};
    return w;
}

std::array<double, 3> ScreenWeights::perspective() const {
    const std::array<double, 3> q = {screen[0] / z[0], screen[1] / z[1], screen[2] / z[2]};
    const double sum = q[0] + q[1] + q[2];
    return {q[0] / sum, q[1] / sum, q[2] / sum};
}

double ScreenWeights::outside() const {
    // −λ'_k times the altitude from vertex k.
    double d = 0;
    for (std::size_t k = 0; k < 3; ++k)
        if (screen[k] < 0)
            d = std::max(
                d, -screen[k] * std::abs(den) / (raster[(k + 2) % 3] - raster[(k + 1) % 3]).norm());
    return d;
}

}  // namespace shadecheck::validate
