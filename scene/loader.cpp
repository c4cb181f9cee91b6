#include "scene/loader.h"

#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include "scene/error.h"
#include "scene/json_reader.h"
#include "scene/obj_import.h"
#include "scene/teapot.h"
#include "scene/tessellate.h"
#include "scene/transform.h"
#include "util/escape.h"
#include "util/read_file.h"

namespace shadecheck::scene {

namespace {

namespace fs = std::filesystem;
using Keys = std::vector<std::string>;
using MaterialIndex = std::map<std::string, int>;

const char* const format_tag = "shadecheck-scene/1";

const Keys top_level_keys = {"format",  "name",      "description", "validates", "image",
                             "camera",  "ambient",   "background",  "lights",    "materials",
                             "objects", "depth_cue", "render"};

// clang-format off
const Keys feature_tags = {
    "ambient", "diffuse", "specular.phong", "specular.blinn", "attenuation.none",
    "attenuation.inverse_square", "attenuation.quadratic", "light.directional",
    "lights.multiple", "shadows", "depth_cue", "shading.flat", "shading.gouraud",
    "shading.phong", "camera.orthographic", "mesh", "transform"};
// clang-format on

/// A type selected by one key ("shape": "plane") and the keys that type adds.
struct Variant {
    std::string name;
    Keys keys;
};
using Variants = std::vector<Variant>;

const Variants camera_variants = {{"perspective", {"fov_y_deg"}}, {"orthographic", {"height"}}};
const Variants light_variants = {{"point", {"position", "attenuation"}},
                                 {"directional", {"direction"}}};
const Variants attenuation_variants = {
    {"none", {}}, {"inverse_square", {}}, {"quadratic", {"c1", "c2", "c3"}}};
const Variants shape_variants = {{"sphere", {"center", "radius"}},
                                 {"plane", {"point", "normal", "size"}},
                                 {"box", {"min", "max"}},
                                 {"tessellated_sphere", {"center", "radius", "segments", "rings"}},
                                 {"teapot", {"subdivisions"}},
                                 {"mesh", {"file"}}};

/// A count for a message: exact while it is an integer that prints short, %g past that.
std::string count_text(double v) {
    if (v >= 0 && v < 1e15 && v == std::floor(v)) return fmt::format("{:.0f}", v);
    return fmt::format("{:g}", v);
}

std::string raise_with(const char* flag) {
    return fmt::format("raise it with {}", flag);
}

/// A limit reached at `node`: the message of node.fail, as an Error of kind limit.
[[noreturn]] void fail_limit(const JsonNode& node, const std::string& detail) {
    try {
        node.fail(detail);
    } catch (const ParseError& e) {
        throw ParseError(e.where(), e.detail(), ErrorKind::limit);
    }
}

Keys variant_names(const Variants& variants) {
    Keys names;
    for (const Variant& v : variants) names.push_back(v.name);
    return names;
}

/// Reads the selector (e.g. "shape") and checks the object's keys against
/// `common` plus that variant's keys; a key of another variant is named as such.
std::string read_variant(const JsonNode& node, const std::string& selector,
                         const std::optional<std::string>& fallback, const Keys& common,
                         const Variants& variants) {
    node.expect_object();
    const std::string chosen = !node.has(selector) && fallback
                                   ? *fallback
                                   : node.at(selector).one_of(variant_names(variants));
    Keys allowed = common;
    for (const Variant& v : variants)
        if (v.name == chosen) allowed.insert(allowed.end(), v.keys.begin(), v.keys.end());
    node.expect_keys(allowed, [&](const std::string& key) -> std::optional<std::string> {
        std::string owners;
        for (const Variant& v : variants)
            if (std::find(v.keys.begin(), v.keys.end(), key) != v.keys.end())
                owners += (owners.empty() ? "\"" : ", \"") + v.name + "\"";
        if (owners.empty()) return std::nullopt;
        return fmt::format("key '{}' does not apply to {} \"{}\" (only to {})", key, selector,
                           chosen, owners);
    });
    return chosen;
}

template <class T, class Read>
void read_optional(const JsonNode& node, const std::string& key, T& out, Read read) {
    if (auto child = node.find(key)) out = read(*child);
}

Vec3 unit_vector(const JsonNode& node) {
    const Vec3 v = node.nonzero_vec3();
    return v / v.stableNorm();
}

Color rgb(const JsonNode& node, const Bound& bound) {
    return node.vec3(bound).array();
}

// ---- header, image, camera ----------------------------------------------------

void read_format(const JsonNode& node) {
    if (node.string() != format_tag)
        node.fail(fmt::format("expected \"{}\", got {}", format_tag, node.found()));
}

std::string read_name(const JsonNode& node) {
    const std::string name = node.string();
    const bool ok =
        !name.empty() && name.size() <= 64 && std::all_of(name.begin(), name.end(), [](char c) {
            return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-';
        });
    if (!ok) node.fail("expected 1 to 64 characters from [A-Za-z0-9_.-], got " + node.found());
    return name;
}

std::vector<std::string> read_validates(const JsonNode& node) {
    std::vector<std::string> tags;
    for (const JsonNode& e : node.elements()) {
        const std::string tag = e.string();
        if (std::find(feature_tags.begin(), feature_tags.end(), tag) == feature_tags.end())
            e.fail(
                fmt::format("expected a feature tag of docs/scene-format.md, got {}; did you mean "
                            "\"{}\"?",
                            e.found(), nearest(tag, feature_tags)));
        if (std::find(tags.begin(), tags.end(), tag) != tags.end())
            e.fail(fmt::format("expected each tag once, got {} again", e.found()));
        tags.push_back(tag);
    }
    return tags;
}

Image read_image(const JsonNode& node, const Limits& limits) {
    node.expect_keys({"width", "height"});
    return Image{node.at("width").integer(1, limits.max_image_side),
                 node.at("height").integer(1, limits.max_image_side)};
}

void check_camera_frame(const JsonNode& node, const Camera& c) {
    const Vec3 view = c.look_at - c.position;
    if (!(view.stableNorm() > 0))
        node.at("look_at").fail(fmt::format("expected a point different from position {}, got {}",
                                            node.at("position").found(),
                                            node.at("look_at").found()));
    if (view.normalized().cross(c.up.normalized()).norm() > 1e-9) return;
    const std::string detail = fmt::format(
        "expected an up vector not parallel to the view direction look_at - position = "
        "[{}, {}, {}], got ",
        view.x(), view.y(), view.z());
    if (auto up = node.find("up")) up->fail(detail + up->found());
    node.fail(detail + "the default [0, 1, 0]; give camera.up");
}

Camera read_camera(const JsonNode& node) {
    const std::string type = read_variant(node, "type", "perspective",
                                          {"type", "position", "look_at", "up"}, camera_variants);
    Camera c;
    c.type = type == "perspective" ? CameraType::perspective : CameraType::orthographic;
    c.position = node.at("position").vec3();
    c.look_at = node.at("look_at").vec3();
    read_optional(node, "up", c.up, [](const JsonNode& n) { return n.nonzero_vec3(); });
    read_optional(node, "fov_y_deg", c.fov_y_deg, [](const JsonNode& n) {
        return n.number(Bound{0, 180, true, true});
    });
    read_optional(node, "height", c.height, [](const JsonNode& n) { return n.number(positive); });
    check_camera_frame(node, c);
    return c;
}

// ---- lights and materials -------------------------------------------------------

Attenuation read_attenuation(const JsonNode& node) {
    const std::string model =
        read_variant(node, "model", std::nullopt, {"model"}, attenuation_variants);
    Attenuation a;
    if (model == "none") return a;
    if (model == "inverse_square") {
        a.model = AttenuationModel::inverse_square;
        return a;
    }
    a.model = AttenuationModel::quadratic;
    const auto coefficient = [](const JsonNode& n) { return n.number(non_negative); };
    read_optional(node, "c1", a.c1, coefficient);
    read_optional(node, "c2", a.c2, coefficient);
    read_optional(node, "c3", a.c3, coefficient);
    if (a.c1 == 0 && a.c2 == 0 && a.c3 == 0)
        node.fail("expected c1, c2, c3 not all zero (missing ones are 0), got 0, 0, 0");
    return a;
}

Light read_light(const JsonNode& node) {
    const std::string type =
        read_variant(node, "type", std::nullopt, {"type", "intensity", "shadows"}, light_variants);
    Light l;
    if (type == "point") {
        l.type = LightType::point;
        l.position = node.at("position").vec3();
        read_optional(node, "attenuation", l.attenuation, read_attenuation);
    } else {
        l.type = LightType::directional;
        l.direction = unit_vector(node.at("direction"));
    }
    l.intensity = rgb(node.at("intensity"), non_negative);
    read_optional(node, "shadows", l.shadows, [](const JsonNode& n) { return n.boolean(); });
    return l;
}

Material read_material(const std::string& name, const JsonNode& node) {
    node.expect_keys({"ka", "kd", "ks", "m", "diffuse_color", "specular_color", "highlight"});
    Material mat;
    mat.name = name;
    const auto coefficient = [](const JsonNode& n) { return n.number(unit_interval); };
    const auto colour = [](const JsonNode& n) { return rgb(n, unit_interval); };
    read_optional(node, "ka", mat.ka, coefficient);
    read_optional(node, "kd", mat.kd, coefficient);
    read_optional(node, "ks", mat.ks, coefficient);
    read_optional(node, "m", mat.m, [](const JsonNode& n) { return n.number(positive); });
    read_optional(node, "diffuse_color", mat.Od, colour);
    read_optional(node, "specular_color", mat.Os, colour);
    read_optional(node, "highlight", mat.highlight, [](const JsonNode& n) {
        return n.one_of({"phong", "blinn"}) == "phong" ? Highlight::phong : Highlight::blinn;
    });
    return mat;
}

// ---- objects ------------------------------------------------------------------------

Vec3 read_scale(const JsonNode& node) {
    if (!node.is_number() && !node.is_array())
        node.fail("expected a number or an array of 3 numbers, got " + node.type_name());
    const Vec3 s = node.is_number() ? Vec3::Constant(node.number()) : node.vec3();
    if ((s.array() == 0).any())
        node.fail("expected a non-zero scale in every component, got " + node.found());
    return s;
}

Affine read_transform(const JsonNode& node) {
    node.expect_keys({"scale", "rotate_deg", "translate"});
    Vec3 scale = Vec3::Ones(), rotate_deg = Vec3::Zero(), translate = Vec3::Zero();
    read_optional(node, "scale", scale, read_scale);
    read_optional(node, "rotate_deg", rotate_deg, [](const JsonNode& n) { return n.vec3(); });
    read_optional(node, "translate", translate, [](const JsonNode& n) { return n.vec3(); });
    return make_world_from_object(scale, rotate_deg, translate);
}

int read_material_ref(const JsonNode& node, const MaterialIndex& materials) {
    const std::string name = node.string();
    if (const auto it = materials.find(name); it != materials.end()) return it->second;
    Keys names;
    for (const auto& entry : materials) names.push_back(entry.first);
    node.fail(fmt::format("expected a key of materials, got {}; {}", node.found(),
                          names.empty()
                              ? std::string("no materials are defined")
                              : fmt::format("did you mean \"{}\"?", nearest(name, names))));
}

Box read_box(const JsonNode& node) {
    const Box box{node.at("min").vec3(), node.at("max").vec3()};
    if (!(box.min.array() < box.max.array()).all())
        node.at("max").fail(fmt::format("expected max > min in every component (min is {}), got {}",
                                        node.at("min").found(), node.at("max").found()));
    return box;
}

MeshFile read_mesh_file(const JsonNode& node, const fs::path& base_dir, const Limits& limits) {
    const std::string name = node.string();
    if (name.empty()) node.fail("expected the path of an OBJ file, got an empty string");
    const fs::path file = (base_dir / name).lexically_normal();
    try {
        check_regular_file(file, "OBJ file", limits.max_file_bytes,
                           raise_with(max_file_bytes_flag));
    } catch (const Error& e) {
        const std::string detail =
            fmt::format("expected a readable OBJ file, got {} ({})", node.found(), e.what());
        if (e.kind() == ErrorKind::limit) fail_limit(node, detail);
        node.fail(detail);
    }
    return MeshFile{file};
}

Shape read_shape(const JsonNode& node, const std::string& shape, const fs::path& base_dir,
                 const Limits& limits) {
    if (shape == "sphere")
        return Sphere{node.at("center").vec3(), node.at("radius").number(positive)};
    if (shape == "plane")
        return Plane{node.at("point").vec3(), unit_vector(node.at("normal")),
                     node.at("size").number(positive)};
    if (shape == "box") return read_box(node);
    if (shape == "tessellated_sphere") {
        TessellatedSphere t{node.at("center").vec3(), node.at("radius").number(positive)};
        read_optional(node, "segments", t.segments,
                      [](const JsonNode& n) { return n.integer(3, INT_MAX); });
        read_optional(node, "rings", t.rings,
                      [](const JsonNode& n) { return n.integer(2, INT_MAX); });
        return t;
    }
    if (shape == "teapot") {
        Teapot t;
        read_optional(node, "subdivisions", t.subdivisions,
                      [](const JsonNode& n) { return n.integer(1, INT_MAX); });
        return t;
    }
    return read_mesh_file(node.at("file"), base_dir, limits);
}

Object read_object(const JsonNode& node, const MaterialIndex& materials, const fs::path& base_dir,
                   const Limits& limits) {
    const std::string shape = read_variant(
        node, "shape", std::nullopt, {"shape", "material", "shading", "transform"}, shape_variants);
    Object o;
    o.material = read_material_ref(node.at("material"), materials);
    read_optional(node, "shading", o.shading, [](const JsonNode& n) {
        return shading_from_string(n.one_of({"flat", "gouraud", "phong"}));
    });
    read_optional(node, "transform", o.world_from_object, read_transform);
    o.shape = read_shape(node, shape, base_dir, limits);
    return o;
}

// ---- depth cue, render ---------------------------------------------------------------

DepthCue read_depth_cue(const JsonNode& node) {
    node.expect_keys({"near", "far", "s_near", "s_far", "color"});
    DepthCue d;
    d.near = node.at("near").number();
    const JsonNode far = node.at("far");
    d.far = far.number();
    if (!(d.near < d.far))
        far.fail(fmt::format("expected a number > near ({}), got {}", d.near, far.found()));
    const auto s = [](const JsonNode& n) { return n.number(unit_interval); };
    read_optional(node, "s_near", d.s_near, s);
    read_optional(node, "s_far", d.s_far, s);
    read_optional(node, "color", d.color, [](const JsonNode& n) { return rgb(n, non_negative); });
    return d;
}

RenderSettings read_render(const JsonNode& node) {
    node.expect_keys({"method", "shading", "shadows"});
    RenderSettings r;
    read_optional(node, "method", r.method, [](const JsonNode& n) {
        return *method_from_string(n.one_of({"raster", "raytrace"}));
    });
    read_optional(node, "shading", r.shading, [](const JsonNode& n) {
        return *shading_from_string(n.one_of({"flat", "gouraud", "phong", "auto"}));
    });
    read_optional(node, "shadows", r.shadows, [](const JsonNode& n) {
        return *shadow_mode_from_string(n.one_of({"ray", "map", "none"}));
    });
    return r;
}

// ---- limits and meshes -------------------------------------------------------------

/// Triangles a shape will have, known before building it (0 for spheres and
/// OBJ files, which are counted once read). Double, so huge requests cannot wrap.
double planned_triangles(const Shape& shape) {
    if (std::holds_alternative<Plane>(shape)) return 2;
    if (std::holds_alternative<Box>(shape)) return 12;
    if (const auto* t = std::get_if<TessellatedSphere>(&shape))  // one triangle per pole segment
        return 2.0 * t->segments * (t->rings - 1);
    if (const auto* t = std::get_if<Teapot>(&shape))
        return t->subdivisions <= 1'000'000
                   ? static_cast<double>(teapot_triangle_count(t->subdivisions))
                   : 64.0 * t->subdivisions * t->subdivisions - 8.0 * t->subdivisions;
    return 0;
}

void check_planned_triangles(const Scene& scene, const std::vector<JsonNode>& nodes,
                             const Limits& limits) {
    double total = 0;
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const Shape& shape = scene.objects[i].shape;
        const double count = planned_triangles(shape);
        total += count;
        if (total <= static_cast<double>(limits.max_triangles)) continue;
        const JsonNode& node = nodes[i];
        const std::string detail = fmt::format(
            "expected at most {} triangles in the scene (the triangle limit; {}), got {} once "
            "this {} adds {}",
            limits.max_triangles, raise_with(max_triangles_flag), count_text(total),
            shape_name(shape), count_text(count));
        if (auto sub = node.find("subdivisions")) fail_limit(*sub, detail);
        fail_limit(node, detail);
    }
}

void check_memory(const JsonNode& node, const MemoryEstimate& e, const Limits& limits,
                  const std::string& what) {
    if (e.bytes() <= static_cast<double>(limits.max_memory_bytes)) return;
    fail_limit(node, fmt::format("expected a scene that renders within the memory limit of {} "
                                 "bytes ({}), got an estimated {:.3g} bytes {}: {} triangles, "
                                 "{} pixels, {} shadow maps",
                                 limits.max_memory_bytes, raise_with(max_memory_flag), e.bytes(),
                                 what, count_text(e.triangles), count_text(e.pixels),
                                 count_text(e.shadow_maps)));
}

double shadow_map_count(const Scene& scene, ShadowMode shadows) {
    if (shadows != ShadowMode::map) return 0;
    return static_cast<double>(std::count_if(scene.lights.begin(), scene.lights.end(),
                                             [](const Light& l) { return l.shadows; }));
}

MemoryEstimate planned_memory(const Scene& scene, double triangles) {
    MemoryEstimate e;
    e.triangles = triangles;
    e.pixels = double(scene.image.width) * double(scene.image.height);
    e.shadow_maps = shadow_map_count(scene, scene.render.shadows);
    return e;
}

void import_obj(Scene& scene, std::size_t index, const JsonNode& node, const Limits& limits,
                std::size_t& triangles) {
    const JsonNode file_node = node.at("file");
    Object& object = scene.objects[index];
    ObjOptions options;
    options.max_file_bytes = limits.max_file_bytes;
    options.how_to_raise = raise_with(max_file_bytes_flag);
    // Refused before the mesh is built: the triangle limit and the memory estimate.
    options.before_build = [&](const ObjCounts& counts) {
        const double total = double(triangles) + double(counts.triangles);
        if (total > static_cast<double>(limits.max_triangles))
            fail_limit(file_node,
                       fmt::format("expected at most {} triangles in the scene (the triangle "
                                   "limit; {}), got {} once this mesh adds {}",
                                   limits.max_triangles, raise_with(max_triangles_flag),
                                   count_text(total), count_text(double(counts.triangles))));
        MemoryEstimate e = planned_memory(scene, total);
        e.extra = counts.transient_bytes();
        check_memory(file_node, e, limits, "once this mesh is imported");
    };
    ObjImport obj;
    try {
        obj = load_obj(std::get<MeshFile>(object.shape).file, options);
    } catch (const Error& e) {
        if (e.kind() == ErrorKind::limit) throw;
        file_node.fail(fmt::format("expected a readable OBJ file, got an error: {}", e.what()));
    }
    triangles += obj.mesh.triangle_count();
    const int first = static_cast<int>(scene.materials.size());
    for (Material m : obj.materials) {
        m.name = fmt::format("objects[{}]/{}", index, m.name);
        scene.materials.push_back(std::move(m));
    }
    const int count = static_cast<int>(obj.materials.size());
    for (int& id : obj.mesh.material_ids) id = id >= 0 && id < count ? first + id : object.material;
    for (const std::string& w : obj.warnings)
        scene.warnings.push_back(fmt::format("{}: {}", file_node.path(), w));
    object.mesh = std::move(obj.mesh);
}

void build_meshes(Scene& scene, const std::vector<JsonNode>& nodes, const Limits& limits) {
    std::size_t triangles = 0;
    for (const Object& o : scene.objects)
        triangles += static_cast<std::size_t>(planned_triangles(o.shape));
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        Object& o = scene.objects[i];
        if (const auto* p = std::get_if<Plane>(&o.shape))
            o.mesh = plane_mesh(*p);
        else if (const auto* b = std::get_if<Box>(&o.shape))
            o.mesh = box_mesh(*b);
        else if (const auto* t = std::get_if<TessellatedSphere>(&o.shape))
            o.mesh = uv_sphere_mesh(*t);
        else if (const auto* tp = std::get_if<Teapot>(&o.shape))
            o.mesh = teapot_mesh(tp->subdivisions);
        else if (std::holds_alternative<MeshFile>(o.shape))
            import_obj(scene, i, nodes[i], limits, triangles);
    }
}

// ---- the whole file --------------------------------------------------------------------

void read_sections(const JsonNode& root, Scene& s, const Limits& limits) {
    read_optional(root, "validates", s.validates, read_validates);
    if (auto d = root.find("description")) d->string();
    read_optional(root, "image", s.image, [&](const JsonNode& n) { return read_image(n, limits); });
    read_optional(root, "camera", s.camera, read_camera);
    read_optional(root, "ambient", s.ambient,
                  [](const JsonNode& n) { return rgb(n, non_negative); });
    read_optional(root, "background", s.background,
                  [](const JsonNode& n) { return rgb(n, non_negative); });
    if (auto lights = root.find("lights"))
        for (const JsonNode& l : lights->elements()) s.lights.push_back(read_light(l));
    if (auto materials = root.find("materials"))
        for (const auto& [name, m] : materials->members())
            s.materials.push_back(read_material(name, m));
    read_optional(root, "depth_cue", s.depth_cue, read_depth_cue);
    read_optional(root, "render", s.render, read_render);
}

}  // namespace

MemoryEstimate memory_estimate(const Scene& scene, ShadowMode shadows) {
    MemoryEstimate e;
    for (const Object& o : scene.objects) e.triangles += double(o.mesh.triangle_count());
    e.pixels = double(scene.image.width) * double(scene.image.height);
    e.shadow_maps = shadow_map_count(scene, shadows);
    return e;
}

void check_render_limits(const Scene& scene, ShadowMode shadows, const Limits& limits) {
    const std::string file = scene.source.empty() ? scene.name : scene.source.string();
    const MemoryEstimate e = memory_estimate(scene, shadows);
    if (e.bytes() > static_cast<double>(limits.max_memory_bytes))
        throw Error(
            ErrorKind::limit,
            fmt::format("{}: expected a scene that renders within the memory limit of {} "
                        "bytes ({}), got an estimated {:.3g} bytes: {} triangles, {} "
                        "pixels, {} shadow maps",
                        file, limits.max_memory_bytes, raise_with(max_memory_flag), e.bytes(),
                        count_text(e.triangles), count_text(e.pixels), count_text(e.shadow_maps)));
    const double light_pixels = double(scene.lights.size()) * e.pixels;
    if (light_pixels > limits.max_light_pixels)
        throw Error(ErrorKind::limit,
                    fmt::format("{}: expected at most {} lights × pixels ({}), got {} lights × "
                                "{} pixels = {}",
                                file, count_text(limits.max_light_pixels),
                                raise_with(max_light_pixels_flag), scene.lights.size(),
                                count_text(e.pixels), count_text(light_pixels)));
}

Scene parse_scene(const std::string& text, const std::string& file_label,
                  const std::filesystem::path& base_dir, const Limits& limits) {
    if (text.size() > limits.max_file_bytes)
        throw ParseError(
            {file_label, "", 0, 0},
            fmt::format("expected a file of at most {} bytes ({}), got {} bytes",
                        limits.max_file_bytes, raise_with(max_file_bytes_flag), text.size()),
            ErrorKind::limit);
    JsonLimits json_limits;
    json_limits.max_values = limits.max_json_values;
    json_limits.values_how_to_raise = raise_with(max_json_values_flag);
    const JsonDocument doc(text, file_label, json_limits);
    const JsonNode root(doc);
    root.expect_object();
    read_format(root.at("format"));
    root.expect_keys(top_level_keys);
    Scene scene;
    scene.name = read_name(root.at("name"));
    read_sections(root, scene, limits);

    // Lights × pixels, before any object is read.
    const double pixels = double(scene.image.width) * double(scene.image.height);
    if (const double light_pixels = double(scene.lights.size()) * pixels;
        light_pixels > limits.max_light_pixels)
        fail_limit(
            root.at("lights"),
            fmt::format("expected at most {} lights × pixels ({}), got {} lights × {} "
                        "pixels = {}",
                        count_text(limits.max_light_pixels), raise_with(max_light_pixels_flag),
                        scene.lights.size(), count_text(pixels), count_text(light_pixels)));

    MaterialIndex materials;
    for (std::size_t i = 0; i < scene.materials.size(); ++i)
        materials[scene.materials[i].name] = static_cast<int>(i);
    std::vector<JsonNode> object_nodes;
    if (auto objects = root.find("objects")) object_nodes = objects->elements();
    for (const JsonNode& node : object_nodes)
        scene.objects.push_back(read_object(node, materials, base_dir, limits));

    check_planned_triangles(scene, object_nodes, limits);
    double planned = 0;
    for (const Object& o : scene.objects) planned += planned_triangles(o.shape);
    check_memory(object_nodes.empty() ? root : root.at("objects"), planned_memory(scene, planned),
                 limits, "before its meshes are built");
    build_meshes(scene, object_nodes, limits);
    return scene;
}

Scene load_scene(const std::filesystem::path& file, const Limits& limits) {
    const std::string text = read_regular_file(file, "scene file", limits.max_file_bytes,
                                               raise_with(max_file_bytes_flag));
    Scene scene = parse_scene(text, file.string(), file.parent_path(), limits);
    scene.source = file;
    return scene;
}

}  // namespace shadecheck::scene
