#include "renderer/world.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "renderer/geometry.h"
#include "renderer/parallel.h"
#include "renderer/shading_choice.h"
#include "scene/error.h"

namespace shadecheck::renderer {

namespace {

bool usable(const Vec3& n) {
    const double len = n.norm();
    return len > 0 && std::isfinite(len);
}

/// Replaces zero or non-finite vertex normals by the area-weighted mean of the
/// adjacent face normals; counts what it repaired and what cannot be drawn.
void repair(scene::TriangleMesh& mesh, const std::string& label,
            std::vector<std::string>& warnings) {
    std::size_t non_finite = 0, zero_area = 0, normals = 0;
    std::vector<Vec3> face_sum;
    const bool check_normals = mesh.has_vertex_normals();
    if (check_normals) face_sum.assign(mesh.positions.size(), Vec3::Zero());
    for (const auto& t : mesh.triangles) {
        const Vec3 &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
        if (!a.allFinite() || !b.allFinite() || !c.allFinite()) {
            ++non_finite;
            continue;
        }
        const Vec3 n = (b - a).cross(c - a);  // length = twice the area
        if (!usable(n)) ++zero_area;
        if (check_normals && usable(n))
            for (auto v : t) face_sum[v] += n;
    }
    for (std::size_t v = 0; check_normals && v < mesh.normals.size(); ++v) {
        if (usable(mesh.normals[v])) continue;
        ++normals;
        mesh.normals[v] = usable(face_sum[v]) ? Vec3(face_sum[v].normalized()) : Vec3::UnitY();
    }
    if (non_finite)
        warnings.push_back(fmt::format("{}: {} triangles with non-finite vertices are not drawn",
                                       label, non_finite));
    if (zero_area)
        warnings.push_back(fmt::format(
            "{}: {} zero-area triangles cover no pixel and cast no shadow", label, zero_area));
    if (normals)
        warnings.push_back(
            fmt::format("{}: {} zero or non-finite vertex normals replaced by the "
                        "area-weighted mean of the adjacent face normals",
                        label, normals));
}

}  // namespace

World::World(const scene::Scene& scene, scene::Shading shading, GouraudInterpolation gouraud)
    : m_scene(scene),
      m_camera(scene.camera, scene.image.width, scene.image.height),
      m_gouraud(gouraud) {
    std::uint64_t triangles = 0;
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const scene::Object& object = scene.objects[i];
        if (const auto* s = std::get_if<scene::Sphere>(&object.shape)) {
            m_spheres.push_back(
                {int(i), SphereGeometry(object.world_from_object, s->center, s->radius), 0});
            m_choices.push_back({int(i), "sphere", object.shading.value_or(shading),
                                 scene::Shading::phong,
                                 "analytic sphere: evaluated exactly at every pixel"});
            continue;
        }
        MeshInstance instance;
        instance.object = int(i);
        instance.mesh = scene::transformed(object.mesh, object.world_from_object);
        instance.first_primitive = std::uint32_t(triangles);
        instance.analytic = scene::is_analytic(object.shape);
        repair(instance.mesh, fmt::format("objects[{}] ({})", i, scene::shape_name(object.shape)),
               m_warnings);
        triangles += instance.mesh.triangle_count();
        instance.face_normals.resize(instance.mesh.triangle_count());
        parallel_chunks(std::size_t(0), instance.face_normals.size(), kItemGrain,
                        [&](std::size_t t) {
                            instance.face_normals[t] = face_normal(instance.mesh, std::uint32_t(t));
                        });
        m_meshes.push_back(std::move(instance));
    }
    if (triangles + m_spheres.size() >= kNoPrimitive)
        throw Error("scene has too many primitives for one render (limit 4e9)");
    m_triangle_count = std::uint32_t(triangles);
    for (std::size_t k = 0; k < m_spheres.size(); ++k)
        m_spheres[k].primitive = m_triangle_count + std::uint32_t(k);

    for (MeshInstance& instance : m_meshes) {
        const scene::Object& object = scene.objects[std::size_t(instance.object)];
        const scene::Shading requested = object.shading.value_or(shading);
        ShadingChoice choice{instance.object, scene::shape_name(object.shape), requested, requested,
                             "requested"};
        if (instance.analytic) {
            choice.used = scene::Shading::phong;
            choice.reason = "analytic shape: evaluated exactly at every pixel";
        } else if (requested == scene::Shading::automatic) {
            const AutoShading picked = choose_shading(*this, instance);
            choice.used = picked.shading;
            choice.reason = picked.reason;
        }
        instance.shading = choice.used;
        m_choices.push_back(std::move(choice));
    }
    m_bounds.setEmpty();
    for (const MeshInstance& m : m_meshes)
        for (const Vec3& p : m.mesh.positions)
            if (p.allFinite()) m_bounds.extend(p);
    for (const SphereInstance& s : m_spheres) {
        const Eigen::AlignedBox3d b = s.geometry.bounds();
        if (b.min().allFinite() && b.max().allFinite()) m_bounds.extend(b);
    }
    std::sort(m_choices.begin(), m_choices.end(),
              [](const ShadingChoice& a, const ShadingChoice& b) { return a.object < b.object; });
}

bool World::vertices_beyond_near(const MeshInstance& mesh, std::uint32_t t) const {
    const auto& tri = mesh.mesh.triangles[t];
    for (int k = 0; k < 3; ++k)
        if (!(m_camera.camera_from_world(mesh.mesh.positions[tri[k]]).z() >= m_camera.near()))
            return false;
    return true;
}

void World::perspective_from_screen(const MeshInstance& mesh, std::uint32_t t, double s1, double s2,
                                    double& b1, double& b2) const {
    const auto& tri = mesh.mesh.triangles[t];
    const auto z = [&](int k) {
        return m_camera.camera_from_world(mesh.mesh.positions[tri[k]]).z();
    };
    const double q0 = (1.0 - s1 - s2) / z(0), q1 = s1 / z(1), q2 = s2 / z(2);
    const double sum = q0 + q1 + q2;
    b1 = q1 / sum;
    b2 = q2 / sum;
}

PrimitiveRef World::resolve(std::uint32_t primitive) const {
    if (primitive >= m_triangle_count)
        return {nullptr, 0, &m_spheres[primitive - m_triangle_count]};
    // Meshes are numbered in order: find the last whose first primitive ≤ primitive.
    auto it = std::upper_bound(
        m_meshes.begin(), m_meshes.end(), primitive,
        [](std::uint32_t p, const MeshInstance& m) { return p < m.first_primitive; });
    const MeshInstance& mesh = *(it - 1);
    return {&mesh, primitive - mesh.first_primitive, nullptr};
}

const scene::Material& World::material(const MeshInstance& mesh, std::uint32_t triangle) const {
    const auto& ids = mesh.mesh.material_ids;
    if (!ids.empty() && ids[triangle] >= 0) return m_scene.materials[std::size_t(ids[triangle])];
    return material_of_object(mesh.object);
}

const scene::Material& World::material_of_object(int object) const {
    return m_scene.materials[std::size_t(m_scene.objects[std::size_t(object)].material)];
}

}  // namespace shadecheck::renderer
