#include "scene/obj_import.h"

#include <fmt/format.h>
#include <tiny_obj_loader.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include "scene/error.h"
#include "util/escape.h"
#include "util/read_file.h"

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

/// Line `number` (1-based) of the text, trimmed and made printable, for messages.
std::string line_text(std::string_view text, std::size_t number) {
    std::size_t pos = 0;
    for (std::size_t n = 1; n < number && pos < text.size(); ++n) {
        const std::size_t end = text.find_first_of("\r\n", pos);
        if (end == std::string_view::npos) return "";
        pos = end + (text.compare(end, 2, "\r\n") == 0 ? 2 : 1);
    }
    std::string_view line = text.substr(pos, text.find_first_of("\r\n", pos) - pos);
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string_view::npos) return "";
    line = line.substr(first, line.find_last_not_of(" \t") - first + 1);
    return printable(line, 120);
}

/// One face as the first pass saw it.
struct FaceLine {
    std::uint32_t corners;
    std::size_t line;
};

/// The first pass: tinyobjloader's line and face syntax followed exactly (it
/// splits lines at \n, \r\n and \r, stops a line at a NUL byte, and reads each
/// corner with atoi), so that it sees the same faces, with their true corner
/// counts (tinyobjloader keeps them in a byte) and every index checked to fit
/// in 32 bits (atoi would wrap it). `t` statements (subdivision tags, which
/// the model has no use for and tinyobjloader copies into every group) are
/// turned into comments.
class FirstPass {
  public:
    FirstPass(std::string& text, const fs::path& file) : m_text(text), m_file(file) {}

    ObjCounts counts;
    std::vector<FaceLine> faces;
    bool had_tags = false;

    void run() {
        std::size_t pos = 0, line = 0;
        while (pos < m_text.size()) {
            const std::size_t end = std::min(m_text.find_first_of("\r\n", pos), m_text.size());
            ++line;
            statement(pos, std::min(end, m_text.find('\0', pos)), line);
            pos = end + (m_text.compare(end, 2, "\r\n") == 0 ? 2 : 1);
        }
    }

  private:
    static bool space(char c) { return c == ' ' || c == '\t'; }
    void statement(std::size_t begin, std::size_t end, std::size_t line) {
        std::size_t p = begin;
        while (p < end && space(m_text[p])) ++p;
        if (p + 1 >= end || !space(m_text[p + 1])) return;
        const char c = m_text[p];
        if (c == 'v') {
            ++counts.vertices;
        } else if (c == 't') {
            had_tags = true;
            m_text[p] = '#';
        } else if (c == 'f') {
            face(p + 2, end, line);
        }
        if (m_text.compare(p, 3, "vn ") == 0 || m_text.compare(p, 3, "vn\t") == 0) ++counts.normals;
        if (m_text.compare(p, 3, "vt ") == 0 || m_text.compare(p, 3, "vt\t") == 0)
            ++counts.texcoords;
    }
    /// atoi's value at p (leading white space, a sign, digits), checked to fit in an int.
    void index_at(std::size_t p, std::size_t end, std::size_t line) const {
        while (p < end && std::isspace(static_cast<unsigned char>(m_text[p]))) ++p;
        bool negative = false;
        if (p < end && (m_text[p] == '+' || m_text[p] == '-')) negative = m_text[p++] == '-';
        std::uint64_t value = 0;
        const std::size_t digits = p;
        while (p < end && std::isdigit(static_cast<unsigned char>(m_text[p]))) {
            value = value * 10 + std::uint64_t(m_text[p++] - '0');
            if (value > std::uint64_t(INT_MAX) + 1) break;
        }
        if (value <= std::uint64_t(INT_MAX) || (negative && value == std::uint64_t(INT_MAX) + 1))
            return;
        std::size_t last = digits;
        while (last < end && std::isdigit(static_cast<unsigned char>(m_text[last]))) ++last;
        throw Error(fmt::format(
            "{}:{}: index out of range in `{}`: expected at most {} in magnitude, found {}{}",
            m_file.string(), line, line_text(m_text, line), INT_MAX, negative ? "-" : "",
            printable(std::string_view(m_text).substr(digits, last - digits), 40)));
    }
    std::size_t skip_to(std::size_t p, std::size_t end, const char* stops) const {
        while (p < end && !std::strchr(stops, m_text[p])) ++p;
        return p;
    }
    /// tinyobjloader's parseTriple: i, i/j, i//k, i/j/k.
    std::size_t corner(std::size_t p, std::size_t end, std::size_t line) const {
        index_at(p, end, line);
        p = skip_to(p, end, "/ \t\r");
        if (p >= end || m_text[p] != '/') return p;
        ++p;
        if (p < end && m_text[p] == '/') {
            ++p;
            index_at(p, end, line);
            return skip_to(p, end, "/ \t\r");
        }
        index_at(p, end, line);
        p = skip_to(p, end, "/ \t\r");
        if (p >= end || m_text[p] != '/') return p;
        ++p;
        index_at(p, end, line);
        return skip_to(p, end, "/ \t\r");
    }
    void face(std::size_t p, std::size_t end, std::size_t line) {
        while (p < end && space(m_text[p])) ++p;
        std::uint64_t corners = 0;
        while (p < end && m_text[p] != '\r') {
            p = corner(p, end, line);
            ++corners;
            while (p < end && (space(m_text[p]) || m_text[p] == '\r')) ++p;
        }
        if (corners < 3) return;
        faces.push_back({static_cast<std::uint32_t>(corners), line});
        ++counts.faces;
        counts.corners += corners;
        counts.triangles += corners - 2;
    }

    std::string& m_text;
    const fs::path& m_file;
};

/// "file:line: ... in `f 1 2 9`" for the n-th face.
std::pair<std::string, std::string> face_location(const fs::path& file, std::string_view text,
                                                  const std::vector<FaceLine>& lines,
                                                  std::size_t face) {
    if (face < lines.size())
        return {fmt::format("{}:{}", file.string(), lines[face].line),
                fmt::format(" in `{}`", line_text(text, lines[face].line))};
    return {fmt::format("{} (face {})", file.string(), face + 1), ""};
}

/// A face with its source position, for messages and material lookup.
struct Face {
    const tinyobj::index_t* corners = nullptr;
    std::size_t corner_count = 0;
    int material_id = -1;
};

/// The faces of tinyobjloader's shapes, with the corner counts of the first
/// pass (tinyobjloader's own are kept modulo 256). Throws if the two passes
/// do not see the same faces.
std::vector<Face> collect_faces(const std::vector<tinyobj::shape_t>& shapes,
                                const std::vector<FaceLine>& lines, const fs::path& file) {
    std::vector<Face> faces;
    faces.reserve(lines.size());
    for (const tinyobj::shape_t& shape : shapes) {
        std::size_t offset = 0;
        for (std::size_t f = 0; f < shape.mesh.num_face_vertices.size(); ++f) {
            const std::size_t index = faces.size();
            if (index >= lines.size() ||
                (lines[index].corners & 0xFFu) != shape.mesh.num_face_vertices[f] ||
                offset + lines[index].corners > shape.mesh.indices.size())
                throw Error(fmt::format(
                    "{}: cannot read OBJ file: its faces could not be matched with its lines "
                    "(face {})",
                    file.string(), index + 1));
            const std::size_t n = lines[index].corners;
            const int material =
                f < shape.mesh.material_ids.size() ? shape.mesh.material_ids[f] : -1;
            faces.push_back({shape.mesh.indices.data() + offset, n, material});
            offset += n;
        }
        if (offset != shape.mesh.indices.size())
            throw Error(fmt::format(
                "{}: cannot read OBJ file: its faces could not be matched with its lines",
                file.string()));
    }
    if (faces.size() != lines.size())
        throw Error(fmt::format("{}: cannot read OBJ file: {} faces read, {} expected",
                                file.string(), faces.size(), lines.size()));
    return faces;
}

/// Throws when a face refers to a vertex, normal or texture coordinate the file does not have.
void check_indices(const std::vector<Face>& faces, const tinyobj::attrib_t& attrib,
                   const fs::path& file, std::string_view text,
                   const std::vector<FaceLine>& lines) {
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
                const auto [where, statement] = face_location(file, text, lines, f);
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

/// tinyobjloader's MaterialReader for `mtllib`: each MTL file is read with
/// read_regular_file (regular files only, never blocking), all of one OBJ's
/// together within max_file_bytes, with at most max_materials materials.
class BoundedMaterialReader : public tinyobj::MaterialReader {
  public:
    BoundedMaterialReader(const fs::path& obj, const ObjOptions& options, const std::string* text)
        : m_obj(obj), m_options(options), m_text(text) {}

    bool operator()(const std::string& name, std::vector<tinyobj::material_t>* materials,
                    std::map<std::string, int>* by_name, std::string* warn,
                    std::string* err) override {
        std::string text;
        if (m_text) {
            text = *m_text;
        } else {
            // As tinyobjloader joins them: the OBJ's folder, '/', the name.
            const std::string dir = m_obj.parent_path().string();
            const fs::path path = dir.empty() ? fs::path(name) : fs::path(dir + "/" + name);
            std::error_code ec;
            if (!fs::exists(path, ec)) {
                *warn += fmt::format("Material file [ {} ] not found beside the OBJ file\n",
                                     printable(name, 200));
                return false;
            }
            try {
                text = read_regular_file(
                    path, "MTL file",
                    m_options.max_file_bytes - std::min(m_read, m_options.max_file_bytes),
                    m_options.how_to_raise);
            } catch (const Error& e) {
                throw Error(e.kind(), fmt::format("{}: mtllib {}: {}", m_obj.string(),
                                                  printable(name, 200), e.what()));
            }
        }
        m_read += text.size();
        if (m_read > m_options.max_file_bytes)
            throw Error(
                ErrorKind::limit,
                fmt::format("{}: its MTL files hold more than {} bytes in all ({})", m_obj.string(),
                            m_options.max_file_bytes, m_options.how_to_raise));
        std::size_t count = 0;
        for (std::size_t p = text.find("newmtl"); p != std::string::npos;
             p = text.find("newmtl", p + 6))
            ++count;
        if (materials->size() + count > m_options.max_materials)
            throw Error(ErrorKind::limit,
                        fmt::format("{}: its MTL files define more than {} materials",
                                    m_obj.string(), m_options.max_materials));
        std::istringstream in(std::move(text));
        tinyobj::LoadMtl(by_name, materials, &in, warn, err);
        return true;
    }

  private:
    const fs::path& m_obj;
    const ObjOptions& m_options;
    const std::string* m_text;
    std::uintmax_t m_read = 0;
};

struct TinyObj {
    tinyobj::attrib_t attrib;
    std::vector<tinyobj::shape_t> shapes;
    std::vector<tinyobj::material_t> materials;
};

void read_with_tinyobj(TinyObj& out, const std::string& text, const fs::path& file,
                       const ObjOptions& options, const std::string* mtl_text,
                       std::vector<std::string>& warnings) {
    BoundedMaterialReader mtl(file, options, mtl_text);
    std::istringstream in(text);
    std::string warn, err;
    // Not triangulated: fan-triangulated here, so the rule is ours.
    const bool ok = tinyobj::LoadObj(&out.attrib, &out.shapes, &out.materials, &warn, &err, &in,
                                     &mtl, false, false);
    if (!ok) {
        const auto [message, line] = tidy_message(err);
        if (line > 0)
            throw Error(fmt::format("{}:{}: cannot read OBJ file: {}; the line reads `{}`",
                                    file.string(), line, printable(message, 200),
                                    line_text(text, std::size_t(line))));
        throw Error(
            fmt::format("{}: cannot read OBJ file: {}", file.string(), printable(message, 200)));
    }
    for (const std::string& t : {warn, err})
        if (const std::string message = tidy_message(t).first; !message.empty())
            warnings.push_back(fmt::format("{}: {}", file.string(), printable(message, 400)));
}

}  // namespace

ObjImport parse_obj(std::string text, const std::filesystem::path& file, const ObjOptions& options,
                    const std::string* mtl_text) {
    ObjImport out;
    FirstPass first(text, file);
    first.run();
    if (first.faces.empty())
        throw Error(
            fmt::format("{}: no faces: expected at least one triangle or polygon", file.string()));
    if (options.before_build) options.before_build(first.counts);
    if (first.had_tags)
        out.warnings.push_back(
            fmt::format("{}: t (tag) statements ignored; the model has no subdivision surfaces",
                        file.string()));

    TinyObj obj;
    read_with_tinyobj(obj, text, file, options, mtl_text, out.warnings);
    const tinyobj::attrib_t& attrib = obj.attrib;
    const std::vector<Face> faces = collect_faces(obj.shapes, first.faces, file);
    check_indices(faces, attrib, file, text, first.faces);

    // Only the materials some face uses, in MTL order.
    const std::vector<tinyobj::material_t>& mtl = obj.materials;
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

ObjImport load_obj(const std::filesystem::path& file, const ObjOptions& options) {
    return parse_obj(
        read_regular_file(file, "OBJ file", options.max_file_bytes, options.how_to_raise), file,
        options);
}

}  // namespace shadecheck::scene
