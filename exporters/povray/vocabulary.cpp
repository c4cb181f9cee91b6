#include "exporters/povray/vocabulary.h"

#include <fmt/format.h>

#include <cctype>
#include <set>

#include "exporters/povray/sdl.h"

namespace shadecheck::exporters::povray {

namespace {

/// Every keyword the exporter writes (sdl_scene.cpp, sdl_objects.cpp).
const std::set<std::string, std::less<>>& keywords() {
    static const std::set<std::string, std::less<>> words = {"version",
                                                             "declare",
                                                             "ifndef",
                                                             "if",
                                                             "else",
                                                             "end",
                                                             "global_settings",
                                                             "assumed_gamma",
                                                             "ambient_light",
                                                             "adc_bailout",
                                                             "background",
                                                             "rgb",
                                                             "color",
                                                             "transmit",
                                                             "x",
                                                             "y",
                                                             "z",
                                                             "camera",
                                                             "perspective",
                                                             "orthographic",
                                                             "location",
                                                             "right",
                                                             "up",
                                                             "sky",
                                                             "angle",
                                                             "look_at",
                                                             "light_source",
                                                             "parallel",
                                                             "point_at",
                                                             "fade_distance",
                                                             "fade_power",
                                                             "texture",
                                                             "pigment",
                                                             "finish",
                                                             "ambient",
                                                             "diffuse",
                                                             "brilliance",
                                                             "phong",
                                                             "phong_size",
                                                             "specular",
                                                             "roughness",
                                                             "emission",
                                                             "function",
                                                             "min",
                                                             "max",
                                                             "color_map",
                                                             "sphere",
                                                             "polygon",
                                                             "box",
                                                             "mesh2",
                                                             "vertex_vectors",
                                                             "normal_vectors",
                                                             "texture_list",
                                                             "face_indices",
                                                             "matrix",
                                                             "no_shadow"};
    return words;
}

bool word_char(char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
}

/// Length of a number at s[i] (digits, '.', an exponent), 0 if none.
std::size_t number_length(const std::string& s, std::size_t i) {
    std::size_t j = i;
    while (j < s.size() && (std::isdigit(static_cast<unsigned char>(s[j])) || s[j] == '.')) ++j;
    if (j == i) return 0;
    if (j < s.size() && (s[j] == 'e' || s[j] == 'E')) {
        std::size_t k = j + 1;
        if (k < s.size() && (s[k] == '+' || s[k] == '-')) ++k;
        if (k < s.size() && std::isdigit(static_cast<unsigned char>(s[k]))) {
            while (k < s.size() && std::isdigit(static_cast<unsigned char>(s[k]))) ++k;
            j = k;
        }
    }
    return j - i;
}

std::optional<std::string> check_line(const std::string& code, std::size_t line) {
    static const std::string punctuation = "<>{}[](),;=+-*/.#!";
    for (std::size_t i = 0; i < code.size();) {
        const char c = code[i];
        if (std::isspace(static_cast<unsigned char>(c))) {
            ++i;
        } else if (const std::size_t n = number_length(code, i)) {
            i += n;
        } else if (word_char(c)) {
            std::size_t j = i;
            while (j < code.size() && word_char(code[j])) ++j;
            const std::string word = code.substr(i, j - i);
            if (!keywords().count(word) && !is_generated_identifier(word))
                return fmt::format("line {}: '{}'", line, comment_text(word, 40));
            i = j;
        } else if (punctuation.find(c) != std::string::npos &&
                   !(c == '/' && i + 1 < code.size() && code[i + 1] == '*')) {
            ++i;
        } else {
            return fmt::format("line {}: '{}'", line, comment_text(std::string(1, c)));
        }
    }
    return std::nullopt;
}

}  // namespace

std::optional<std::string> foreign_token(const std::string& sdl) {
    std::size_t pos = 0, line = 1;
    while (pos < sdl.size()) {
        // A carriage return may end a comment for POV-Ray: treat it as a line end too.
        const std::size_t end = std::min(sdl.find_first_of("\n\r", pos), sdl.size());
        const std::string text = sdl.substr(pos, end - pos);
        if (auto bad = check_line(text.substr(0, text.find("//")), line)) return bad;
        pos = end + 1;
        ++line;
    }
    return std::nullopt;
}

}  // namespace shadecheck::exporters::povray
