#include "scene/scene.h"

namespace shadecheck::scene {

const char* shape_name(const Shape& shape) {
    struct Name {
        const char* operator()(const Sphere&) const { return "sphere"; }
        const char* operator()(const Plane&) const { return "plane"; }
        const char* operator()(const Box&) const { return "box"; }
        const char* operator()(const TessellatedSphere&) const { return "tessellated_sphere"; }
        const char* operator()(const Teapot&) const { return "teapot"; }
        const char* operator()(const MeshFile&) const { return "mesh"; }
    };
    return std::visit(Name{}, shape);
}

bool is_analytic(const Shape& shape) {
    return std::holds_alternative<Sphere>(shape) || std::holds_alternative<Plane>(shape) ||
           std::holds_alternative<Box>(shape);
}

const char* to_string(Shading s) {
    switch (s) {
        case Shading::flat:
            return "flat";
        case Shading::gouraud:
            return "gouraud";
        case Shading::phong:
            return "phong";
        case Shading::automatic:
            return "auto";
    }
    return "?";
}
const char* to_string(Method m) {
    return m == Method::raster ? "raster" : "raytrace";
}
const char* to_string(ShadowMode m) {
    switch (m) {
        case ShadowMode::ray:
            return "ray";
        case ShadowMode::map:
            return "map";
        case ShadowMode::none:
            return "none";
    }
    return "?";
}

std::optional<Shading> shading_from_string(const std::string& s) {
    if (s == "flat") return Shading::flat;
    if (s == "gouraud") return Shading::gouraud;
    if (s == "phong") return Shading::phong;
    if (s == "auto") return Shading::automatic;
    return std::nullopt;
}
std::optional<Method> method_from_string(const std::string& s) {
    if (s == "raster") return Method::raster;
    if (s == "raytrace") return Method::raytrace;
    return std::nullopt;
}
std::optional<ShadowMode> shadow_mode_from_string(const std::string& s) {
    if (s == "ray") return ShadowMode::ray;
    if (s == "map") return ShadowMode::map;
    if (s == "none") return ShadowMode::none;
    return std::nullopt;
}

}  // namespace shadecheck::scene
