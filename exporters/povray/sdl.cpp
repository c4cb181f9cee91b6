#include "exporters/povray/sdl.h"

#include <fmt/format.h>

#include <cmath>

#include "scene/error.h"

namespace shadecheck::exporters::povray {

std::string num(double v) {
    if (!std::isfinite(v))
        throw Error(fmt::format("POV-Ray export: expected a finite number, got {}", v));
    if (v == 0) return "0";  // no "-0"
    // fmt's "{}" is the shortest representation that round-trips (Dragonbox).
    return fmt::format("{}", v);
}

std::string vec(const Vec3& v) {
    return "<" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + ">";
}

std::string rgb(const Color& c) {
    return "rgb <" + num(c[0]) + ", " + num(c[1]) + ", " + num(c[2]) + ">";
}

std::string matrix(const Affine& world_from_object) {
    const Eigen::Matrix3d A = world_from_object.linear();
    const Vec3 t = world_from_object.translation();
    std::string out = "matrix <";
    for (int col = 0; col < 3; ++col)
        for (int row = 0; row < 3; ++row) out += num(A(row, col)) + ", ";
    return out + num(t.x()) + ", " + num(t.y()) + ", " + num(t.z()) + ">";
}

namespace {

bool comment_safe(char c) {
    if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9')) return true;
    switch (c) {
        case ' ':
        case '_':
        case '.':
        case ',':
        case ':':
        case '+':
        case '=':
        case '(':
        case ')':
        case '[':
        case ']':
        case '-':
            return true;
        default:
            return false;
    }
}

}  // namespace

std::string comment_text(std::string_view text, std::size_t max_length) {
    std::string out;
    for (char c : text) {
        if (out.size() == max_length) {
            out.replace(out.size() - 3, 3, "...");
            break;
        }
        out += comment_safe(c) ? c : '_';
    }
    return out;
}

std::string comment_line(std::string_view text) {
    std::string out(text);
    for (char& c : out)
        if (c < 0x20 || c > 0x7e) c = ' ';
    return out;
}

bool is_generated_identifier(std::string_view name) {
    if (name.size() < 4 || name.substr(0, 3) != "SC_") return false;
    for (char c : name)
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
              c == '_'))
            return false;
    return true;
}

}  // namespace shadecheck::exporters::povray
