#include "scene/mesh.h"

namespace shadecheck::scene {

TriangleMesh transformed(const TriangleMesh& mesh, const Affine& world_from_object) {
    TriangleMesh out = mesh;
    const Eigen::Matrix3d normal_from_object = world_from_object.linear().inverse().transpose();
    for (Vec3& p : out.positions) p = world_from_object * p;
    for (Vec3& n : out.normals) {
        const Vec3 t = normal_from_object * n;
        const double len = t.norm();
        n = len > 0 ? Vec3(t / len) : n;
    }
    if (world_from_object.linear().determinant() < 0)
        for (auto& tri : out.triangles) std::swap(tri[1], tri[2]);
    return out;
}

}  // namespace shadecheck::scene
