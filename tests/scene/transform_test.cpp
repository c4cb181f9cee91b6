#include "scene/transform.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>

namespace {

using shadecheck::Affine;
using shadecheck::Vec3;
using shadecheck::scene::make_world_from_object;

void require_near(const Vec3& actual, const Vec3& expected, double tolerance = 1e-12) {
    INFO("actual " << actual.transpose() << ", expected " << expected.transpose());
    REQUIRE((actual - expected).norm() <= tolerance);
}

Eigen::Matrix3d rotation_x(double deg) {
    const double r = deg * std::numbers::pi / 180, c = std::cos(r), s = std::sin(r);
    Eigen::Matrix3d m;
    m << 1, 0, 0, 0, c, -s, 0, s, c;
    return m;
}
Eigen::Matrix3d rotation_y(double deg) {
    const double r = deg * std::numbers::pi / 180, c = std::cos(r), s = std::sin(r);
    Eigen::Matrix3d m;
    m << c, 0, s, 0, 1, 0, -s, 0, c;
    return m;
}
Eigen::Matrix3d rotation_z(double deg) {
    const double r = deg * std::numbers::pi / 180, c = std::cos(r), s = std::sin(r);
    Eigen::Matrix3d m;
    m << c, -s, 0, s, c, 0, 0, 0, 1;
    return m;
}

}  // namespace

TEST_CASE("transform: zero rotation, unit scale and zero translation give the identity",
          "[transform]") {
    const Affine a = make_world_from_object(Vec3::Ones(), Vec3::Zero(), Vec3::Zero());
    REQUIRE(a.matrix().isApprox(Eigen::Matrix4d::Identity(), 1e-15));
}

TEST_CASE("transform: +90° rotations are right-handed (X: Y→Z, Y: Z→X, Z: X→Y)", "[transform]") {
    require_near(make_world_from_object(Vec3::Ones(), {90, 0, 0}, Vec3::Zero()) * Vec3::UnitY(),
                 Vec3::UnitZ());
    require_near(make_world_from_object(Vec3::Ones(), {0, 90, 0}, Vec3::Zero()) * Vec3::UnitZ(),
                 Vec3::UnitX());
    require_near(make_world_from_object(Vec3::Ones(), {0, 0, 90}, Vec3::Zero()) * Vec3::UnitX(),
                 Vec3::UnitY());
}

TEST_CASE("transform: a point is scaled, then rotated about X, Y, Z, then translated",
          "[transform]") {
    // (1,1,1) ·S(2,3,4) → (2,3,4) ·Rx90 → (2,−4,3) ·Ry90 → (3,−4,−2) ·Rz90 → (4,3,−2) +T.
    const Affine a = make_world_from_object({2, 3, 4}, {90, 90, 90}, {10, 20, 30});
    require_near(a * Vec3(1, 1, 1), Vec3(14, 23, 28));
}

TEST_CASE("transform: translation is applied last, so it is not scaled or rotated", "[transform]") {
    const Affine a = make_world_from_object({5, 5, 5}, {30, 40, 50}, {1, -2, 3});
    require_near(a * Vec3::Zero(), Vec3(1, -2, 3));
}

TEST_CASE("transform: world_from_object equals T·Rz·Ry·Rx·S for random parameters",
          "[transform][property]") {
    for (const unsigned seed : {1u, 2u, 3u, 4u, 5u, 6u, 7u, 8u}) {
        INFO("seed " << seed);
        std::mt19937 rng(seed);
        std::uniform_real_distribution<double> angle(-360, 360), scale(0.1, 5), offset(-10, 10);
        const Vec3 s(scale(rng), scale(rng), scale(rng));
        const Vec3 r(angle(rng), angle(rng), angle(rng));
        const Vec3 t(offset(rng), offset(rng), offset(rng));
        const Affine a = make_world_from_object(s, r, t);
        const Eigen::Matrix3d linear =
            rotation_z(r.z()) * rotation_y(r.y()) * rotation_x(r.x()) * s.asDiagonal();
        for (int trial = 0; trial < 10; ++trial) {
            const Vec3 p(offset(rng), offset(rng), offset(rng));
            require_near(a * p, linear * p + t, 1e-11);
        }
    }
}
