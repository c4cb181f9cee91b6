// The batch shader (renderer/shade_batch.cpp) against the one-pixel shader:
// the same samples, bit for bit, for every kind of light, attenuation,
// highlight, camera, depth cue and shadow, on meshes with and without vertex
// normals; and it is offered exactly the meshes it serves.
#include <catch2/catch.hpp>

#include <cstring>
#include <random>

#include "renderer/raytrace/bvh.h"
#include "renderer/raytrace/ray_shadows.h"
#include "renderer/surface_shader.h"
#include "renderer/world.h"
#include "scene/teapot.h"
#include "scene/tessellate.h"
#include "test_scenes.h"

using namespace shadecheck;
using renderer::PixelSample;
using renderer::SurfaceHit;

namespace {

bool same_bits(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

bool same_bits(const PixelSample& a, const PixelSample& b) {
    for (int c = 0; c < 3; ++c)
        if (!same_bits(a.rgb[c], b.rgb[c]) || !same_bits(a.normal[c], b.normal[c])) return false;
    return same_bits(a.depth, b.depth) && a.object_id == b.object_id;
}

/// A triangle whose vertex normals cancel at its centre (the interpolated
/// normal is zero there: the shader falls back to the face normal).
scene::TriangleMesh opposed_normals() {
    scene::TriangleMesh m;
    m.positions = {Vec3(-1, -1, 0.5), Vec3(1, -1, 0.5), Vec3(0, 1, 0.5)};
    m.normals = {Vec3(0, 0, 1), Vec3(0, 0, -1), Vec3(0, 0, 1)};
    m.triangles = {{0, 1, 2}};
    return m;
}

scene::Scene busy_scene(bool orthographic, bool depth_cue, bool shadows) {
    scene::Scene s = test::empty_scene(64, 64);
    if (orthographic) {
        s.camera.type = scene::CameraType::orthographic;
        s.camera.height = 4;
    }
    const int phong =
        test::add_material(s, 0.2, 0.6, 0.5, 30, Color(0.9, 0.5, 0.2), Color(1, 0.9, 0.8));
    const int blinn = test::add_material(s, 0.1, 0.5, 0.7, 7.5, Color(0.3, 0.6, 0.9), Color::Ones(),
                                         scene::Highlight::blinn);
    const int matte = test::add_material(s, 0.3, 0.7, 0.0, 1);
    scene::Object& teapot = test::add_mesh(s, scene::teapot_mesh(4), phong);
    teapot.world_from_object = Affine(Eigen::Translation3d(0, -0.8, 0) * Eigen::Scaling(0.6));
    test::add_plane(s, Vec3(0, -0.8, 0), Vec3(0, 1, 0), 6, blinn);  // no vertex normals
    test::add_mesh(s, scene::uv_sphere_mesh({Vec3(1.4, 0.4, -0.5), 0.6, 12, 6}), blinn);
    test::add_mesh(s, opposed_normals(), matte);
    test::add_sphere(s, Vec3(-1.5, 0.3, 0), 0.4, phong);  // not batched
    s.lights.push_back(test::point_light(Vec3(3, 4, 5), Color(1, 0.9, 0.8)));
    s.lights.push_back(test::point_light(Vec3(-2, 3, 2), Color(0.5, 0.5, 0.6),
                                         scene::AttenuationModel::inverse_square));
    s.lights.push_back(test::point_light(Vec3(0, 2, 3), Color(0.7, 0.7, 0.7),
                                         scene::AttenuationModel::quadratic, 0.5, 0.2, 0.05));
    s.lights.push_back(test::directional_light(Vec3(1, -1, -0.5), Color(0.3, 0.3, 0.2)));
    // A light on a vertex of the opposed-normals triangle: d = 0 there.
    s.lights.push_back(test::point_light(Vec3(-1, -1, 0.5), Color(0.2, 0.2, 0.2)));
    for (auto& l : s.lights) l.shadows = shadows;
    if (depth_cue) s.depth_cue = scene::DepthCue{3, 8, 1, 0.2, Color(0.1, 0.2, 0.3)};
    s.render.shadows = shadows ? scene::ShadowMode::ray : scene::ShadowMode::none;
    return s;
}

/// Hits on every triangle of the meshes the batch serves: the vertices, the
/// edges' midpoints, the centroid and random points.
std::vector<SurfaceHit> hits_on(const renderer::World& world,
                                const renderer::SurfaceShader& shader) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<SurfaceHit> hits;
    for (const auto& m : world.meshes()) {
        for (std::uint32_t t = 0; t < m.mesh.triangle_count(); ++t) {
            const std::uint32_t prim = m.first_primitive + t;
            if (shader.batch_mesh(prim) < 0) continue;
            const double fixed[][2] = {
                {0, 0}, {1, 0}, {0, 1}, {0.5, 0}, {0.5, 0.5}, {0, 0.5}, {1.0 / 3, 1.0 / 3}};
            for (const auto& b : fixed) hits.push_back({prim, b[0], b[1], 0});
            for (int k = 0; k < 3; ++k) {
                const double b1 = u(rng), b2 = u(rng) * (1 - b1);
                hits.push_back({prim, b1, b2, 0});
            }
        }
    }
    return hits;
}

}  // namespace

TEST_CASE("the batch shader serves exactly the Phong meshes with one material", "[shade_batch]") {
    scene::Scene s = busy_scene(false, false, false);
    s.objects[1].shading = scene::Shading::flat;  // a plane: analytic, so Phong whatever is asked
    s.objects[2].shading = scene::Shading::gouraud;
    s.objects[3].shading = scene::Shading::flat;
    scene::TriangleMesh two = scene::uv_sphere_mesh({Vec3(0, 2, 0), 0.3, 6, 3});
    two.material_ids.assign(two.triangle_count(), 0);
    test::add_mesh(s, two, 0);
    const renderer::World world(s, scene::Shading::phong);
    const renderer::SurfaceShader shader(world);
    REQUIRE(world.meshes().size() == 5);
    for (std::size_t k = 0; k < world.meshes().size(); ++k) {
        const auto& m = world.meshes()[k];
        const bool served = k <= 1;  // the teapot and the plane
        CHECK(shader.batch_mesh(m.first_primitive) == (served ? int(k) : -1));
        CHECK(shader.batch_mesh(m.first_primitive + std::uint32_t(m.mesh.triangle_count()) - 1) ==
              (served ? int(k) : -1));
    }
    CHECK(shader.batch_mesh(world.spheres()[0].primitive) == -1);
}

TEST_CASE("the batch shader gives shade()'s samples bit for bit", "[shade_batch]") {
    for (const bool orthographic : {false, true})
        for (const bool depth_cue : {false, true})
            for (const bool shadows : {false, true}) {
                CAPTURE(orthographic, depth_cue, shadows);
                const scene::Scene s = busy_scene(orthographic, depth_cue, shadows);
                const renderer::World world(s, scene::Shading::phong);
                const renderer::raytrace::Bvh bvh(world);
                const renderer::raytrace::RayShadows oracle(world, bvh);
                const renderer::SurfaceShader shader(world, shadows ? &oracle : nullptr);
                const std::vector<SurfaceHit> hits = hits_on(world, shader);
                REQUIRE(hits.size() > 10000);

                // Batches of every size from 1 to kBatch, each of one mesh.
                std::size_t checked = 0, mismatched = 0, lit_by_all = 0;
                int size = 1;
                for (std::size_t begin = 0; begin < hits.size();) {
                    const int mesh = shader.batch_mesh(hits[begin].primitive);
                    std::vector<const SurfaceHit*> batch;
                    while (begin < hits.size() && int(batch.size()) < size &&
                           shader.batch_mesh(hits[begin].primitive) == mesh)
                        batch.push_back(&hits[begin++]);
                    PixelSample out[renderer::SurfaceShader::kBatch];
                    shader.shade_batch(mesh, batch.data(), int(batch.size()), out);
                    for (std::size_t q = 0; q < batch.size(); ++q) {
                        const PixelSample one = shader.shade(*batch[q], 0, 0);
                        ++checked;
                        if (!same_bits(one, out[q])) {
                            if (++mismatched <= 3)
                                WARN("hit on primitive " << batch[q]->primitive << " ("
                                                         << batch[q]->b1 << ", " << batch[q]->b2
                                                         << "): one " << one.rgb.transpose()
                                                         << " batch " << out[q].rgb.transpose());
                        }
                        lit_by_all += (one.rgb > 0.2).all();
                    }
                    size = size % renderer::SurfaceShader::kBatch + 1;
                }
                CHECK(checked == hits.size());
                CHECK(mismatched == 0);
                CHECK(lit_by_all > 100);  // the lights do reach the samples
            }
}
