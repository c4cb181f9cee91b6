// minimal-renderer: a small, complete ray tracer for shadecheck-scene/1 files,
// written from shadecheck's documentation alone (docs/scene-format.md for the
// file, docs/design.md "Conventions every part shares" and docs/renderer.md
// for the model). It includes no shadecheck header and links no shadecheck
// library: it is what a user would start from to check their own renderer
// with `shadecheck validate --renderer NAME=COMMAND` (docs/your-renderer.md).
//
//   minimal-renderer [--plant MISTAKE] SCENE OUT.exr
//
// writes OUT.exr with float channels R, G, B (linear, no tone mapping, no
// clamping) and objectId (object index + 1, 0 for the background).
//
// --plant MISTAKE renders with one classical mistake planted, for testing
// shadecheck's diagnosis. Each one is an `if (planted(...))` right beside the
// correct line, so the right and the wrong formula can be read side by side.
//
// Not supported: the `teapot` and `mesh` (OBJ) shapes (left out with a
// warning; fidelity.json says so), `render.shading: "auto"` (rendered as
// Phong, with a warning), shadow maps (`"shadows": "map"` is rendered with
// shadow rays, as the ray tracer of shadecheck does).
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using nlohmann::json;
constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

// --- Planted mistakes (protocol ids) ---------------------------------------------

enum class Plant {
    none,
    inverse_distance,
    no_attenuation_clamp,
    unnormalised_half_vector,
    swapped_highlights,
    ambient_with_kd,
    specular_object_colour,
    flipped_light_direction,
    shadow_past_light,
    gouraud_screen_space,
    specular_double,
    second_light_ignored,
};

struct PlantName {
    const char* id;
    Plant plant;
};
constexpr PlantName kPlants[] = {
    {"inverse-distance", Plant::inverse_distance},
    {"no-attenuation-clamp", Plant::no_attenuation_clamp},
    {"unnormalised-half-vector", Plant::unnormalised_half_vector},
    {"swapped-highlights", Plant::swapped_highlights},
    {"ambient-with-kd", Plant::ambient_with_kd},
    {"specular-object-colour", Plant::specular_object_colour},
    {"flipped-light-direction", Plant::flipped_light_direction},
    {"shadow-past-light", Plant::shadow_past_light},
    {"gouraud-screen-space", Plant::gouraud_screen_space},
    {"specular-double", Plant::specular_double},
    {"second-light-ignored", Plant::second_light_ignored},
};

Plant g_plant = Plant::none;
bool planted(Plant p) {
    return g_plant == p;
}

// --- Vectors and affine transforms -----------------------------------------------

struct Vec3 {
    double x = 0, y = 0, z = 0;

    friend Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
    friend Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
    friend Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
    friend Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
    /// Component by component: colours.
    friend Vec3 mul(Vec3 a, Vec3 b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
    friend double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
    friend Vec3 cross(Vec3 a, Vec3 b) {
        return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
    }
    friend double length(Vec3 a) { return std::sqrt(dot(a, a)); }
    friend bool is_zero(Vec3 a) { return a.x == 0 && a.y == 0 && a.z == 0; }
};
using Color = Vec3;  // linear RGB

/// a/|a|, or a itself when |a| = 0.
Vec3 normalized(Vec3 a) {
    const double len = length(a);
    return len > 0 ? (1.0 / len) * a : a;
}
/// A length that is positive and finite: a normal that can be lit.
bool usable_length(double len) {
    return len > 0 && len <= std::numeric_limits<double>::max();
}
/// a/|a| for a usable length, else the zero vector.
Vec3 unit_or_zero(Vec3 a) {
    const double len = length(a);
    return usable_length(len) ? Vec3{a.x / len, a.y / len, a.z / len} : Vec3{};
}

struct Mat3 {
    double m[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
};
Vec3 operator*(const Mat3& A, Vec3 v) {
    return {A.m[0][0] * v.x + A.m[0][1] * v.y + A.m[0][2] * v.z,
            A.m[1][0] * v.x + A.m[1][1] * v.y + A.m[1][2] * v.z,
            A.m[2][0] * v.x + A.m[2][1] * v.y + A.m[2][2] * v.z};
}
Mat3 operator*(const Mat3& A, const Mat3& B) {
    Mat3 C;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            C.m[i][j] = A.m[i][0] * B.m[0][j] + A.m[i][1] * B.m[1][j] + A.m[i][2] * B.m[2][j];
    return C;
}
Mat3 transpose(const Mat3& A) {
    Mat3 T;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) T.m[i][j] = A.m[j][i];
    return T;
}
double determinant(const Mat3& A) {
    const auto& m = A.m;
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
           m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}
Mat3 inverse(const Mat3& A) {  // the scene format forbids a zero scale: det ≠ 0
    const auto& m = A.m;
    const double inv_det = 1.0 / determinant(A);
    Mat3 I;
    I.m[0][0] = (m[1][1] * m[2][2] - m[1][2] * m[2][1]) * inv_det;
    I.m[0][1] = (m[0][2] * m[2][1] - m[0][1] * m[2][2]) * inv_det;
    I.m[0][2] = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) * inv_det;
    I.m[1][0] = (m[1][2] * m[2][0] - m[1][0] * m[2][2]) * inv_det;
    I.m[1][1] = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) * inv_det;
    I.m[1][2] = (m[0][2] * m[1][0] - m[0][0] * m[1][2]) * inv_det;
    I.m[2][0] = (m[1][0] * m[2][1] - m[1][1] * m[2][0]) * inv_det;
    I.m[2][1] = (m[0][1] * m[2][0] - m[0][0] * m[2][1]) * inv_det;
    I.m[2][2] = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) * inv_det;
    return I;
}

/// p ↦ A·p + t.
struct Affine {
    Mat3 A;
    Vec3 t;
    Vec3 point(Vec3 p) const { return A * p + t; }
};
Affine inverse(const Affine& f) {
    const Mat3 Ai = inverse(f.A);
    return {Ai, -(Ai * f.t)};
}

/// The object `transform`: scale, then rotations about X, then Y, then Z
/// (degrees, right-handed), then translation.
Affine world_from_object(Vec3 scale, Vec3 rotate_deg, Vec3 translate) {
    const auto rotation = [](int axis, double deg) {
        const double a = deg * kPi / 180.0, c = std::cos(a), s = std::sin(a);
        Mat3 R;
        const int i = (axis + 1) % 3, j = (axis + 2) % 3;  // the plane turned, i → j
        R.m[i][i] = c;
        R.m[i][j] = -s;
        R.m[j][i] = s;
        R.m[j][j] = c;
        return R;
    };
    Mat3 S;
    S.m[0][0] = scale.x;
    S.m[1][1] = scale.y;
    S.m[2][2] = scale.z;
    return {rotation(2, rotate_deg.z) * rotation(1, rotate_deg.y) * rotation(0, rotate_deg.x) * S,
            translate};
}

// --- The scene -------------------------------------------------------------------

enum class Attenuation { none, inverse_square, quadratic };
enum class Shading { flat, gouraud, phong };

struct Light {
    bool directional = false;
    Vec3 position;
    Vec3 direction;  // unit, the way the light travels
    Color intensity;
    bool shadows = true;
    Attenuation attenuation = Attenuation::none;
    double c1 = 0, c2 = 0, c3 = 0;
};

struct Material {
    double ka = 0, kd = 0, ks = 0, m = 1;
    Color Od{1, 1, 1}, Os{1, 1, 1};
    bool blinn = false;
};

/// A triangle mesh in world space (plane, box, tessellated sphere).
struct Mesh {
    int object = 0;
    int material = 0;
    std::vector<Vec3> positions, normals;  // normals: per vertex, or none
    std::vector<std::array<int, 3>> triangles;
    std::vector<Vec3> face_normals;  // unit, counter-clockwise; zero when degenerate
    Shading shading = Shading::phong;
};

/// A sphere in object space, seen through its transform.
struct Sphere {
    int object = 0;
    int material = 0;
    Affine world_from_object, object_from_world;
    Mat3 normal_from_object;  // inverse transpose of the linear part
    Vec3 center;
    double radius = 1;
};

struct Camera {
    bool orthographic = false;
    Vec3 position, forward, right, up;
    double half_w = 0, half_h = 0, near = 0;
};

struct DepthCue {
    double near = 0, far = 1, s_near = 1, s_far = 0;
    Color color;
};

struct Scene {
    int width = 256, height = 256;
    Camera camera;
    Color ambient, background;
    std::vector<Light> lights;
    std::vector<Material> materials;
    std::vector<Mesh> meshes;
    std::vector<Sphere> spheres;
    std::optional<DepthCue> depth_cue;
    double radius = 1;  // half the diagonal of the bounds of everything drawn
};

// --- Reading the scene (docs/scene-format.md; shadecheck's loader checks the rest) --

Vec3 vec3(const json& j, const std::string& where) {
    if (!j.is_array() || j.size() != 3)
        throw std::runtime_error(where + ": expected an array of 3 numbers");
    return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}
const json& need(const json& obj, const char* key, const std::string& where) {
    if (!obj.is_object() || !obj.contains(key))
        throw std::runtime_error(where + ": missing required key '" + key + "'");
    return obj.at(key);
}
double number_or(const json& obj, const char* key, double fallback) {
    return obj.contains(key) ? obj.at(key).get<double>() : fallback;
}
Vec3 vec3_or(const json& obj, const char* key, Vec3 fallback, const std::string& where) {
    return obj.contains(key) ? vec3(obj.at(key), where + "." + key) : fallback;
}
std::string string_or(const json& obj, const char* key, const std::string& fallback) {
    return obj.contains(key) ? obj.at(key).get<std::string>() : fallback;
}

Shading shading_from(const std::string& s, const std::string& where) {
    if (s == "flat") return Shading::flat;
    if (s == "gouraud") return Shading::gouraud;
    if (s == "phong") return Shading::phong;
    if (s == "auto") {
        std::fprintf(stderr, "minimal-renderer: %s: \"auto\" shading is rendered as Phong\n",
                     where.c_str());
        return Shading::phong;
    }
    throw std::runtime_error(where + ": expected flat, gouraud, phong or auto, got '" + s + "'");
}

/// One of the plane's edges is parallel to world X projected onto the plane,
/// or to world Z when the normal is parallel to X.
Vec3 plane_u_axis(Vec3 n) {
    const Vec3 x_in_plane = Vec3{1, 0, 0} - n.x * n;
    if (length(x_in_plane) > 1e-9) return normalized(x_in_plane);
    return normalized(Vec3{0, 0, 1} - n.z * n);
}

/// The square of side `size` centred at `point`: corners −u−v, +u−v, +u+v,
/// −u+v (v = n × u), triangles (0, 1, 2) and (0, 2, 3), no vertex normals.
void plane_mesh(Mesh& mesh, Vec3 point, Vec3 normal, double size) {
    const Vec3 n = normalized(normal);
    const Vec3 u = plane_u_axis(n), v = cross(n, u);
    const double h = size / 2;
    mesh.positions = {point - h * u - h * v, point + h * u - h * v, point + h * u + h * v,
                      point - h * u + h * v};
    mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
}

/// The 8 corners (corner c has its coordinate on axis a at max when bit a of c
/// is set) and 12 triangles, counter-clockwise seen from outside; no vertex normals.
void box_mesh(Mesh& mesh, Vec3 lo, Vec3 hi) {
    for (int c = 0; c < 8; ++c)
        mesh.positions.push_back({c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z});
    for (int a = 0; a < 3; ++a) {
        const int bit_a = 1 << a, bit_b = 1 << ((a + 1) % 3), bit_d = 1 << ((a + 2) % 3);
        for (const bool at_max : {false, true}) {
            const int base = at_max ? bit_a : 0;
            int quad[4] = {base, base | bit_b, base | bit_b | bit_d, base | bit_d};
            if (!at_max) std::swap(quad[1], quad[3]);  // the −a face winds the other way
            mesh.triangles.push_back({quad[0], quad[1], quad[2]});
            mesh.triangles.push_back({quad[0], quad[2], quad[3]});
        }
    }
}

/// The UV sphere: vertex 0 the +Y pole, then rings − 1 circles of `segments`
/// vertices (polar angle θ = πk/rings, azimuth φ = 2πj/segments, direction
/// (sin θ sin φ, cos θ, sin θ cos φ)), then the −Y pole; the unit direction is
/// the vertex normal. Triangles counter-clockwise seen from outside.
void uv_sphere_mesh(Mesh& mesh, Vec3 center, double radius, int segments, int rings) {
    const auto add = [&](Vec3 dir) {
        mesh.positions.push_back(center + radius * dir);
        mesh.normals.push_back(dir);
    };
    add({0, 1, 0});
    for (int k = 1; k < rings; ++k) {
        const double theta = kPi * k / rings;
        for (int j = 0; j < segments; ++j) {
            const double phi = 2 * kPi * j / segments;
            add({std::sin(theta) * std::sin(phi), std::cos(theta),
                 std::sin(theta) * std::cos(phi)});
        }
    }
    add({0, -1, 0});
    const int north = 0, south = int(mesh.positions.size()) - 1;
    const auto ring = [&](int k, int j) { return 1 + (k - 1) * segments + j % segments; };
    for (int j = 0; j < segments; ++j) {
        mesh.triangles.push_back({north, ring(1, j), ring(1, j + 1)});
        for (int k = 1; k + 1 < rings; ++k) {
            const int a = ring(k, j), b = ring(k, j + 1), c = ring(k + 1, j + 1),
                      d = ring(k + 1, j);
            mesh.triangles.push_back({a, d, c});
            mesh.triangles.push_back({a, c, b});
        }
        mesh.triangles.push_back({south, ring(rings - 1, j + 1), ring(rings - 1, j)});
    }
}

/// Object space to world space: positions through the transform, normals
/// through the inverse transpose (renormalised), and a mirroring transform
/// swaps each triangle's last two vertices so that the winding stays
/// counter-clockwise seen from outside.
void to_world(Mesh& mesh, const Affine& f) {
    const Mat3 normal_from_object = transpose(inverse(f.A));
    for (Vec3& p : mesh.positions) p = f.point(p);
    for (Vec3& n : mesh.normals) {
        const Vec3 t = normal_from_object * n;
        n = length(t) > 0 ? normalized(t) : n;
    }
    if (determinant(f.A) < 0)
        for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
    for (const auto& t : mesh.triangles)
        mesh.face_normals.push_back(
            unit_or_zero(cross(mesh.positions[t[1]] - mesh.positions[t[0]],
                               mesh.positions[t[2]] - mesh.positions[t[0]])));
}

Camera read_camera(const json& doc, int width, int height) {
    json cam = doc.contains("camera") ? doc.at("camera")
                                      : json{{"position", {0, 0, 5}}, {"look_at", {0, 0, 0}}};
    Camera c;
    c.orthographic = string_or(cam, "type", "perspective") == "orthographic";
    c.position = vec3(need(cam, "position", "camera"), "camera.position");
    const Vec3 look_at = vec3(need(cam, "look_at", "camera"), "camera.look_at");
    const Vec3 up = vec3_or(cam, "up", {0, 1, 0}, "camera");
    const Vec3 view = look_at - c.position;
    c.forward = normalized(view);
    c.right = normalized(cross(c.forward, up));
    c.up = cross(c.right, c.forward);
    c.half_h = c.orthographic ? 0.5 * number_or(cam, "height", 2)
                              : std::tan(0.5 * number_or(cam, "fov_y_deg", 40) * kPi / 180.0);
    c.half_w = double(width) / double(height) * c.half_h;
    c.near = 1e-4 * length(view);  // no surface nearer than this along the view axis
    return c;
}

Light read_light(const json& j, const std::string& where) {
    Light l;
    const std::string type = need(j, "type", where).get<std::string>();
    if (type != "point" && type != "directional")
        throw std::runtime_error(where + ".type: expected point or directional, got '" + type +
                                 "'");
    l.directional = type == "directional";
    if (l.directional)
        l.direction = normalized(vec3(need(j, "direction", where), where + ".direction"));
    else
        l.position = vec3(need(j, "position", where), where + ".position");
    l.intensity = vec3(need(j, "intensity", where), where + ".intensity");
    l.shadows = j.contains("shadows") ? j.at("shadows").get<bool>() : true;
    if (j.contains("attenuation")) {
        const json& a = j.at("attenuation");
        const std::string model = need(a, "model", where + ".attenuation").get<std::string>();
        if (model == "inverse_square")
            l.attenuation = Attenuation::inverse_square;
        else if (model == "quadratic")
            l.attenuation = Attenuation::quadratic;
        else if (model != "none")
            throw std::runtime_error(where + ".attenuation.model: unknown model '" + model + "'");
        l.c1 = number_or(a, "c1", 0);
        l.c2 = number_or(a, "c2", 0);
        l.c3 = number_or(a, "c3", 0);
    }
    return l;
}

Scene read_scene(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error(path + ": cannot open the scene file");
    const json doc = json::parse(in);
    if (string_or(doc, "format", "") != "shadecheck-scene/1")
        throw std::runtime_error(path + ": expected \"format\": \"shadecheck-scene/1\"");
    Scene s;
    if (doc.contains("image")) {
        s.width = need(doc.at("image"), "width", "image").get<int>();
        s.height = need(doc.at("image"), "height", "image").get<int>();
        if (s.width < 1 || s.height < 1 || s.width > 8192 || s.height > 8192)
            throw std::runtime_error("image: width and height must be in [1, 8192]");
    }
    s.camera = read_camera(doc, s.width, s.height);
    s.ambient = vec3_or(doc, "ambient", {}, "");
    s.background = vec3_or(doc, "background", {}, "");
    if (doc.contains("lights"))
        for (std::size_t i = 0; i < doc.at("lights").size(); ++i)
            s.lights.push_back(
                read_light(doc.at("lights")[i], "lights[" + std::to_string(i) + "]"));

    std::vector<std::string> material_names;
    if (doc.contains("materials"))
        for (const auto& [name, m] : doc.at("materials").items()) {
            Material mat;
            mat.ka = number_or(m, "ka", 0);
            mat.kd = number_or(m, "kd", 0);
            mat.ks = number_or(m, "ks", 0);
            mat.m = number_or(m, "m", 1);
            mat.Od = vec3_or(m, "diffuse_color", {1, 1, 1}, "materials." + name);
            mat.Os = vec3_or(m, "specular_color", {1, 1, 1}, "materials." + name);
            mat.blinn = string_or(m, "highlight", "phong") == "blinn";
            material_names.push_back(name);
            s.materials.push_back(mat);
        }

    Shading default_shading = Shading::phong;
    if (doc.contains("render"))
        default_shading =
            shading_from(string_or(doc.at("render"), "shading", "phong"), "render.shading");
    // (render.method is irrelevant here; render.shadows "map" is rendered with rays.)
    const bool scene_shadows =
        !doc.contains("render") || string_or(doc.at("render"), "shadows", "ray") != "none";
    if (!scene_shadows)
        for (Light& l : s.lights) l.shadows = false;

    const json objects = doc.contains("objects") ? doc.at("objects") : json::array();
    for (std::size_t i = 0; i < objects.size(); ++i) {
        const json& o = objects[i];
        const std::string where = "objects[" + std::to_string(i) + "]";
        const std::string shape = need(o, "shape", where).get<std::string>();
        const std::string material = need(o, "material", where).get<std::string>();
        const auto found = std::find(material_names.begin(), material_names.end(), material);
        if (found == material_names.end())
            throw std::runtime_error(where + ".material: no material named '" + material + "'");
        const int mat = int(found - material_names.begin());
        Affine f;
        if (o.contains("transform")) {
            const json& t = o.at("transform");
            Vec3 scale{1, 1, 1};
            if (t.contains("scale")) {
                if (t.at("scale").is_number()) {
                    const double k = t.at("scale").get<double>();
                    scale = {k, k, k};
                } else {
                    scale = vec3(t.at("scale"), where + ".transform.scale");
                }
            }
            f = world_from_object(scale, vec3_or(t, "rotate_deg", {}, where + ".transform"),
                                  vec3_or(t, "translate", {}, where + ".transform"));
        }
        if (shape == "sphere") {
            Sphere sp;
            sp.object = int(i);
            sp.material = mat;
            sp.world_from_object = f;
            sp.object_from_world = inverse(f);
            sp.normal_from_object = transpose(inverse(f.A));
            sp.center = vec3(need(o, "center", where), where + ".center");
            sp.radius = need(o, "radius", where).get<double>();
            s.spheres.push_back(sp);
            continue;
        }
        Mesh mesh;
        mesh.object = int(i);
        mesh.material = mat;
        mesh.shading = Shading::phong;  // planes and boxes: per pixel, exact normals
        if (shape == "plane") {
            plane_mesh(mesh, vec3(need(o, "point", where), where + ".point"),
                       vec3(need(o, "normal", where), where + ".normal"),
                       need(o, "size", where).get<double>());
        } else if (shape == "box") {
            box_mesh(mesh, vec3(need(o, "min", where), where + ".min"),
                     vec3(need(o, "max", where), where + ".max"));
        } else if (shape == "tessellated_sphere") {
            const int segments = o.contains("segments") ? o.at("segments").get<int>() : 16;
            const int rings = o.contains("rings") ? o.at("rings").get<int>() : 8;
            if (segments < 3 || rings < 2)
                throw std::runtime_error(where + ": expected segments >= 3 and rings >= 2");
            uv_sphere_mesh(mesh, vec3(need(o, "center", where), where + ".center"),
                           need(o, "radius", where).get<double>(), segments, rings);
            mesh.shading = o.contains("shading") ? shading_from(o.at("shading").get<std::string>(),
                                                                where + ".shading")
                                                 : default_shading;
        } else if (shape == "teapot" || shape == "mesh") {
            std::fprintf(stderr,
                         "minimal-renderer: %s: the shape '%s' is not supported; it is left out "
                         "(fidelity.json marks it unsupported)\n",
                         where.c_str(), shape.c_str());
            continue;
        } else {
            throw std::runtime_error(where + ".shape: unknown shape '" + shape + "'");
        }
        to_world(mesh, f);
        s.meshes.push_back(std::move(mesh));
    }

    if (doc.contains("depth_cue")) {
        const json& d = doc.at("depth_cue");
        DepthCue cue;
        cue.near = need(d, "near", "depth_cue").get<double>();
        cue.far = need(d, "far", "depth_cue").get<double>();
        cue.s_near = number_or(d, "s_near", 1);
        cue.s_far = number_or(d, "s_far", 0);
        cue.color = vec3_or(d, "color", {}, "depth_cue");
        s.depth_cue = cue;
    }

    // The scene's size, for the shadow rays' offset: half the diagonal of
    // the world-space bounds of every vertex and every sphere.
    Vec3 lo{kInf, kInf, kInf}, hi{-kInf, -kInf, -kInf};
    const auto extend = [&](Vec3 p) {
        lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
        hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    };
    for (const Mesh& m : s.meshes)
        for (Vec3 p : m.positions) extend(p);
    for (const Sphere& sp : s.spheres) {
        const Vec3 c = sp.world_from_object.point(sp.center);
        const auto& A = sp.world_from_object.A.m;
        const auto row = [&](int r) { return length(Vec3{A[r][0], A[r][1], A[r][2]}); };
        const Vec3 e = sp.radius * Vec3{row(0), row(1), row(2)};
        extend(c - e);
        extend(c + e);
    }
    s.radius = lo.x <= hi.x ? std::max(0.5 * length(hi - lo), 1e-300) : 1.0;
    return s;
}

// --- Rays ------------------------------------------------------------------------

struct Ray {
    Vec3 o, d;  // d unit for camera rays
};

/// The ray through pixel (i, j)'s centre: column i from the left, row j from
/// the top; x = (2(i+0.5)/W − 1)·half_w, y = (1 − 2(j+0.5)/H)·half_h on the
/// image plane at unit distance (perspective) or through the eye plane
/// (orthographic).
Ray camera_ray(const Scene& s, int i, int j) {
    const Camera& c = s.camera;
    const double sx = (2.0 * (i + 0.5) / s.width - 1.0) * c.half_w;
    const double sy = (1.0 - 2.0 * (j + 0.5) / s.height) * c.half_h;
    if (c.orthographic) return {c.position + sx * c.right + sy * c.up, c.forward};
    return {c.position, normalized(c.forward + sx * c.right + sy * c.up)};
}

/// Möller–Trumbore: t in (t_min, t_max), and the weights b1, b2 of vertices
/// 1 and 2 (vertex 0 has 1 − b1 − b2).
bool hit_triangle(const Ray& r, Vec3 p0, Vec3 p1, Vec3 p2, double t_min, double t_max, double& t,
                  double& b1, double& b2) {
    const Vec3 e1 = p1 - p0, e2 = p2 - p0;
    const Vec3 pv = cross(r.d, e2);
    const double det = dot(e1, pv);
    if (det == 0 || !std::isfinite(det)) return false;
    const double inv = 1.0 / det;
    const Vec3 tv = r.o - p0;
    b1 = dot(tv, pv) * inv;
    if (b1 < 0 || b1 > 1) return false;
    const Vec3 qv = cross(tv, e1);
    b2 = dot(r.d, qv) * inv;
    if (b2 < 0 || b1 + b2 > 1) return false;
    t = dot(e2, qv) * inv;
    return t > t_min && t < t_max;
}

/// The nearest t in (t_min, t_max) where a ray meets a (transformed) sphere:
/// solved in object space, t stays the world-space parameter.
std::optional<double> hit_sphere(const Ray& r, const Sphere& sp, double t_min, double t_max) {
    const Vec3 o = sp.object_from_world.point(r.o) - sp.center;
    const Vec3 d = sp.object_from_world.A * r.d;
    const double a = dot(d, d), half_b = dot(o, d), c = dot(o, o) - sp.radius * sp.radius;
    const double disc = half_b * half_b - a * c;
    if (disc < 0 || a == 0) return std::nullopt;
    const double sq = std::sqrt(disc);
    const double q = half_b > 0 ? -(half_b + sq) : -(half_b - sq);  // no cancellation
    double t0 = q / a, t1 = q != 0 ? c / q : t0;
    if (t0 > t1) std::swap(t0, t1);
    if (t0 > t_min && t0 < t_max) return t0;
    if (t1 > t_min && t1 < t_max) return t1;
    return std::nullopt;
}

struct Hit {
    double t = kInf;
    int mesh = -1, triangle = -1, sphere = -1;
    double b1 = 0, b2 = 0;
};

Hit closest_hit(const Scene& s, const Ray& r, double t_min) {
    Hit h;
    for (std::size_t m = 0; m < s.meshes.size(); ++m) {
        const Mesh& mesh = s.meshes[m];
        for (std::size_t k = 0; k < mesh.triangles.size(); ++k) {
            const auto& tri = mesh.triangles[k];
            double t, b1, b2;
            if (hit_triangle(r, mesh.positions[tri[0]], mesh.positions[tri[1]],
                             mesh.positions[tri[2]], t_min, h.t, t, b1, b2))
                h = {t, int(m), int(k), -1, b1, b2};
        }
    }
    for (std::size_t k = 0; k < s.spheres.size(); ++k)
        if (const auto t = hit_sphere(r, s.spheres[k], t_min, h.t)) h = {*t, -1, -1, int(k), 0, 0};
    return h;
}

/// Whether anything lies on the ray with t in (0, t_max), the triangle
/// (skip_mesh, skip_triangle) left out.
bool any_hit(const Scene& s, const Ray& r, double t_max, int skip_mesh, int skip_triangle) {
    for (std::size_t m = 0; m < s.meshes.size(); ++m) {
        const Mesh& mesh = s.meshes[m];
        for (std::size_t k = 0; k < mesh.triangles.size(); ++k) {
            if (int(m) == skip_mesh && int(k) == skip_triangle) continue;
            const auto& tri = mesh.triangles[k];
            double t, b1, b2;
            if (hit_triangle(r, mesh.positions[tri[0]], mesh.positions[tri[1]],
                             mesh.positions[tri[2]], 0.0, t_max, t, b1, b2))
                return true;
        }
    }
    for (const Sphere& sp : s.spheres)
        if (hit_sphere(r, sp, 0.0, t_max)) return true;
    return false;
}

// --- The illumination equation (docs/design.md, "Conventions") -------------------
//
//   I = Ia·ka·Od + Σ_lights S·f_att·Ip·[ kd·Od·max(N·L, 0) + ks·Os·spec ]

/// V: towards the eye (perspective) or −forward everywhere (orthographic).
Vec3 to_viewer(const Scene& s, Vec3 P) {
    return s.camera.orthographic ? -s.camera.forward : normalized(s.camera.position - P);
}

struct LightVector {
    Vec3 L;    // unit, from P towards the light
    double d;  // distance to the light; ∞ for directional lights
};

LightVector light_vector(const Light& light, Vec3 P) {
    if (light.directional) {
        if (planted(Plant::flipped_light_direction)) return {light.direction, kInf};
        return {-light.direction, kInf};
    }
    const Vec3 to_light = light.position - P;
    const double d = length(to_light);
    if (d > 0) return {(1.0 / d) * to_light, d};
    return {{0, 1, 0}, 0};  // a light on the surface: L = +Y, f_att decides
}

/// f_att: 1, 1/d² or min(1/(c1 + c2·d + c3·d²), 1); directional lights 1.
double attenuation(const Light& light, double d) {
    if (light.directional) return 1.0;
    switch (light.attenuation) {
        case Attenuation::none:
            return 1.0;
        case Attenuation::inverse_square:
            if (planted(Plant::inverse_distance)) return 1.0 / d;
            return 1.0 / (d * d);
        case Attenuation::quadratic: {
            const double f = 1.0 / (light.c1 + light.c2 * d + light.c3 * d * d);
            if (planted(Plant::no_attenuation_clamp)) return f;
            return std::min(f, 1.0);
        }
    }
    return 1.0;
}

Color ambient_term(const Scene& s, const Material& m) {
    if (planted(Plant::ambient_with_kd)) return m.kd * mul(s.ambient, m.Od);
    return m.ka * mul(s.ambient, m.Od);
}

/// The highlight's cosine: R·V with R = 2N(N·L) − L (Phong), or N·H with
/// H = (L + V)/|L + V| (Blinn; 0 where L = −V).
double highlight_cosine(const Material& m, Vec3 N, Vec3 L, Vec3 V, double n_dot_l) {
    bool blinn = m.blinn;
    if (planted(Plant::swapped_highlights)) blinn = !blinn;
    if (!blinn) return dot(2.0 * n_dot_l * N - L, V);
    const Vec3 H = L + V;
    const double len = length(H);
    if (planted(Plant::unnormalised_half_vector)) return dot(N, H);
    return len > 0 ? dot(N, H) / len : 0.0;
}

/// One light's unshadowed term f_att·Ip·[kd·Od·(N·L) + ks·Os·spec] at P with
/// the unit normal N (facing the viewer) and V; zero where N·L ≤ 0.
Color direct_term(const Light& light, const Material& m, Vec3 P, Vec3 N, Vec3 V) {
    const LightVector lv = light_vector(light, P);
    const double n_dot_l = dot(N, lv.L);
    if (n_dot_l <= 0) return {};
    double spec = 0;
    if (m.ks != 0) {
        const double c = highlight_cosine(m, N, lv.L, V, n_dot_l);
        spec = c > 0 ? std::pow(c, m.m) : 0.0;
    }
    Color Os = m.Os;
    if (planted(Plant::specular_object_colour)) Os = m.Od;
    Color specular = m.ks * spec * Os;
    if (planted(Plant::specular_double)) specular = 2.0 * specular;
    return attenuation(light, lv.d) * mul(light.intensity, m.kd * n_dot_l * m.Od + specular);
}

/// S for light l at P: a shadow ray from P moved along ±Ng (towards the light)
/// by 1e-9 × max(|P|∞, scene radius), to the light (point lights, stopping the
/// same offset short of it) or to infinity (directional lights). The triangle
/// P lies on is left out; spheres are not (the offset clears them).
double visibility(const Scene& s, std::size_t l, Vec3 P, Vec3 Ng, int mesh, int triangle) {
    const Light& light = s.lights[l];
    if (!light.shadows) return 1.0;
    const LightVector lv = light_vector(light, P);
    const double side = dot(Ng, lv.L) >= 0 ? 1.0 : -1.0;
    const double scale =
        std::max(std::max(std::abs(P.x), std::max(std::abs(P.y), std::abs(P.z))), s.radius);
    const double offset = 1e-9 * scale;
    const Vec3 origin = P + side * offset * Ng;
    if (light.directional) return any_hit(s, {origin, lv.L}, kInf, mesh, triangle) ? 0.0 : 1.0;
    const Vec3 to_light = light.position - origin;
    const double d = length(to_light);
    if (!(d > 0)) return 1.0;
    double t_max = d - offset;
    if (planted(Plant::shadow_past_light)) t_max = kInf;
    return any_hit(s, {origin, (1.0 / d) * to_light}, t_max, mesh, triangle) ? 0.0 : 1.0;
}

/// I = ambient + Σ_l S_l·direct_l, the lights in scene order; S is asked only
/// where the light's term is non-zero.
template <class Direct>
Color sum_lights(const Scene& s, Color ambient, const Direct& direct, Vec3 P, Vec3 Ng, int mesh,
                 int triangle) {
    Color I = ambient;
    for (std::size_t l = 0; l < s.lights.size(); ++l) {
        if (planted(Plant::second_light_ignored) && l == 1) continue;
        const Color term = direct(l);
        if (is_zero(term)) continue;
        I = I + visibility(s, l, P, Ng, mesh, triangle) * term;
    }
    return I;
}

/// The ambient term and each light's unshadowed term (1 + lights colours) at P
/// with normal N (already turned to the seen side); a normal that cannot be
/// lit (zero, not finite) leaves only the ambient term.
std::vector<Color> terms_at(const Scene& s, const Material& m, Vec3 P, Vec3 N) {
    std::vector<Color> out(1 + s.lights.size());
    out[0] = ambient_term(s, m);
    const bool lit = usable_length(length(N));
    const Vec3 n = unit_or_zero(N), V = to_viewer(s, P);
    for (std::size_t l = 0; l < s.lights.size(); ++l)
        out[1 + l] = lit ? direct_term(s.lights[l], m, P, n, V) : Color{};
    return out;
}

/// s·I + (1 − s)·I_dc with s = s_near before `near`, s_far beyond `far`,
/// linear in view depth between.
Color depth_cued(const Scene& s, Color I, double depth) {
    if (!s.depth_cue) return I;
    const DepthCue& c = *s.depth_cue;
    double f = depth <= c.near ? c.s_near : depth >= c.far ? c.s_far : 0;
    if (depth > c.near && depth < c.far)
        f = c.s_near + (depth - c.near) / (c.far - c.near) * (c.s_far - c.s_near);
    return f * I + (1.0 - f) * c.color;
}

/// The raster position of a world point (for the screen-space plant only).
std::array<double, 2> raster_position(const Scene& s, Vec3 p) {
    const Camera& c = s.camera;
    const Vec3 q = p - c.position;
    const double x = dot(q, c.right), y = dot(q, c.up), z = dot(q, c.forward);
    const double sx = c.orthographic ? x : x / z, sy = c.orthographic ? y : y / z;
    return {0.5 * s.width * (sx / c.half_w + 1.0), 0.5 * s.height * (1.0 - sy / c.half_h)};
}

Color shade_sphere(const Scene& s, const Sphere& sp, const Ray& r, double t, double& depth) {
    const Vec3 P = r.o + t * r.d;
    const Vec3 V = to_viewer(s, P);
    const Vec3 n_object = sp.object_from_world.point(P) - sp.center;
    Vec3 N = normalized(sp.normal_from_object * n_object);
    if (dot(N, V) < 0) N = -N;  // two-sided lighting: N faces the viewer
    const Material& m = s.materials[std::size_t(sp.material)];
    const Color I = sum_lights(
        s, ambient_term(s, m), [&](std::size_t l) { return direct_term(s.lights[l], m, P, N, V); },
        P, N, -1, -1);
    depth = dot(P - s.camera.position, s.camera.forward);
    return depth_cued(s, I, depth);
}

Color shade_triangle(const Scene& s, const Hit& h, int i, int j, double& depth) {
    const Mesh& mesh = s.meshes[std::size_t(h.mesh)];
    const auto& tri = mesh.triangles[std::size_t(h.triangle)];
    const Material& m = s.materials[std::size_t(mesh.material)];
    const Vec3 &p0 = mesh.positions[tri[0]], &p1 = mesh.positions[tri[1]],
               &p2 = mesh.positions[tri[2]];
    const double b0 = 1.0 - h.b1 - h.b2;
    const Vec3 P = b0 * p0 + h.b1 * p1 + h.b2 * p2;
    const Vec3 V = to_viewer(s, P);
    const Vec3 Ng_front = mesh.face_normals[std::size_t(h.triangle)];
    // Two-sided lighting on a mesh: the side of the triangle the eye sees
    // decides, and all of that triangle's normals are turned to it.
    const double side = dot(Ng_front, V) < 0 ? -1.0 : 1.0;
    const Vec3 Ng = side * Ng_front;
    Color I;
    if (mesh.shading == Shading::flat) {
        // Once per face: at the centroid, with the face normal turned to the
        // side seen from the centroid; the shadow term per pixel.
        const Vec3 c = (1.0 / 3.0) * (p0 + p1 + p2);
        const double c_side = dot(Ng_front, to_viewer(s, c)) < 0 ? -1.0 : 1.0;
        const std::vector<Color> f = terms_at(s, m, c, c_side * Ng_front);
        I = sum_lights(
            s, f[0], [&](std::size_t l) { return f[1 + l]; }, P, Ng, h.mesh, h.triangle);
    } else if (mesh.shading == Shading::gouraud && !mesh.normals.empty()) {
        // At each vertex with its normal (negated when the back is seen), the
        // ambient and each light's term interpolated apart with the hit's
        // weights (perspective-correct), the shadow term per pixel.
        std::vector<Color> v[3];
        for (int k = 0; k < 3; ++k)
            v[k] = terms_at(s, m, mesh.positions[tri[k]], side * mesh.normals[tri[k]]);
        double w0 = b0, w1 = h.b1, w2 = h.b2;
        if (planted(Plant::gouraud_screen_space)) {
            // Weights of the pixel centre in the projected triangle.
            const auto a = raster_position(s, p0), b = raster_position(s, p1),
                       c = raster_position(s, p2);
            const double x = i + 0.5 - a[0], y = j + 0.5 - a[1];
            const double bx = b[0] - a[0], by = b[1] - a[1], cx = c[0] - a[0], cy = c[1] - a[1];
            const double det = bx * cy - by * cx;
            w1 = (x * cy - y * cx) / det;
            w2 = (bx * y - by * x) / det;
            w0 = 1.0 - w1 - w2;
        }
        const auto lerp = [&](std::size_t k) { return w0 * v[0][k] + w1 * v[1][k] + w2 * v[2][k]; };
        I = sum_lights(
            s, lerp(0), [&](std::size_t l) { return lerp(1 + l); }, P, Ng, h.mesh, h.triangle);
    } else {
        // Phong (and planes, boxes): per pixel, the interpolated vertex normal
        // renormalised and turned to the seen side, or the face normal.
        Vec3 N = Ng;
        if (!mesh.normals.empty()) {
            const Vec3 n = unit_or_zero(b0 * mesh.normals[tri[0]] + h.b1 * mesh.normals[tri[1]] +
                                        h.b2 * mesh.normals[tri[2]]);
            if (!is_zero(n)) N = side * n;
        }
        const bool lit = usable_length(length(N));
        I = sum_lights(
            s, ambient_term(s, m),
            [&](std::size_t l) { return lit ? direct_term(s.lights[l], m, P, N, V) : Color{}; }, P,
            Ng, h.mesh, h.triangle);
    }
    depth = dot(P - s.camera.position, s.camera.forward);
    return depth_cued(s, I, depth);
}

// --- Output ------------------------------------------------------------------------

void write_exr(const std::string& path, int width, int height, const std::vector<float>& rgb,
               const std::vector<float>& ids) {
    Imf::Header header(width, height);
    for (const char* name : {"R", "G", "B", "objectId"})
        header.channels().insert(name, Imf::Channel(Imf::FLOAT));
    Imf::FrameBuffer fb;
    const std::size_t px = sizeof(float) * 3, row = px * std::size_t(width);
    char* base = reinterpret_cast<char*>(const_cast<float*>(rgb.data()));
    fb.insert("R", Imf::Slice(Imf::FLOAT, base, px, row));
    fb.insert("G", Imf::Slice(Imf::FLOAT, base + sizeof(float), px, row));
    fb.insert("B", Imf::Slice(Imf::FLOAT, base + 2 * sizeof(float), px, row));
    fb.insert("objectId",
              Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(const_cast<float*>(ids.data())),
                         sizeof(float), sizeof(float) * std::size_t(width)));
    // Written under a temporary name, then renamed: no half-written OUT.exr.
    const std::string tmp = path + ".tmp.exr";
    try {
        Imf::OutputFile file(tmp.c_str(), header);
        file.setFrameBuffer(fb);
        file.writePixels(height);
    } catch (const std::exception& e) {
        std::remove(tmp.c_str());
        throw std::runtime_error(path + ": cannot write the image: " + e.what());
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        const std::string why = std::strerror(errno);
        std::remove(tmp.c_str());
        throw std::runtime_error(path + ": cannot write the image: " + why);
    }
}

int usage(const char* why) {
    std::fprintf(stderr,
                 "minimal-renderer: %s\nusage: minimal-renderer [--plant MISTAKE] SCENE OUT.exr\n"
                 "MISTAKE is one of:",
                 why);
    for (const PlantName& p : kPlants) std::fprintf(stderr, " %s", p.id);
    std::fprintf(stderr, "\n");
    return 1;
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<std::string> files;
    for (int a = 1; a < argc; ++a) {
        const std::string arg = argv[a];
        if (arg == "--plant") {
            if (a + 1 >= argc) return usage("--plant needs a MISTAKE");
            const std::string id = argv[++a];
            g_plant = Plant::none;
            for (const PlantName& p : kPlants)
                if (id == p.id) g_plant = p.plant;
            if (g_plant == Plant::none) return usage(("unknown --plant '" + id + "'").c_str());
        } else if (arg.size() > 1 && arg[0] == '-') {
            return usage(("unknown option '" + arg + "'").c_str());
        } else {
            files.push_back(arg);
        }
    }
    if (files.size() != 2) return usage("expected a SCENE and an OUT.exr");
    try {
        const Scene s = read_scene(files[0]);
        std::vector<float> rgb(std::size_t(s.width) * std::size_t(s.height) * 3);
        std::vector<float> ids(std::size_t(s.width) * std::size_t(s.height));
        for (int j = 0; j < s.height; ++j)
            for (int i = 0; i < s.width; ++i) {
                const Ray r = camera_ray(s, i, j);
                // Only surfaces at view depth beyond `near` are seen.
                const Hit h = closest_hit(s, r, s.camera.near / dot(r.d, s.camera.forward));
                Color c = s.background;
                float id = 0;
                double depth = 0;
                if (h.sphere >= 0) {
                    const Sphere& sp = s.spheres[std::size_t(h.sphere)];
                    c = shade_sphere(s, sp, r, h.t, depth);
                    id = float(sp.object + 1);
                } else if (h.mesh >= 0) {
                    c = shade_triangle(s, h, i, j, depth);
                    id = float(s.meshes[std::size_t(h.mesh)].object + 1);
                }
                const std::size_t p = std::size_t(j) * std::size_t(s.width) + std::size_t(i);
                rgb[3 * p] = float(c.x);
                rgb[3 * p + 1] = float(c.y);
                rgb[3 * p + 2] = float(c.z);
                ids[p] = id;
            }
        write_exr(files[1], s.width, s.height, rgb, ids);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "minimal-renderer: %s\n", e.what());
        return 1;
    }
    return 0;
}
