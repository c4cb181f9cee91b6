#pragma once
/// The scene model: what a `shadecheck-scene/1` file means once loaded and
/// validated (docs/scene-format.md). Every part reads scenes through this model.
#include <filesystem>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "scene/math.h"
#include "scene/mesh.h"

namespace shadecheck::scene {

enum class Highlight { phong, blinn };  ///< phong: max(R·V,0)^m, blinn: max(N·H,0)^m

/// The seed's material: ka, kd, ks in [0,1], exponent m > 0, Od and Os linear RGB in [0,1].
struct Material {
    std::string name;
    double ka = 0, kd = 0, ks = 0, m = 1;
    Color Od = Color::Ones();
    Color Os = Color::Ones();
    Highlight highlight = Highlight::phong;
};

enum class AttenuationModel { none, inverse_square, quadratic };

/// f_att(d): none → 1; inverse_square → 1/d²; quadratic → min(1/(c1 + c2·d + c3·d²), 1).
struct Attenuation {
    AttenuationModel model = AttenuationModel::none;
    double c1 = 0, c2 = 0, c3 = 0;
};

enum class LightType { point, directional };

struct Light {
    LightType type = LightType::point;
    Vec3 position = Vec3::Zero();     ///< point lights, world space
    Vec3 direction = -Vec3::UnitY();  ///< directional lights: unit, the way light travels
    Color intensity = Color::Ones();  ///< Ip, linear RGB
    bool shadows = true;
    Attenuation attenuation;  ///< point lights only
};

enum class CameraType { perspective, orthographic };

struct Camera {
    CameraType type = CameraType::perspective;
    Vec3 position{0, 0, 5};
    Vec3 look_at = Vec3::Zero();
    Vec3 up = Vec3::UnitY();
    double fov_y_deg = 40;  ///< perspective: full vertical field of view
    double height = 2;      ///< orthographic: world units seen vertically
};

enum class Shading { flat, gouraud, phong, automatic };  ///< "auto" in files
enum class Method { raster, raytrace };
enum class ShadowMode { ray, map, none };

struct RenderSettings {
    Method method = Method::raster;
    Shading shading = Shading::phong;
    ShadowMode shadows = ShadowMode::ray;
};

/// I' = s·I + (1−s)·color, s linear in view depth from s_near (z ≤ near) to s_far (z ≥ far).
struct DepthCue {
    double near = 1, far = 10;
    double s_near = 1, s_far = 0;
    Color color = Color::Zero();
};

/// Object-space shapes. Analytic ones (Sphere, Plane, Box) are evaluated per pixel;
/// the rest are triangle meshes whose shading mode can be chosen.
struct Sphere {
    Vec3 center = Vec3::Zero();
    double radius = 1;
};
/// A square of side `size` centered at `point`; `u_axis` is the edge direction
/// (world X projected onto the plane, or world Z when the normal is parallel to X).
struct Plane {
    Vec3 point = Vec3::Zero();
    Vec3 normal = Vec3::UnitY();  ///< unit
    double size = 1;
};
struct Box {
    Vec3 min = -Vec3::Ones();
    Vec3 max = Vec3::Ones();
};
struct TessellatedSphere {
    Vec3 center = Vec3::Zero();
    double radius = 1;
    int segments = 16;  ///< around the Y axis, ≥ 3
    int rings = 8;      ///< from pole to pole, ≥ 2
};
struct Teapot {
    int subdivisions = 4;  ///< each Bézier patch split into subdivisions² quads
};
struct MeshFile {
    std::filesystem::path file;  ///< resolved against the scene file's folder
};

using Shape = std::variant<Sphere, Plane, Box, TessellatedSphere, Teapot, MeshFile>;

/// "sphere", "plane", ... as in the scene file.
const char* shape_name(const Shape& shape);
/// True for shapes evaluated per pixel whatever the shading mode (sphere, plane, box).
bool is_analytic(const Shape& shape);

struct Object {
    Shape shape;
    int material = 0;                ///< index into Scene::materials
    std::optional<Shading> shading;  ///< overrides render.shading for meshes
    Affine world_from_object = Affine::Identity();
    /// Triangles in object space for mesh shapes (and for plane and box, which
    /// are exact as triangles); filled by the loader, empty for spheres.
    TriangleMesh mesh;
};

struct Image {
    int width = 256, height = 256;
};

struct Scene {
    std::string name;
    std::vector<std::string> validates;
    std::filesystem::path source;  ///< the file it was loaded from, if any
    Image image;
    Camera camera;
    Color ambient = Color::Zero();     ///< Ia
    Color background = Color::Zero();  ///< for pixels that hit nothing
    std::vector<Light> lights;
    std::vector<Material> materials;
    std::vector<Object> objects;
    std::optional<DepthCue> depth_cue;
    RenderSettings render;
    /// Non-fatal findings from loading (for example an MTL value clamped).
    std::vector<std::string> warnings;
};

const char* to_string(Shading s);
const char* to_string(Method m);
const char* to_string(ShadowMode m);
std::optional<Shading> shading_from_string(const std::string& s);
std::optional<Method> method_from_string(const std::string& s);
std::optional<ShadowMode> shadow_mode_from_string(const std::string& s);

}  // namespace shadecheck::scene
