#include "scene/json_reader.h"

#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>

#include <fmt/format.h>

#include "scene/error.h"

namespace shadecheck::scene {

namespace {

constexpr std::size_t unknown_offset = std::string::npos;

std::string escape_pointer_token(const std::string& key) {
    std::string out;
    for (char c : key) {
        if (c == '~')
            out += "~0";
        else if (c == '/')
            out += "~1";
        else
            out += c;
    }
    return out;
}

std::string format_number(double v) {
    return fmt::format("{}", v);
}

/// nlohmann's DOM builder, with a path kept alongside so that a syntax error
/// can name the value it was parsing; errors are recorded instead of thrown.
class LocatingSax : public nlohmann::detail::json_sax_dom_parser<Json> {
    using Base = nlohmann::detail::json_sax_dom_parser<Json>;
    struct Frame {
        bool is_array;
        std::string path;
        std::size_t index = 0;
        std::optional<std::string> key;
    };

  public:
    explicit LocatingSax(Json& out) : Base(out, false) {}

    std::size_t error_position = 0;
    std::string error_token, error_message, error_path;
    bool overflow = false;

    bool null() { return done(Base::null()); }
    bool boolean(bool v) { return done(Base::boolean(v)); }
    bool number_integer(Json::number_integer_t v) { return done(Base::number_integer(v)); }
    bool number_unsigned(Json::number_unsigned_t v) { return done(Base::number_unsigned(v)); }
    bool number_float(Json::number_float_t v, const Json::string_t& s) {
        return done(Base::number_float(v, s));
    }
    bool string(Json::string_t& v) { return done(Base::string(v)); }
    bool binary(Json::binary_t& v) { return done(Base::binary(v)); }
    bool start_object(std::size_t n) { return open(false) && Base::start_object(n); }
    bool start_array(std::size_t n) { return open(true) && Base::start_array(n); }
    bool key(Json::string_t& k) {
        m_frames.back().key = k;
        return Base::key(k);
    }
    bool end_object() { return close(Base::end_object()); }
    bool end_array() { return close(Base::end_array()); }
    bool parse_error(std::size_t position, const std::string& token,
                     const nlohmann::detail::exception& ex) {
        error_position = position;
        error_token = token;
        error_message = ex.what();
        overflow = ex.id == 406;
        error_path = value_path(overflow);
        return Base::parse_error(position, token, ex);
    }

  private:
    std::string value_path(bool with_index) const {
        if (m_frames.empty()) return "";
        const Frame& top = m_frames.back();
        if (top.is_array) return with_index ? fmt::format("{}[{}]", top.path, top.index) : top.path;
        return top.key ? member_path(top.path, *top.key) : top.path;
    }
    bool open(bool is_array) {
        m_frames.push_back({is_array, value_path(true), 0, std::nullopt});
        return true;
    }
    bool close(bool ok) {
        m_frames.pop_back();
        return done(ok);
    }
    bool done(bool ok) {
        if (!m_frames.empty()) {
            if (m_frames.back().is_array)
                ++m_frames.back().index;
            else
                m_frames.back().key.reset();
        }
        return ok;
    }
    std::vector<Frame> m_frames;
};

/// Walks text that nlohmann has accepted and records the span of every value.
class SpanScanner {
  public:
    SpanScanner(const JsonDocument& doc, const std::string& text,
                std::unordered_map<std::string, JsonSpan>& spans)
        : m_doc(doc), m_text(text), m_spans(spans) {
        if (m_text.compare(0, 3, "\xEF\xBB\xBF") == 0) m_pos = 3;  // nlohmann skips a BOM too
    }
    void run() {
        skip_space();
        value("", "", std::nullopt, 0);
    }

  private:
    void skip_space() {
        while (m_pos < m_text.size() &&
               std::string_view(" \t\r\n").find(m_text[m_pos]) != std::string_view::npos)
            ++m_pos;
    }
    void skip_string() {
        for (++m_pos; m_pos < m_text.size() && m_text[m_pos] != '"'; ++m_pos)
            if (m_text[m_pos] == '\\') ++m_pos;
        ++m_pos;
    }
    std::string key_at(std::size_t begin) const {
        const std::string raw = m_text.substr(begin, m_pos - begin);
        if (raw.find('\\') == std::string::npos) return raw.substr(1, raw.size() - 2);
        return Json::parse(raw).get<std::string>();
    }
    void value(const std::string& pointer, const std::string& path, std::optional<std::size_t> key,
               int depth) {
        if (depth > JsonDocument::max_depth)
            m_doc.fail(path, m_pos,
                       fmt::format("expected nesting at most {} deep", JsonDocument::max_depth));
        const std::size_t begin = m_pos;
        const char c = m_pos < m_text.size() ? m_text[m_pos] : '\0';
        if (c == '{')
            object(pointer, path, depth);
        else if (c == '[')
            array(pointer, path, depth);
        else if (c == '"')
            skip_string();
        else
            while (m_pos < m_text.size() &&
                   (std::isalnum(static_cast<unsigned char>(m_text[m_pos])) ||
                    m_text[m_pos] == '-' || m_text[m_pos] == '+' || m_text[m_pos] == '.'))
                ++m_pos;
        m_spans[pointer] = JsonSpan{begin, m_pos, key};
    }
    void object(const std::string& pointer, const std::string& path, int depth) {
        std::unordered_map<std::string, std::size_t> seen;
        ++m_pos;
        for (skip_space(); m_pos < m_text.size() && m_text[m_pos] != '}'; skip_space()) {
            if (m_text[m_pos] == ',') {
                ++m_pos;
                continue;
            }
            const std::size_t key_begin = m_pos;
            skip_string();
            const std::string k = key_at(key_begin);
            if (const auto [it, fresh] = seen.emplace(k, key_begin); !fresh) {
                const auto [line, column] = m_doc.line_column(it->second);
                m_doc.fail(member_path(path, k), key_begin,
                           fmt::format("duplicate key '{}' (first at line {}, column {})", k, line,
                                       column));
            }
            skip_space();
            ++m_pos;  // ':'
            skip_space();
            value(pointer + "/" + escape_pointer_token(k), member_path(path, k), key_begin,
                  depth + 1);
        }
        ++m_pos;
    }
    void array(const std::string& pointer, const std::string& path, int depth) {
        std::size_t index = 0;
        ++m_pos;
        for (skip_space(); m_pos < m_text.size() && m_text[m_pos] != ']'; skip_space()) {
            if (m_text[m_pos] == ',') {
                ++m_pos;
                continue;
            }
            value(fmt::format("{}/{}", pointer, index), fmt::format("{}[{}]", path, index),
                  std::nullopt, depth + 1);
            ++index;
        }
        ++m_pos;
    }

    const JsonDocument& m_doc;
    const std::string& m_text;
    std::unordered_map<std::string, JsonSpan>& m_spans;
    std::size_t m_pos = 0;
};

/// "syntax error while parsing ..." from nlohmann's "[json.exception...] parse error at line L,
/// column C: ...".
std::string syntax_detail(const std::string& message) {
    const std::size_t column = message.find("column ");
    const std::size_t colon = column == std::string::npos ? column : message.find(": ", column);
    return colon == std::string::npos ? message : message.substr(colon + 2);
}

}  // namespace

// ---- Bound ----------------------------------------------------------------

bool Bound::contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
}

std::string Bound::text() const {
    const bool has_lo = lo > -1e308, has_hi = hi < 1e308;
    if (has_lo && has_hi)
        return fmt::format("in {}{}, {}{}", lo_open ? '(' : '[', format_number(lo),
                           format_number(hi), hi_open ? ')' : ']');
    if (has_lo) return fmt::format("{} {}", lo_open ? ">" : ">=", format_number(lo));
    if (has_hi) return fmt::format("{} {}", hi_open ? "<" : "<=", format_number(hi));
    return "";
}

// ---- JsonDocument -----------------------------------------------------------

JsonDocument::JsonDocument(std::string text, std::string file_label)
    : m_text(std::move(text)), m_file(std::move(file_label)) {
    m_line_starts.push_back(0);
    for (std::size_t i = 0; i < m_text.size(); ++i)
        if (m_text[i] == '\n') m_line_starts.push_back(i + 1);
    parse_with_nlohmann();
    SpanScanner(*this, m_text, m_spans).run();
}

void JsonDocument::parse_with_nlohmann() {
    LocatingSax sax(m_root);
    if (Json::sax_parse(m_text, &sax)) return;
    m_root = Json();
    if (sax.overflow) {
        // nlohmann reports the end of the number token; point at its start.
        const std::size_t begin =
            sax.error_position - std::min(sax.error_position, sax.error_token.size());
        fail(sax.error_path, begin,
             fmt::format("expected a finite number, got {}", sax.error_token));
    }
    // nlohmann's position counts the characters read; the offending one is the last.
    const std::size_t at =
        std::min(sax.error_position > 0 ? sax.error_position - 1 : 0, m_text.size());
    std::size_t before = at;
    while (before > 0 && std::isspace(static_cast<unsigned char>(m_text[before - 1]))) --before;
    if (at < m_text.size() && (m_text[at] == '}' || m_text[at] == ']') && before > 0 &&
        m_text[before - 1] == ',')
        fail(
            sax.error_path, before - 1,
            fmt::format("invalid JSON: trailing comma before '{}' (JSON allows none)", m_text[at]));
    fail(sax.error_path, at, "invalid JSON: " + syntax_detail(sax.error_message));
}

const JsonSpan* JsonDocument::span(const std::string& pointer) const {
    const auto it = m_spans.find(pointer);
    return it == m_spans.end() ? nullptr : &it->second;
}

std::pair<int, int> JsonDocument::line_column(std::size_t offset) const {
    offset = std::min(offset, m_text.size());
    const auto it = std::upper_bound(m_line_starts.begin(), m_line_starts.end(), offset) - 1;
    int column = 1;
    const bool bom = *it == 0 && m_text.compare(0, 3, "\xEF\xBB\xBF") == 0;
    for (std::size_t i = bom ? std::min<std::size_t>(3, offset) : *it; i < offset; ++i)
        if ((static_cast<unsigned char>(m_text[i]) & 0xC0) != 0x80) ++column;
    return {static_cast<int>(it - m_line_starts.begin()) + 1, column};
}

std::string JsonDocument::excerpt(const JsonSpan& span, std::size_t max_chars) const {
    std::string out;
    for (std::size_t i = span.begin; i < std::min(span.end, m_text.size()); ++i) {
        const bool space = std::isspace(static_cast<unsigned char>(m_text[i]));
        if (space && (out.empty() || out.back() == ' ')) continue;
        out += space ? ' ' : m_text[i];
    }
    if (out.size() <= max_chars) return out;
    std::size_t cut = max_chars;
    while (cut > 0 && (static_cast<unsigned char>(out[cut]) & 0xC0) == 0x80) --cut;
    return out.substr(0, cut) + "...";
}

void JsonDocument::fail(const std::string& json_path, std::size_t offset,
                        const std::string& detail) const {
    SourceLocation where{m_file, json_path, 0, 0};
    if (offset != unknown_offset) std::tie(where.line, where.column) = line_column(offset);
    throw ParseError(std::move(where), detail);
}

// ---- JsonNode ---------------------------------------------------------------

JsonNode::JsonNode(const JsonDocument& doc) : JsonNode(doc, doc.root(), "", "") {}

JsonNode::JsonNode(const JsonDocument& doc, const Json& value, std::string path,
                   std::string pointer)
    : m_doc(&doc), m_value(&value), m_path(std::move(path)), m_pointer(std::move(pointer)) {}

bool JsonNode::has(const std::string& key) const {
    return m_value->is_object() && m_value->contains(key);
}

JsonNode JsonNode::at(const std::string& key) const {
    if (auto child = find(key)) return *child;
    const JsonSpan* s = span();
    m_doc->fail(member_path(m_path, key), s ? s->begin : unknown_offset,
                fmt::format("missing required key '{}'", key));
}

std::optional<JsonNode> JsonNode::find(const std::string& key) const {
    expect_object();
    const auto it = m_value->find(key);
    if (it == m_value->end()) return std::nullopt;
    return JsonNode(*m_doc, *it, member_path(m_path, key),
                    m_pointer + "/" + escape_pointer_token(key));
}

std::vector<JsonNode> JsonNode::elements() const {
    if (!m_value->is_array()) fail_type("an array");
    std::vector<JsonNode> out;
    for (std::size_t i = 0; i < m_value->size(); ++i)
        out.push_back(JsonNode(*m_doc, (*m_value)[i], fmt::format("{}[{}]", m_path, i),
                               fmt::format("{}/{}", m_pointer, i)));
    return out;
}

std::vector<std::pair<std::string, JsonNode>> JsonNode::members() const {
    expect_object();
    std::vector<std::pair<std::string, JsonNode>> out;
    for (const auto& [key, value] : m_value->items())
        out.emplace_back(key, JsonNode(*m_doc, value, member_path(m_path, key),
                                       m_pointer + "/" + escape_pointer_token(key)));
    return out;
}

void JsonNode::fail(const std::string& detail) const {
    const JsonSpan* s = span();
    m_doc->fail(m_path, s ? s->begin : unknown_offset, detail);
}

void JsonNode::fail_at_key(const std::string& detail) const {
    const JsonSpan* s = span();
    m_doc->fail(m_path, s ? s->key.value_or(s->begin) : unknown_offset, detail);
}

void JsonNode::fail_type(const std::string& expected) const {
    std::string got = type_name();
    if (m_value->is_string())
        got += " " + found();
    else if (!m_value->is_object() && !m_value->is_array())
        got = found();
    fail(fmt::format("expected {}, got {}", expected, got));
}

void JsonNode::expect_object() const {
    if (!m_value->is_object()) fail_type("an object");
}

void JsonNode::expect_keys(
    const std::vector<std::string>& allowed,
    const std::function<std::optional<std::string>(const std::string&)>& explain) const {
    for (const auto& [key, child] : members()) {
        if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
        if (explain)
            if (auto note = explain(key)) child.fail_at_key(*note);
        child.fail_at_key(
            fmt::format("unknown key '{}'; did you mean '{}'?", key, nearest(key, allowed)));
    }
}

double JsonNode::number(const Bound& bound) const {
    if (!m_value->is_number()) fail_type("a number");
    const double v = m_value->get<double>();
    if (!std::isfinite(v)) fail("expected a finite number, got " + found());
    if (!bound.contains(v))
        fail(fmt::format("expected a number {}, got {}", bound.text(), found()));
    return v;
}

int JsonNode::integer(int lo, int hi) const {
    if (!m_value->is_number()) fail_type("an integer");
    const double v = number();
    const bool too_big = v > hi && hi == INT_MAX;
    const std::string range =
        hi == INT_MAX && !too_big ? fmt::format(">= {}", lo) : fmt::format("in [{}, {}]", lo, hi);
    if (v != std::floor(v) || v < lo || v > hi)
        fail(fmt::format("expected an integer {}, got {}", range, found()));
    return static_cast<int>(v);
}

bool JsonNode::boolean() const {
    if (!m_value->is_boolean()) fail_type("true or false");
    return m_value->get<bool>();
}

std::string JsonNode::string() const {
    if (!m_value->is_string()) fail_type("a string");
    return m_value->get<std::string>();
}

std::string JsonNode::one_of(const std::vector<std::string>& allowed) const {
    std::string list;
    for (const std::string& a : allowed) list += (list.empty() ? "\"" : ", \"") + a + "\"";
    if (!m_value->is_string()) fail_type("one of " + list);
    const std::string s = m_value->get<std::string>();
    if (std::find(allowed.begin(), allowed.end(), s) != allowed.end()) return s;
    std::string detail = fmt::format("expected one of {}, got {}", list, found());
    const std::string near = nearest(s, allowed);
    if (edit_distance(s, near) <= 2) detail += fmt::format("; did you mean \"{}\"?", near);
    fail(detail);
}

Vec3 JsonNode::vec3(const Bound& bound) const {
    const std::string expected = "an array of 3 numbers";
    if (!m_value->is_array()) fail_type(expected);
    if (m_value->size() != 3)
        fail(fmt::format("expected {}, got an array of {}", expected, m_value->size()));
    const std::vector<JsonNode> e = elements();
    return Vec3(e[0].number(bound), e[1].number(bound), e[2].number(bound));
}

Vec3 JsonNode::nonzero_vec3() const {
    const Vec3 v = vec3();
    if (!(v.stableNorm() > 0)) fail("expected a non-zero vector, got " + found());
    return v;
}

std::string JsonNode::found() const {
    const JsonSpan* s = span();
    return s ? m_doc->excerpt(*s) : m_value->dump();
}

std::string JsonNode::type_name() const {
    switch (m_value->type()) {
        case Json::value_t::null:
            return "null";
        case Json::value_t::boolean:
            return "a boolean";
        case Json::value_t::string:
            return "a string";
        case Json::value_t::array:
            return "an array";
        case Json::value_t::object:
            return "an object";
        default:
            return "a number";
    }
}

// ---- helpers ------------------------------------------------------------------

std::string member_path(const std::string& parent, const std::string& key) {
    const bool plain = !key.empty() && std::all_of(key.begin(), key.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
    });
    if (!plain) return parent + "[" + Json(key).dump() + "]";
    return parent.empty() ? key : parent + "." + key;
}

}  // namespace shadecheck::scene
