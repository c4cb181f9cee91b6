#include "scene/obj_import.h"

#include <fmt/format.h>
#include <tiny_obj_loader.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <unordered_map>

#include "scene/error.h"

namespace shadecheck::scene {

namespace {

namespace fs = std::filesystem;

/// Collects warnings about one material, each prefixed with the file and material name.
class MaterialWarnings {
  public:
    MaterialWarnings(const fs::path& file, const std::string& material,
                     std::vector<std::string>& out)
        : m_prefix(fmt::format("{}: material '{}': ", file.string(), material)), m_out(out) {}
    void add(const std::string& message) { m_out.push_back(m_prefix + message); }

  private:
    std::string m_prefix;
    std::vector<std::string>& m_out;
};

std::string rgb_text(const Color& c) {
    return fmt::format("({:g}, {:g}, {:g})", c[0], c[1], c[2]);
}

/// An MTL colour with negative or non-finite components set to 0 (warned).
Color mtl_color(const tinyobj::real_t rgb[3], const char* key, MaterialWarnings& warn) {
    const Color raw(rgb[0], rgb[1], rgb[2]);
    Color c = raw;
    bool clamped = false;
    for (int i = 0; i < 3; ++i) {
        if (std::isfinite(c[i]) && c[i] >= 0) continue;
        c[i] = 0;
        clamped = true;
    }
    if (clamped)
        warn.add(fmt::format("{} {} has negative or non-finite components; set to 0", key,
                             rgb_text(raw)));
    return c;
}

struct ScalarAndColor {
    double k = 0;
    Color color = Color::Ones();
};

/// The seed's split of an MTL colour K into k·colour: k = max_c K_c, colour =
/// K/k (white where k = 0), so colour ∈ [0,1]³ with max 1; k clamped to [0, 1].
ScalarAndColor split(const Color& K, const char* key, const char* k_name, MaterialWarnings& warn) {
    ScalarAndColor out;
    out.k = K.maxCoeff();
    if (out.k > 0) out.color = K / out.k;
    if (out.k > 1) {
        warn.add(fmt::format("{} {} exceeds 1; {} clamped from {:g} to 1 (hue kept)", key,
                             rgb_text(K), k_name, out.k));
        out.k = 1;
    }
    return out;
}

/// ka such that Ia·ka·Od reproduces Ia·Ka: ka = max_c Ka_c / max_c Od_c, exact
/// when Ka is a multiple of Kd; otherwise the ambient hue follows Od (warned).
double ambient_ka(const Color& Ka, const Color& Kd, const Color& Od, MaterialWarnings& warn) {
    double ka = Ka.maxCoeff() / Od.maxCoeff();
    const double mismatch = (Ka - ka * Od).abs().maxCoeff();
    if (mismatch > 1e-5 * std::max(1.0, Ka.maxCoeff()))
        warn.add(
            fmt::format("Ka {} is not a multiple of Kd {}; the ambient term uses "
                        "ka·Od = {:g}·{} (the model has one surface colour, Od)",
                        rgb_text(Ka), rgb_text(Kd), std::min(ka, 1.0), rgb_text(Od)));
    if (ka > 1) {
        warn.add(fmt::format("ka {:g} (from Ka) exceeds 1; clamped to 1", ka));
        ka = 1;
    }
    return ka;
}

/// Warns about the MTL features the seed's model has no term for.
void warn_ignored(const tinyobj::material_t& mtl, MaterialWarnings& warn) {
    if (mtl.dissolve < 1)
        warn.add(fmt::format("d {:g} (transparency) ignored; the model is opaque", mtl.dissolve));
    if (mtl.illum >= 3 && mtl.illum <= 10)
        warn.add(
            fmt::format("illum {} asks for ray-traced reflection or refraction; ignored, "
                        "shaded as illum 2",
                        mtl.illum));
    else if (mtl.illum < 0 || mtl.illum > 10)
        warn.add(
            fmt::format("illum {} is not an MTL illumination model; shaded as illum 2", mtl.illum));
    if (Color(mtl.emission[0], mtl.emission[1], mtl.emission[2]).maxCoeff() > 0)
        warn.add("Ke (emission) ignored; the model has no emissive term");
    const std::pair<const std::string*, const char*> maps[] = {
        {&mtl.ambient_texname, "map_Ka"},  {&mtl.diffuse_texname, "map_Kd"},
        {&mtl.specular_texname, "map_Ks"}, {&mtl.specular_highlight_texname, "map_Ns"},
        {&mtl.bump_texname, "bump"},       {&mtl.displacement_texname, "disp"},
        {&mtl.alpha_texname, "map_d"},     {&mtl.reflection_texname, "refl"},
        {&mtl.normal_texname, "norm"},     {&mtl.emissive_texname, "map_Ke"}};
    for (const auto& [name, key] : maps)
        if (!name->empty())
            warn.add(fmt::format("{} {} ignored; textures are not supported", key, *name));
    if (mtl.roughness != 0 || mtl.metallic != 0 || mtl.sheen != 0 || mtl.clearcoat_thickness != 0)
        warn.add("PBR parameters (Pr, Pm, Ps, Pc) ignored");
}

/// Maps one MTL material onto the seed's (ka, kd, ks, m, Od, Os); docs/mtl-mapping.md.
Material map_material(const tinyobj::material_t& mtl, const fs::path& file,
                      std::vector<std::string>& warnings) {
    MaterialWarnings warn(file, mtl.name, warnings);
    Material m;
    m.name = mtl.name;
    m.highlight = Highlight::phong;  // Ns is a Phong exponent in MTL
    const Color Kd = mtl_color(mtl.diffuse, "Kd", warn);
    const ScalarAndColor diffuse = split(Kd, "Kd", "kd", warn);
    m.kd = diffuse.k;
    m.Od = diffuse.color;
    const ScalarAndColor specular = split(mtl_color(mtl.specular, "Ks", warn), "Ks", "ks", warn);
    m.ks = specular.k;
    m.Os = specular.color;
    m.ka = ambient_ka(mtl_color(mtl.ambient, "Ka", warn), Kd, m.Od, warn);
    if (mtl.illum == 1 && m.ks > 0) {
        warn.add(fmt::format("illum 1 has no highlight; Ks ignored (ks {:g} set to 0)", m.ks));
        m.ks = 0;
    }
    m.m = mtl.shininess;
    if (!(m.m > 0) || !std::isfinite(m.m)) {
        warn.add(fmt::format("Ns {:g} is not > 0; m set to 1", mtl.shininess));
        m.m = 1;
    }
    warn_ignored(mtl, warn);
    return m;
}

/// A line of the file, trimmed, for messages; "" when it cannot be read.
std::string line_text(const fs::path& file, int number) {
    std::ifstream in(file);
    std::string line;
    for (int n = 1; std::getline(in, line); ++n)
        if (n == number) {
            const auto first = line.find_first_not_of(" \t");
            const auto last = line.find_last_not_of(" \t\r");
            return first == std::string::npos ? "" : line.substr(first, last - first + 1);
        }
    return "";
}

/// Line numbers of the file's `f` statements with three or more vertices, in
/// order, so that a face number can be reported as a line.
std::vector<int> face_lines(const fs::path& file) {
    std::vector<int> lines;
    std::ifstream in(file);
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
        std::istringstream words(line);
        std::string word;
        if (!(words >> word) || word != "f") continue;
        int vertices = 0;
        while (words >> word) ++vertices;
        if (vertices >= 3) lines.push_back(number);
    }
    return lines;
}

/// "file:line: ... in `f 1 2 9`" for the n-th face when its line is known, else "file (face n)".
std::pair<std::string, std::string> face_location(const fs::path& file, std::size_t face,
                                                  std::size_t face_count) {
    const std::vector<int> lines = face_lines(file);
    if (lines.size() == face_count && face < lines.size())
        return {fmt::format("{}:{}", file.string(), lines[face]),
                fmt::format(" in `{}`", line_text(file, lines[face]))};
    return {fmt::format("{} (face {})", file.string(), face + 1), ""};
}

/// A face with its source position, for messages and material lookup.
struct Face {
    const tinyobj::index_t* corners = nullptr;
    std::size_t corner_count = 0;
    int material_id = -1;
};

std::vector<Face> collect_faces(const std::vector<tinyobj::shape_t>& shapes) {
    std::vector<Face> faces;
    for (const tinyobj::shape_t& shape : shapes) {
        std::size_t offset = 0;
        for (std::size_t f = 0; f < shape.mesh.num_face_vertices.size(); ++f) {
            const std::size_t n = shape.mesh.num_face_vertices[f];
            const int material =
                f < shape.mesh.material_ids.size() ? shape.mesh.material_ids[f] : -1;
            faces.push_back({shape.mesh.indices.data() + offset, n, material});
            offset += n;
        }
    }
    return faces;
}

/// Throws when a face refers to a vertex, normal or texture coordinate the file does not have.
void check_indices(const std::vector<Face>& faces, const tinyobj::attrib_t& attrib,
                   const fs::path& file) {
    struct Kind {
        const char* name;
        int tinyobj::index_t::*member;
        int count;
        bool optional;  // −1 means "absent", not "out of range"
    };
    const Kind kinds[] = {
        {"vertex", &tinyobj::index_t::vertex_index, int(attrib.vertices.size() / 3), false},
        {"normal", &tinyobj::index_t::normal_index, int(attrib.normals.size() / 3), true},
        {"texture coordinate", &tinyobj::index_t::texcoord_index, int(attrib.texcoords.size() / 2),
         true}};
    for (std::size_t f = 0; f < faces.size(); ++f)
        for (std::size_t k = 0; k < faces[f].corner_count; ++k)
            for (const Kind& kind : kinds) {
                const int index = faces[f].corners[k].*kind.member;
                if ((kind.optional && index == -1) || (index >= 0 && index < kind.count)) continue;
                const auto [where, statement] = face_location(file, f, faces.size());
                throw Error(fmt::format(
                    "{}: {} index out of range{}: expected 1 to {} (or -1 to -{} counting "
                    "back), found {}",
                    where, kind.name, statement, kind.count, kind.count,
                    index >= 0 ? std::to_string(index + 1) : "one before the first"));
            }
}

/// Unit normals from the file when every face corner has one and all are
/// usable; otherwise std::nullopt (faceted), with a warning saying why.
std::optional<std::vector<Vec3>> usable_normals(const std::vector<Face>& faces,
                                                const tinyobj::attrib_t& attrib,
                                                const fs::path& file,
                                                std::vector<std::string>& warnings) {
    std::size_t with = 0, total = 0;
    for (const Face& face : faces)
        for (std::size_t k = 0; k < face.corner_count; ++k, ++total)
            with += face.corners[k].normal_index >= 0 ? 1 : 0;
    if (with == 0) return std::nullopt;
    if (with < total) {
        warnings.push_back(
            fmt::format("{}: {} of {} face vertices have no normal; all normals "
                        "dropped (faceted)",
                        file.string(), total - with, total));
        return std::nullopt;
    }
    std::vector<Vec3> normals;
    for (std::size_t i = 0; i + 2 < attrib.normals.size(); i += 3) {
        const Vec3 n(attrib.normals[i], attrib.normals[i + 1], attrib.normals[i + 2]);
        const double length = n.norm();
        if (!(length > 1e-12) || !std::isfinite(length)) {
            warnings.push_back(
                fmt::format("{}: normal {} has zero or non-finite length; all "
                            "normals dropped (faceted)",
                            file.string(), i / 3 + 1));
            return std::nullopt;
        }
        normals.push_back(n / length);
    }
    return normals;
}

/// Builds the indexed mesh: one vertex per distinct (position, normal) pair,
/// polygons fan-triangulated, material ids remapped to `used` order.
class MeshBuilder {
  public:
    MeshBuilder(const tinyobj::attrib_t& attrib, std::optional<std::vector<Vec3>> normals)
        : m_attrib(attrib), m_normals(std::move(normals)) {}

    void add_face(const Face& face, int material) {
        for (std::size_t k = 1; k + 1 < face.corner_count; ++k) {
            m_mesh.triangles.push_back(
                {vertex(face.corners[0]), vertex(face.corners[k]), vertex(face.corners[k + 1])});
            m_mesh.material_ids.push_back(material);
        }
    }
    TriangleMesh take() { return std::move(m_mesh); }

  private:
    std::uint32_t vertex(const tinyobj::index_t& i) {
        const int normal = m_normals ? i.normal_index : -1;
        const auto key =
            (static_cast<std::uint64_t>(i.vertex_index) << 32) | static_cast<std::uint32_t>(normal);
        const auto [it, inserted] =
            m_vertex_of.try_emplace(key, static_cast<std::uint32_t>(m_mesh.positions.size()));
        if (inserted) {
            const auto v = static_cast<std::size_t>(3 * i.vertex_index);
            m_mesh.positions.emplace_back(m_attrib.vertices[v], m_attrib.vertices[v + 1],
                                          m_attrib.vertices[v + 2]);
            if (m_normals) m_mesh.normals.push_back((*m_normals)[static_cast<std::size_t>(normal)]);
        }
        return it->second;
    }

    const tinyobj::attrib_t& m_attrib;
    std::optional<std::vector<Vec3>> m_normals;
    std::unordered_map<std::uint64_t, std::uint32_t> m_vertex_of;
    TriangleMesh m_mesh;
};

/// tinyobjloader's multi-line message as one line, and the line number it names (0 if none).
std::pair<std::string, int> tidy_message(const std::string& text) {
    std::string one_line;
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);)
        if (!line.empty()) one_line += (one_line.empty() ? "" : "; ") + line;
    std::smatch match;
    const int line = std::regex_search(one_line, match, std::regex(R"(line\s+(\d+))"))
                         ? std::stoi(match[1].str())
                         : 0;
    return {one_line, line};
}

void read_with_tinyobj(tinyobj::ObjReader& reader, const fs::path& file,
                       std::vector<std::string>& warnings) {
    std::error_code ec;
    if (!fs::is_regular_file(file, ec))
        throw Error(fmt::format("{}: cannot read OBJ file: {}", file.string(),
                                fs::exists(file, ec) ? "not a regular file" : "no such file"));
    tinyobj::ObjReaderConfig config;
    config.triangulate = false;  // fan-triangulated here, so the rule is ours
    config.vertex_color = false;
    if (!reader.ParseFromFile(file.string(), config)) {
        const auto [message, line] = tidy_message(reader.Error());
        if (line > 0)
            throw Error(fmt::format("{}:{}: cannot read OBJ file: {}; the line reads `{}`",
                                    file.string(), line, message, line_text(file, line)));
        throw Error(fmt::format("{}: cannot read OBJ file: {}", file.string(), message));
    }
    for (const std::string& text : {reader.Warning(), reader.Error()})
        if (const std::string message = tidy_message(text).first; !message.empty())
            warnings.push_back(fmt::format("{}: {}", file.string(), message));
}

}  // namespace

ObjImport load_obj(const std::filesystem::path& file) {
    ObjImport out;
    tinyobj::ObjReader reader;
    read_with_tinyobj(reader, file, out.warnings);
    const tinyobj::attrib_t& attrib = reader.GetAttrib();
    const std::vector<Face> faces = collect_faces(reader.GetShapes());
    if (faces.empty())
        throw Error(
            fmt::format("{}: no faces: expected at least one triangle or polygon", file.string()));
    check_indices(faces, attrib, file);

    // Only the materials some face uses, in MTL order.
    const std::vector<tinyobj::material_t>& mtl = reader.GetMaterials();
    std::map<int, int> material_index;
    for (const Face& face : faces)
        if (face.material_id >= 0 && face.material_id < static_cast<int>(mtl.size()))
            material_index.emplace(face.material_id, 0);
    for (auto& [mtl_id, index] : material_index) {
        index = static_cast<int>(out.materials.size());
        out.materials.push_back(
            map_material(mtl[static_cast<std::size_t>(mtl_id)], file, out.warnings));
    }

    MeshBuilder builder(attrib, usable_normals(faces, attrib, file, out.warnings));
    for (const Face& face : faces) {
        const auto it = material_index.find(face.material_id);
        builder.add_face(face, it == material_index.end() ? -1 : it->second);
    }
    out.mesh = builder.take();
    if (out.materials.empty()) out.mesh.material_ids.clear();
    return out;
}

}  // namespace shadecheck::scene
