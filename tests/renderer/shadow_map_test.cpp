// Shadow maps against brute-force shadow rays (every primitive, no BVH), on
// the built-in shadow scenes and on scenes that drive the method into its
// failure regimes: acne without bias, detached shadows with too much of it.
// Run with -s to see the measured fractions (docs/shadows.md quotes them).
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <utility>

#include "renderer/raster/shadow_map.h"
#include "scene/loader.h"
#include "shadow_reference.h"
#include "test_scenes.h"

using namespace shadecheck;
using renderer::raster::ShadowMaps;
using renderer::raster::ShadowMapSettings;
using test::Receiver;
using test::receivers;
using test::ReferenceShadows;
using test::Tally;
using test::tally;

namespace {

scene::Scene builtin(const std::string& name) {
    return scene::load_scene(std::string(SHADECHECK_SCENES) + "/" + name + ".json");
}

/// A floor plane (size 8 at y = 0) seen from above, lit by one light.
scene::Scene floor_scene(const scene::Light& light) {
    scene::Scene s = test::empty_scene(320, 240);
    s.camera.position = Vec3(0, 6, 5);
    s.camera.look_at = Vec3(0, 0, -0.5);
    const int grey = test::add_material(s, 0.2, 0.8, 0, 1);
    test::add_plane(s, Vec3::Zero(), Vec3::UnitY(), 8, grey);
    s.lights.push_back(light);
    s.lights.back().shadows = true;
    return s;
}

scene::Light with_shadows(scene::Light l) {
    l.shadows = true;
    return l;
}

/// An axis-aligned cube of half-size h centered at c.
void add_cube(scene::Scene& s, const Vec3& c, double h, int material) {
    test::add_box(s, c - Vec3::Constant(h), c + Vec3::Constant(h), material);
}

}  // namespace

TEST_CASE(
    "shadow map: each cube face looks its own way: an off-center occluder on every axis "
    "and one across a seam shadow the points behind them and no mirrored point",
    "[shadow-map]") {
    scene::Scene s = test::empty_scene(8, 8);
    const int m = test::add_material(s, 0.2, 0.8, 0, 1);
    const Vec3 light(0.3, -0.2, 0.1);
    std::vector<Vec3> occluders;  // directions from the light, length 2
    for (int f = 0; f < 6; ++f) {
        const int axis = f / 2;
        Vec3 d = Vec3::Zero();
        d[axis] = f % 2 ? -2 : 2;
        d[(axis + 1) % 3] = 0.6;
        d[(axis + 2) % 3] = 0.3;
        occluders.push_back(d);
    }
    occluders.push_back(Vec3(1.4, 1.4, 0.2));  // across the +X/+Y seam
    for (const Vec3& d : occluders) add_cube(s, light + d, 0.25, m);
    s.lights.push_back(with_shadows(test::point_light(light, Color::Ones())));
    const renderer::World world(s, s.render.shading);
    ShadowMapSettings settings;
    settings.resolution = 256;
    const ShadowMaps maps(world, settings);
    REQUIRE(maps.face_count(0) == 6);
    for (const Vec3& d : occluders) {
        INFO("occluder at light + (" << d.transpose() << ")");
        const auto S = [&](const Vec3& dir) {
            return maps.visibility(0, light + dir, -dir.normalized(), renderer::kNoPrimitive);
        };
        CHECK(S(2 * d) == Approx(0));    // behind the occluder
        CHECK(S(0.5 * d) == Approx(1));  // between the light and the occluder
        int major = 0;
        d.cwiseAbs().maxCoeff(&major);
        for (int k = 0; k < 3; ++k) {  // mirrored across the face's center line: in the clear
            if (k == major) continue;
            Vec3 mirrored = 2 * d;
            mirrored[k] = -mirrored[k];
            CHECK(S(mirrored) == Approx(1));
        }
    }
    // Points behind the seam occluder on both sides of the seam.
    for (const Vec3& off : {Vec3(0.1, -0.1, 0), Vec3(-0.1, 0.1, 0)})
        CHECK(maps.visibility(0, light + 2 * occluders.back() + off, -Vec3(1, 1, 0).normalized(),
                              renderer::kNoPrimitive) == Approx(0));
}

TEST_CASE(
    "shadow map: a directional light's map shadows the points behind an off-center occluder, "
    "not their mirror images, and leaves points outside its coverage lit",
    "[shadow-map]") {
    scene::Scene s = test::empty_scene(8, 8);
    const int m = test::add_material(s, 0.2, 0.8, 0, 1);
    test::add_plane(s, Vec3(0, -2, 0), Vec3::UnitY(), 8, m);
    const Vec3 C(1.5, 0.5, -1.0);
    add_cube(s, C, 0.3, m);
    const Vec3 d = Vec3(-0.3, -1, -0.2).normalized();  // the way light travels
    s.lights.push_back(with_shadows(test::directional_light(d, Color::Ones())));
    s.lights.push_back(with_shadows(test::directional_light(-Vec3::UnitY(), Color::Ones())));
    const renderer::World world(s, s.render.shading);
    ShadowMapSettings settings;
    settings.resolution = 256;
    const ShadowMaps maps(world, settings);
    for (std::size_t l = 0; l < 2; ++l) {
        const Vec3 dir = s.lights[l].direction;
        INFO("light " << l);
        REQUIRE(maps.face_count(l) == 1);
        const auto S = [&](const Vec3& P) {
            return maps.visibility(l, P, -dir, renderer::kNoPrimitive);
        };
        const Vec3 e1 = dir.unitOrthogonal(), e2 = dir.cross(e1);
        const Vec3 Q = C + 1.2 * dir;  // behind the occluder, above the floor
        CHECK(S(Q) == Approx(0));
        CHECK(S(C - 2 * dir) == Approx(1));
        CHECK(S(Q + 0.6 * e1) == Approx(1));
        CHECK(S(Q + 0.6 * e2) == Approx(1));
        // Q mirrored through the map's center, at the same depth: a flipped map would shadow it.
        const Vec3 v = Q - maps.bounds_center();
        CHECK(S(Q - 2 * (v - v.dot(dir) * dir)) == Approx(1));
        CHECK(S(C + 100 * e1) == Approx(1));   // beside the map
        CHECK(S(C + 100 * dir) == Approx(0));  // far behind: still covered, still shadowed
    }
}

TEST_CASE(
    "shadow map: a light with shadows off gets no map, and world bounds are the union of "
    "meshes and sphere bounds",
    "[shadow-map]") {
    scene::Scene s = test::empty_scene(8, 8);
    const int m = test::add_material(s, 0.2, 0.8, 0, 1);
    add_cube(s, Vec3(0, 1, 0), 0.5, m);
    scene::Object& ball = test::add_sphere(s, Vec3::Zero(), 1, m);
    ball.world_from_object = Eigen::Translation3d(3, 0, 0) * Eigen::Scaling(2.0, 1.0, 1.0);
    s.lights.push_back(test::point_light(Vec3(0, 4, 0), Color::Ones()));  // shadows off
    s.lights.push_back(with_shadows(test::point_light(Vec3(0, 4, 0), Color::Ones())));
    s.lights.push_back(test::directional_light(-Vec3::UnitY(), Color::Ones()));  // shadows off
    const renderer::World world(s, s.render.shading);
    const auto box = world.bounds();
    CHECK((box.min() - Vec3(-0.5, -1, -1)).norm() < 1e-12);
    CHECK((box.max() - Vec3(5, 1.5, 1)).norm() < 1e-12);
    ShadowMapSettings settings;
    settings.resolution = 64;
    const ShadowMaps maps(world, settings);
    CHECK(maps.face_count(0) == 0);
    CHECK(maps.face_count(1) == 6);
    CHECK(maps.face_count(2) == 0);
    CHECK(maps.face_count(3) == 0);  // no such light
    const Vec3 below(0, 0, 0);       // under the cube
    CHECK(maps.visibility(1, below, Vec3::UnitY(), renderer::kNoPrimitive) == Approx(0));
    CHECK(maps.visibility(0, below, Vec3::UnitY(), renderer::kNoPrimitive) == Approx(1));
    CHECK(maps.visibility(2, below, Vec3::UnitY(), renderer::kNoPrimitive) == Approx(1));
}

TEST_CASE(
    "shadow map: at the defaults it agrees with brute-force shadow rays on >= 99% of the "
    "receiver pixels and of the truly lit pixels of every built-in shadow scene, per light",
    "[shadow-map]") {
    for (const char* name :
         {"shadow-sphere-on-plane", "shadow-overlapping-lights", "shadow-thin-occluder"}) {
        const scene::Scene s = builtin(name);
        const renderer::World world(s, s.render.shading);
        const ShadowMaps maps(world);
        const auto points = receivers(world);
        for (std::size_t l = 0; l < s.lights.size(); ++l) {
            const Tally t = tally(world, maps, l, points);
            INFO(name << " light " << l << ": lit " << t.lit << " shadowed " << t.shadowed
                      << " acne " << t.acne << " leaks " << t.leaks);
            CHECK(t.shadowed > 100);  // the scene does cast a shadow for this light
            CHECK(t.invalid == 0);
            CHECK(t.agreement() >= 0.99);
            CHECK(1.0 - t.acne_fraction() >= 0.99);
        }
    }
}

TEST_CASE(
    "shadow map: disagreement with shadow rays falls as the resolution grows "
    "(64 -> 256 -> 1024 texels)",
    "[shadow-map]") {
    for (const char* name : {"shadow-sphere-on-plane", "shadow-overlapping-lights"}) {
        const scene::Scene s = builtin(name);
        const renderer::World world(s, s.render.shading);
        const auto points = receivers(world);
        for (std::size_t l = 0; l < s.lights.size(); ++l) {
            std::vector<double> wrong;
            for (int resolution : {64, 256, 1024}) {
                ShadowMapSettings settings;
                settings.resolution = resolution;
                wrong.push_back(1.0 -
                                tally(world, ShadowMaps(world, settings), l, points).agreement());
            }
            INFO(name << " light " << l << ": " << wrong[0] << " " << wrong[1] << " " << wrong[2]);
            CHECK(wrong[0] > wrong[1]);
            CHECK(wrong[1] > wrong[2]);
        }
    }
}

TEST_CASE(
    "shadow map: at bias 0 a plane under a light at 30 degrees elevation acnes on about half of "
    "its truly lit pixels at every resolution, a bias above the planar bound of 0.71 texel removes "
    "it",
    "[shadow-map]") {
    const double e = 30.0 * std::numbers::pi / 180.0;  // light elevation: |Ng·L| = sin(30°) = ½
    for (const scene::Light& light :
         {test::point_light(Vec3(0, 5 * std::sin(e), -5 * std::cos(e)), Color::Ones()),
          test::directional_light(Vec3(0, -std::sin(e), std::cos(e)), Color::Ones())}) {
        const scene::Scene s = floor_scene(light);
        const renderer::World world(s, s.render.shading);
        const auto points = receivers(world);
        for (int resolution : {128, 512, 2048}) {
            ShadowMapSettings settings;
            settings.resolution = resolution;
            const ShadowMaps maps(world, settings);
            const Tally raw = tally(world, maps.refiltered(0, 1), 0, points);
            const Tally below = tally(world, maps.refiltered(0.3, 1), 0, points);
            const Tally bound = tally(world, maps.refiltered(0.75, 1), 0, points);
            const Tally biased = tally(world, maps, 0, points);
            INFO((light.type == scene::LightType::point ? "point" : "directional")
                 << " light, " << resolution << " texels, lit " << raw.lit << "; acne at bias 0: "
                 << raw.acne_fraction() << ", 0.3: " << below.acne_fraction()
                 << ", 0.75: " << bound.acne_fraction() << ", 1: " << biased.acne_fraction());
            REQUIRE(raw.lit > 10000);
            CHECK(raw.shadowed == 0);
            // P's depth is the texel center's ± a sub-texel step of either sign.
            CHECK(raw.acne_fraction() >= 0.25);
            CHECK(raw.acne_fraction() <= 0.75);
            // Below the planar bound (√2/2 texel) some acne is left, above it none.
            CHECK(below.acne > 0);
            CHECK(below.acne_fraction() < raw.acne_fraction());
            // Directional: the depth slope runs along the map's y axis, w·tan 60° per texel,
            // so P acnes where its offset from the texel center exceeds bias·w/cos 60°.
            if (light.type == scene::LightType::directional)
                CHECK(below.acne_fraction() == Approx(0.5 - 0.3 / std::sin(2 * e)).margin(0.05));
            CHECK(bound.acne == 0);
            CHECK(biased.acne == 0);
        }
    }
}

namespace {

/// A thin wall (thickness t, height 1.5, width 3) standing on the floor,
/// lit by a directional light at 45° elevation from +z: its shadow falls on
/// z < −t/2, and a floor point at distance s behind the wall is (s + t)/cos 45°
/// behind the wall's lit face along the light.
struct WallScene {
    static constexpr double t = 0.04, height = 1.5, half_width = 1.5;
    scene::Scene scene;
    WallScene() : scene(floor_scene(test::directional_light(Vec3(0, -1, -1), Color::Ones()))) {
        scene.camera.position = Vec3(2, 5, -6);
        scene.camera.look_at = Vec3(0, 0, -1);
        const int wall = test::add_material(scene, 0.2, 0.8, 0, 1);
        test::add_box(scene, Vec3(-half_width, 0, -t / 2), Vec3(half_width, height, t / 2), wall);
    }
    /// Distance behind the wall's shadow-side face of a floor point.
    static double behind(const Vec3& P) { return -t / 2 - P.z(); }
};

}  // namespace

TEST_CASE(
    "shadow map: a large bias detaches the contact shadow of a wall by the width theory "
    "predicts (bias·w·cot(elevation) − thickness), shrinking with resolution",
    "[shadow-map]") {
    const WallScene wall;
    const renderer::World world(wall.scene, wall.scene.render.shading);
    const auto points = receivers(world);
    const std::uint32_t floor_primitives = 2;  // the plane is object 0: triangles 0 and 1
    const auto on_floor = [&](const Receiver& r) { return r.primitive < floor_primitives; };
    struct Case {
        int resolution;
        double bias;
    };
    for (const Case c : {Case{512, 20}, Case{512, 10}, Case{1024, 20}, Case{2048, 1}}) {
        ShadowMapSettings settings;
        settings.resolution = c.resolution;
        const ShadowMaps maps = ShadowMaps(world, settings).refiltered(c.bias, 1);
        const double w = 2 * maps.bounds_radius() / c.resolution;
        const double detach = c.bias * w * 1.0 - WallScene::t;  // cot 45° = 1
        const auto band = [&](double lo, double hi) {
            return [&, lo, hi](const Receiver& r) {
                const double s = WallScene::behind(r.P);
                return on_floor(r) && s > lo && s < hi && std::abs(r.P.x()) < 1.4;
            };
        };
        const Tally near = tally(world, maps, 0, points, band(0, 0.5 * detach));
        const Tally far =
            tally(world, maps, 0, points, band(1.5 * std::max(detach, 0.0) + 2 * w, 1.4));
        const Tally contact = tally(world, maps, 0, points, band(0, 0.5));
        INFO(c.resolution << " texels, bias " << c.bias << ": detached width " << detach
                          << "; lit: " << contact.leak_fraction() << " of " << contact.shadowed
                          << " shadowed pixels within 0.5 of the wall, " << near.leak_fraction()
                          << " within half the width, " << far.leak_fraction()
                          << " beyond 1.5 widths");
        REQUIRE(contact.shadowed > 500);
        CHECK(far.shadowed > 1000);
        CHECK(far.leak_fraction() <= 0.01);
        if (detach > 0) {
            CHECK(near.shadowed > 50);
            CHECK(near.leak_fraction() >= 0.95);
            // Receivers spread about evenly over s in (0, 0.5): the detached share is width / 0.5.
            CHECK(contact.leak_fraction() == Approx(detach / 0.5).margin(0.06));
        } else {
            CHECK(contact.leaks == 0);  // the defaults keep a 0.04-thick wall's shadow attached
        }
    }
}

namespace {

/// Whether the true visibility somewhere on two rings (radius rho and rho/2)
/// around P in its tangent plane differs from `at_P`.
bool boundary_within(const ReferenceShadows& ref, const Receiver& r, double rho, double at_P) {
    const Vec3 e1 = r.Ng.unitOrthogonal(), e2 = r.Ng.cross(e1);
    for (int k = 0; k < 64; ++k) {
        const double a = 2 * std::numbers::pi * (k % 32) / 32, radius = k < 32 ? rho : 0.5 * rho;
        const Vec3 Q = r.P + radius * (std::cos(a) * e1 + std::sin(a) * e2);
        if (ref.visibility(0, Q, r.Ng, r.primitive) != at_P) return true;
    }
    return false;
}

/// Whether a 4-neighbour pixel on the same object has the other true state.
bool boundary_pixel(const renderer::World& world, const std::vector<Receiver>& by_pixel,
                    const std::vector<double>& truth, const Receiver& r) {
    const int W = world.camera().width(), H = world.camera().height();
    const auto object = [&](std::uint32_t p) {
        const renderer::PrimitiveRef ref = world.resolve(p);
        return ref.sphere ? ref.sphere->object : ref.mesh->object;
    };
    const double t0 = truth[std::size_t(r.j * W + r.i)];
    for (auto [di, dj] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        const int i = r.i + di, j = r.j + dj;
        if (i < 0 || j < 0 || i >= W || j >= H) continue;
        const std::size_t q = std::size_t(j * W + i);
        if (truth[q] >= 0 && truth[q] != t0 && object(by_pixel[q].primitive) == object(r.primitive))
            return true;
    }
    return false;
}

}  // namespace

TEST_CASE(
    "shadow map: PCF gives fractional visibility only within its kernel of a true shadow "
    "boundary, and gives it at nearly every boundary pixel",
    "[shadow-map]") {
    const scene::Scene s = builtin("shadow-sphere-on-plane");
    const renderer::World world(s, s.render.shading);
    const ReferenceShadows ref(world);
    const auto points = receivers(world);
    const Vec3 light = s.lights[0].position;
    // True visibility per pixel (−1 where the light's term is zero or nothing is seen).
    std::vector<double> truth(std::size_t(s.image.width * s.image.height), -1);
    std::vector<Receiver> by_pixel(truth.size());
    for (const Receiver& r : points) {
        by_pixel[std::size_t(r.j * s.image.width + r.i)] = r;
        if (r.Ng.dot(light - r.P) > 0)
            truth[std::size_t(r.j * s.image.width + r.i)] =
                ref.visibility(0, r.P, r.Ng, r.primitive);
    }
    ShadowMapSettings settings;
    settings.resolution = 256;
    const ShadowMaps unfiltered(world, settings);
    for (int pcf : {3, 5}) {
        const ShadowMaps maps = unfiltered.refiltered(settings.bias, pcf);
        int fractional = 0, far_from_boundary = 0, boundary = 0, boundary_fractional = 0;
        for (const Receiver& r : points) {
            const double t0 = truth[std::size_t(r.j * s.image.width + r.i)];
            if (t0 < 0) continue;
            const double S = maps.visibility(0, r.P, r.Ng, r.primitive);
            const bool frac = S > 0 && S < 1;
            // The kernel's reach on the receiver: k/2 texels (diagonal) plus one, stretched by
            // 1/|Ng·L|.
            const Vec3 d = r.P - light;
            const double w = 2 * d.cwiseAbs().maxCoeff() / settings.resolution;
            const double c = std::max(r.Ng.dot(-d.normalized()), renderer::raster::kMinBiasCos);
            const double rho = (0.5 * pcf * std::sqrt(2.0) + 1) * w / c;
            fractional += frac;
            far_from_boundary += frac && !boundary_within(ref, r, rho, t0);
            const bool edge = boundary_pixel(world, by_pixel, truth, r);
            boundary += edge;
            boundary_fractional += edge && frac;
        }
        INFO("pcf " << pcf << ": fractional " << fractional << ", of which far from a boundary "
                    << far_from_boundary << "; boundary pixels " << boundary << ", fractional "
                    << boundary_fractional);
        CHECK(fractional > 200);
        CHECK(far_from_boundary == 0);
        CHECK(boundary > 100);
        CHECK(double(boundary_fractional) / boundary >= 0.9);
    }
}

TEST_CASE(
    "shadow map: visibility is a number in [0, 1] for any input: seeded random points and "
    "normals, points at and inside lights and occluders, non-finite input, an empty world",
    "[shadow-map]") {
    scene::Scene s = test::empty_scene(8, 8);
    const int m = test::add_material(s, 0.2, 0.8, 0, 1);
    test::add_plane(s, Vec3::Zero(), Vec3::UnitY(), 8, m);
    test::add_sphere(s, Vec3(0, 1.2, 0), 0.8, m);
    add_cube(s, Vec3(2, 0.5, 0), 0.5, m);
    for (const Vec3& p :
         {Vec3(0, 4, 0), Vec3(0, 1.2, 0), Vec3(2, 0.5, 0), Vec3(1, 0, 1),
          Vec3(1e17, 1e17, 0)})  // above, at the sphere's center, in the cube, on the floor, far
        s.lights.push_back(with_shadows(test::point_light(p, Color::Ones())));
    for (const Vec3& d : {Vec3(0, -1, 0), Vec3(1, 0, 0), Vec3(0.3, -1, 0.2)})
        s.lights.push_back(with_shadows(test::directional_light(d, Color::Ones())));
    const renderer::World world(s, s.render.shading);
    ShadowMapSettings settings;
    settings.resolution = 64;
    const ShadowMaps base(world, settings);
    const double nan = std::numeric_limits<double>::quiet_NaN(), inf = INFINITY;
    for (const ShadowMaps& maps :
         {base.refiltered(0, 1), base.refiltered(3, 4), base.refiltered(1, 15)}) {
        for (int seed : {1, 2, 3}) {
            INFO("seed " << seed << " bias " << maps.settings().bias << " pcf "
                         << maps.settings().pcf);
            std::mt19937 rng(seed);
            std::uniform_real_distribution<double> u(-20, 20);
            int bad = 0;
            for (std::size_t l = 0; l < s.lights.size(); ++l) {
                std::vector<Vec3> P = {s.lights[l].position, Vec3(nan, 0, 0), Vec3(inf, 0, 0),
                                       Vec3::Constant(1e300)};
                for (int k = 0; k < 500; ++k) P.push_back(Vec3(u(rng), u(rng), u(rng)));
                for (const Vec3& p : P)
                    for (const Vec3& n : {Vec3(Vec3(u(rng), u(rng), u(rng)).normalized()),
                                          Vec3(Vec3::Zero()), Vec3(nan, nan, nan)}) {
                        const double S = maps.visibility(l, p, n, std::uint32_t(rng() % 20));
                        bad += !(S >= 0 && S <= 1);
                    }
            }
            CHECK(bad == 0);
        }
    }
    scene::Scene empty = test::empty_scene(8, 8);
    empty.lights = s.lights;
    const renderer::World nothing(empty, empty.render.shading);
    const ShadowMaps none(nothing, settings);
    CHECK(none.bounds_radius() == 0);
    for (std::size_t l = 0; l < empty.lights.size(); ++l)
        CHECK(none.visibility(l, Vec3(0.5, 0.5, 0.5), Vec3::UnitY(), 0) == Approx(1));
}

TEST_CASE(
    "shadow map: settings out of range are refused with a message naming the setting, and "
    "refiltering equals rebuilding with the same settings",
    "[shadow-map]") {
    const scene::Scene s = builtin("shadow-sphere-on-plane");
    const renderer::World world(s, s.render.shading);
    const auto refused = [&](ShadowMapSettings st, const char* word) {
        CHECK_THROWS_WITH(ShadowMaps(world, st), Catch::Contains(word));
    };
    refused({0, 1.0, 1}, "resolution");
    refused({8193, 1.0, 1}, "resolution");
    refused({64, -1.0, 1}, "bias");
    refused({64, std::numeric_limits<double>::quiet_NaN(), 1}, "bias");
    refused({64, 1.0, 0}, "pcf");
    refused({64, 1.0, 16}, "pcf");
    ShadowMapSettings settings{128, 2.5, 3};
    const ShadowMaps built(world, settings);
    CHECK_THROWS_WITH(built.refiltered(-1, 1), Catch::Contains("bias"));
    const ShadowMaps refiltered =
        ShadowMaps(world, ShadowMapSettings{128, 0, 1}).refiltered(2.5, 3);
    int differ = 0, fractional = 0;
    for (const Receiver& r : receivers(world)) {
        const double a = built.visibility(0, r.P, r.Ng, r.primitive);
        differ += a != refiltered.visibility(0, r.P, r.Ng, r.primitive);
        fractional += a > 0 && a < 1;
    }
    CHECK(differ == 0);
    CHECK(fractional > 0);
}
