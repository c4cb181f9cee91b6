// The .pov objects: spheres, squares (polygon) and boxes as primitives with
// their world_from_object matrix, every other shape as a world-space mesh2
// (docs/povray.md, "The mapping, fact by fact": mesh2).
#include <fmt/format.h>

#include <iterator>
#include <map>

#include "exporters/povray/context.h"
#include "exporters/povray/sdl.h"

namespace shadecheck::exporters::povray {

namespace {

/// What follows every object's geometry: its matrix (before the texture, so
/// the texture stays in world space), its texture, and no_shadow as the pass
/// needs it.
std::string modifiers(const Context& ctx, const scene::Object& o, bool with_matrix) {
    std::string out;
    if (with_matrix && !o.world_from_object.matrix().isIdentity(0))
        out += "  " + matrix(o.world_from_object) + "\n";
    out += "  texture { " + texture_name(std::size_t(o.material)) + " }\n";
    if (ctx.shadows.two_passes())
        out += "  #if (SC_Pass = 1) no_shadow #end\n";
    else if (!ctx.shadows.any_shadowed)
        out += "  no_shadow\n";
    return out;
}

std::string sphere_sdl(const Context& ctx, const scene::Object& o, const scene::Sphere& s) {
    return "sphere {\n  " + vec(s.center) + ", " + num(s.radius) + "\n" + modifiers(ctx, o, true) +
           "}\n";
}

std::string polygon_sdl(const Context& ctx, const scene::Object& o) {
    // The loader's square: four corners counter-clockwise about the normal.
    const auto& p = o.mesh.positions;
    std::string out = "polygon {\n  5";
    for (int k : {0, 1, 2, 3, 0}) out += ", " + vec(p[std::size_t(k)]);
    return out + "\n" + modifiers(ctx, o, true) + "}\n";
}

std::string box_sdl(const Context& ctx, const scene::Object& o, const scene::Box& b) {
    return "box {\n  " + vec(b.min) + ", " + vec(b.max) + "\n" + modifiers(ctx, o, true) + "}\n";
}

void append_vectors(std::string& out, const char* block, const std::vector<Vec3>& vs) {
    auto it = std::back_inserter(out);
    fmt::format_to(it, "  {} {{\n    {}", block, vs.size());
    for (const Vec3& v : vs) fmt::format_to(it, ",\n    {}", vec(v));
    out += "\n  }\n";
}

std::string mesh2_sdl(const Context& ctx, std::size_t index) {
    const scene::Object& o = ctx.scene.objects[index];
    const scene::TriangleMesh& m = ctx.world_meshes[index];
    std::string out = "mesh2 {\n";
    append_vectors(out, "vertex_vectors", m.positions);
    if (ctx.mesh_shading[index].write_normals) append_vectors(out, "normal_vectors", m.normals);
    // Per-triangle materials (OBJ/MTL) become a texture_list.
    std::map<int, std::size_t> slot;
    for (int id : m.material_ids) slot.emplace(id, 0);
    if (!slot.empty()) {
        out += fmt::format("  texture_list {{\n    {}", slot.size());
        std::size_t k = 0;
        for (auto& [id, s] : slot) {
            s = k++;
            out += ",\n    texture { " + texture_name(std::size_t(id)) + " }";
        }
        out += "\n  }\n";
    }
    auto it = std::back_inserter(out);
    fmt::format_to(it, "  face_indices {{\n    {}", m.triangle_count());
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        const auto& tri = m.triangles[t];
        fmt::format_to(it, ",\n    <{}, {}, {}>", tri[0], tri[1], tri[2]);
        if (!slot.empty()) fmt::format_to(it, ", {}", slot.at(m.material_ids[t]));
    }
    out += "\n  }\n";
    return out + modifiers(ctx, o, false) + "}\n";
}

}  // namespace

std::string objects_sdl(const Context& ctx) {
    std::string out;
    for (std::size_t i = 0; i < ctx.scene.objects.size(); ++i) {
        const scene::Object& o = ctx.scene.objects[i];
        out += fmt::format("// objects[{}]: {}\n", i, scene::shape_name(o.shape));
        if (const auto* s = std::get_if<scene::Sphere>(&o.shape))
            out += sphere_sdl(ctx, o, *s);
        else if (std::holds_alternative<scene::Plane>(o.shape))
            out += polygon_sdl(ctx, o);
        else if (const auto* b = std::get_if<scene::Box>(&o.shape))
            out += box_sdl(ctx, o, *b);
        else
            out += mesh2_sdl(ctx, i);
    }
    return out;
}

}  // namespace shadecheck::exporters::povray
