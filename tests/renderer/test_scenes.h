#pragma once
// Scenes built in code for renderer tests: one camera, explicit objects.
#include "scene/scene.h"
#include "scene/tessellate.h"

namespace shadecheck::test {

inline scene::Scene empty_scene(int width, int height) {
    scene::Scene s;
    s.name = "test";
    s.image = {width, height};
    s.camera.position = Vec3(0, 0, 5);
    s.camera.look_at = Vec3::Zero();
    s.camera.up = Vec3::UnitY();
    s.camera.fov_y_deg = 40;
    s.render.shadows = scene::ShadowMode::none;
    return s;
}

inline int add_material(scene::Scene& s, double ka, double kd, double ks, double m,
                        Color Od = Color::Ones(), Color Os = Color::Ones(),
                        scene::Highlight h = scene::Highlight::phong) {
    scene::Material mat;
    mat.name = "m" + std::to_string(s.materials.size());
    mat.ka = ka, mat.kd = kd, mat.ks = ks, mat.m = m, mat.Od = Od, mat.Os = Os, mat.highlight = h;
    s.materials.push_back(mat);
    return int(s.materials.size()) - 1;
}

inline scene::Object& add_plane(scene::Scene& s, Vec3 point, Vec3 normal, double size,
                                int material) {
    scene::Plane p{point, normal.normalized(), size};
    scene::Object o;
    o.shape = p;
    o.material = material;
    o.mesh = scene::plane_mesh(p);
    s.objects.push_back(o);
    return s.objects.back();
}

inline scene::Object& add_sphere(scene::Scene& s, Vec3 center, double radius, int material) {
    scene::Object o;
    o.shape = scene::Sphere{center, radius};
    o.material = material;
    s.objects.push_back(o);
    return s.objects.back();
}

inline scene::Object& add_box(scene::Scene& s, Vec3 lo, Vec3 hi, int material) {
    scene::Box b{lo, hi};
    scene::Object o;
    o.shape = b;
    o.material = material;
    o.mesh = scene::box_mesh(b);
    s.objects.push_back(o);
    return s.objects.back();
}

inline scene::Object& add_mesh(scene::Scene& s, scene::TriangleMesh mesh, int material,
                               scene::Shape shape = scene::MeshFile{}) {
    scene::Object o;
    o.shape = shape;
    o.material = material;
    o.mesh = std::move(mesh);
    s.objects.push_back(o);
    return s.objects.back();
}

inline scene::Light point_light(Vec3 position, Color intensity,
                                scene::AttenuationModel model = scene::AttenuationModel::none,
                                double c1 = 0, double c2 = 0, double c3 = 0) {
    scene::Light l;
    l.type = scene::LightType::point;
    l.position = position;
    l.intensity = intensity;
    l.shadows = false;
    l.attenuation = {model, c1, c2, c3};
    return l;
}

inline scene::Light directional_light(Vec3 direction, Color intensity) {
    scene::Light l;
    l.type = scene::LightType::directional;
    l.direction = direction.normalized();
    l.intensity = intensity;
    l.shadows = false;
    return l;
}

}  // namespace shadecheck::test
