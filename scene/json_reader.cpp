#include "scene/json_reader.h"

#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include <unordered_map>

#include "scene/error.h"
#include "util/escape.h"

namespace shadecheck::scene {

namespace {

constexpr std::size_t unknown_offset = std::string::npos;

std::string format_number(double v) {
    return fmt::format("{:g}", v);
}

/// "syntax error while parsing ..." from nlohmann's "[json.exception...] parse error at line L,
/// column C: ...", control bytes escaped and shortened (the token can be the whole file).
std::string syntax_detail(const std::string& message) {
    const std::size_t column = message.find("column ");
    const std::size_t colon = column == std::string::npos ? column : message.find(": ", column);
    return printable(colon == std::string::npos ? message : message.substr(colon + 2), 200);
}

/// The reasons a parse stops early, recorded by the handler.
enum class Stop { none, syntax, overflow, depth, values, duplicate };

}  // namespace

/// nlohmann's SAX events turned into JsonDocument's compact tree. Every limit
/// is checked at the event that would exceed it, so no work is done past it.
/// Object keys are checked for duplicates with one hash set per open object.
class TreeBuilder {
    struct Frame {
        std::uint32_t node = 0;
        std::uint32_t children = 0;
        std::uint32_t pending_key = JsonDocument::none;
        std::unordered_map<std::string, std::uint32_t> keys;  // objects: key -> member node
    };

  public:
    TreeBuilder(JsonDocument& doc, const JsonLimits& limits) : m_doc(doc), m_limits(limits) {}

    Stop stop = Stop::none;
    std::uint32_t stop_node = JsonDocument::none;     ///< the value at which it stopped
    std::uint32_t first_of_key = JsonDocument::none;  ///< duplicate: the first member
    std::size_t error_position = 0;
    std::string error_token, error_message, error_path;

    bool null() { return add(JsonType::null); }
    bool boolean(bool v) {
        if (!add(JsonType::boolean)) return false;
        m_doc.m_nodes.back().boolean = v;
        return true;
    }
    bool number_integer(std::int64_t v) { return number(static_cast<double>(v)); }
    bool number_unsigned(std::uint64_t v) { return number(static_cast<double>(v)); }
    bool number_float(double v, const std::string&) { return number(v); }
    bool string(std::string& v) {
        if (!add(JsonType::string)) return false;
        m_doc.m_nodes.back().text = store(std::move(v));
        return true;
    }
    bool binary(nlohmann::json::binary_t&) { return false; }  // never in JSON text
    bool start_object(std::size_t) { return open(JsonType::object); }
    bool start_array(std::size_t) { return open(JsonType::array); }
    bool key(std::string& k) {
        Frame& top = m_frames.back();
        const auto [it, fresh] =
            top.keys.emplace(k, static_cast<std::uint32_t>(m_doc.m_nodes.size()));
        top.pending_key = store(std::move(k));
        if (fresh) return true;
        first_of_key = it->second;
        add(JsonType::null);  // a stand-in for the duplicate's value, so it has a span
        return halt(Stop::duplicate);
    }
    bool end_object() { return close(); }
    bool end_array() { return close(); }
    bool parse_error(std::size_t position, const std::string& token,
                     const nlohmann::detail::exception& ex) {
        error_position = position;
        error_token = token;
        error_message = ex.what();
        stop = ex.id == 406 ? Stop::overflow : Stop::syntax;
        error_path = value_path(stop == Stop::overflow);
        return false;
    }

  private:
    bool halt(Stop why) {
        stop = why;
        stop_node = static_cast<std::uint32_t>(m_doc.m_nodes.size() - 1);
        return false;
    }
    std::uint32_t store(std::string s) {
        m_doc.m_strings.push_back(std::move(s));
        return static_cast<std::uint32_t>(m_doc.m_strings.size() - 1);
    }
    bool number(double v) {
        if (!add(JsonType::number)) return false;
        m_doc.m_nodes.back().number = v;
        return true;
    }
    bool add(JsonType type) {
        JsonDocument::Node n;
        n.type = type;
        if (!m_frames.empty()) {
            Frame& top = m_frames.back();
            n.parent = top.node;
            n.key = top.pending_key;
            top.pending_key = JsonDocument::none;
            ++top.children;
        }
        m_doc.m_nodes.push_back(n);
        if (m_doc.m_nodes.size() > m_limits.max_values) return halt(Stop::values);
        return true;
    }
    bool open(JsonType type) {
        if (!add(type)) return false;
        if (m_frames.size() >= m_limits.max_depth) return halt(Stop::depth);
        Frame f;
        f.node = static_cast<std::uint32_t>(m_doc.m_nodes.size() - 1);
        m_frames.push_back(std::move(f));
        return true;
    }
    bool close() {
        m_frames.pop_back();
        return true;
    }
    /// The display path of the value being parsed, built only for a message.
    std::string value_path(bool with_index) const {
        std::string path;
        for (std::size_t i = 0; i < m_frames.size(); ++i) {
            const Frame& f = m_frames[i];
            const bool top = i + 1 == m_frames.size();
            const bool is_array = m_doc.m_nodes[f.node].type == JsonType::array;
            // The step into the next frame's container, or into the value being parsed.
            if (is_array) {
                const std::uint32_t index = top ? f.children : f.children - 1;
                if (!top || with_index) path += fmt::format("[{}]", index);
            } else {
                const std::uint32_t key =
                    top ? f.pending_key : m_doc.m_nodes[m_frames[i + 1].node].key;
                if (key != JsonDocument::none) path = member_path(path, m_doc.m_strings[key]);
            }
        }
        return path;
    }

    JsonDocument& m_doc;
    const JsonLimits& m_limits;
    std::vector<Frame> m_frames;
};

namespace {

/// Walks text that nlohmann has accepted (up to the node where it stopped)
/// and records the span of every node, in the order the tree holds them.
class SpanScanner {
  public:
    SpanScanner(std::string_view text, std::vector<JsonDocument::Node>& nodes, std::size_t count)
        : m_text(text), m_nodes(nodes), m_count(count) {
        if (m_text.substr(0, 3) == "\xEF\xBB\xBF") m_pos = 3;  // nlohmann skips a BOM too
    }
    void run() {
        skip_space();
        value(std::nullopt);
    }

  private:
    char at() const { return m_pos < m_text.size() ? m_text[m_pos] : '\0'; }
    void skip_space() {
        while (m_pos < m_text.size() &&
               std::string_view(" \t\r\n").find(m_text[m_pos]) != std::string_view::npos)
            ++m_pos;
    }
    void skip_string() {
        for (++m_pos; m_pos < m_text.size() && m_text[m_pos] != '"'; ++m_pos)
            if (m_text[m_pos] == '\\') ++m_pos;
        m_pos = std::min(m_pos + 1, m_text.size());
    }
    /// False once every node has its span (the rest of the text is not looked at).
    bool value(std::optional<std::size_t> key) {
        if (m_next >= m_count) return false;
        JsonDocument::Node& n = m_nodes[m_next++];
        n.span.begin = m_pos;
        n.span.key = key;
        const char c = at();
        if (c == '{' || c == '[') {
            if (!members(c == '{' ? '}' : ']', c == '{')) return false;
        } else if (c == '"') {
            skip_string();
        } else {
            while (m_pos < m_text.size() &&
                   (std::isalnum(static_cast<unsigned char>(m_text[m_pos])) ||
                    m_text[m_pos] == '-' || m_text[m_pos] == '+' || m_text[m_pos] == '.'))
                ++m_pos;
        }
        n.span.end = m_pos;
        return true;
    }
    bool members(char close, bool keyed) {
        JsonDocument::Node& self = m_nodes[m_next - 1];
        ++m_pos;
        for (skip_space(); m_pos < m_text.size() && at() != close; skip_space()) {
            if (at() == ',') {
                ++m_pos;
                continue;
            }
            std::optional<std::size_t> key;
            if (keyed) {
                key = m_pos;
                skip_string();
                skip_space();
                ++m_pos;  // ':'
                skip_space();
            }
            if (!value(key)) {
                self.span.end = m_text.size();
                return false;
            }
        }
        m_pos = std::min(m_pos + 1, m_text.size());
        return true;
    }

    std::string_view m_text;
    std::vector<JsonDocument::Node>& m_nodes;
    std::size_t m_count;
    std::size_t m_next = 0;
    std::size_t m_pos = 0;
};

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

JsonDocument::JsonDocument(std::string_view text, std::string file_label, const JsonLimits& limits)
    : m_text(text), m_file(std::move(file_label)) {
    TreeBuilder builder(*this, limits);
    const bool ok = nlohmann::json::sax_parse(m_text, &builder);
    if (ok && builder.stop == Stop::none) {
        SpanScanner(m_text, m_nodes, m_nodes.size()).run();
        link_children();
        return;
    }
    if (builder.stop == Stop::syntax || builder.stop == Stop::overflow) {
        if (builder.stop == Stop::overflow) {
            // nlohmann reports the end of the number token; point at its start.
            const std::size_t begin = builder.error_position -
                                      std::min(builder.error_position, builder.error_token.size());
            fail(builder.error_path, begin,
                 fmt::format("expected a finite number, got {}",
                             printable(builder.error_token, 64)));
        }
        // nlohmann's position counts the characters read; the offending one is the last.
        const std::size_t at =
            std::min(builder.error_position > 0 ? builder.error_position - 1 : 0, m_text.size());
        std::size_t before = at;
        while (before > 0 && std::isspace(static_cast<unsigned char>(m_text[before - 1]))) --before;
        if (at < m_text.size() && (m_text[at] == '}' || m_text[at] == ']') && before > 0 &&
            m_text[before - 1] == ',')
            fail(builder.error_path, before - 1,
                 fmt::format("invalid JSON: trailing comma before '{}' (JSON allows none)",
                             m_text[at]));
        fail(builder.error_path, at, "invalid JSON: " + syntax_detail(builder.error_message));
    }
    // Stopped by a limit or a duplicate key: locate the value it stopped at.
    SpanScanner(m_text, m_nodes, m_nodes.size()).run();
    const Node& stopped = m_nodes[builder.stop_node];
    const std::string path = path_of(builder.stop_node);
    if (builder.stop == Stop::depth)
        fail(path, stopped.span.begin,
             fmt::format("expected arrays and objects nested at most {} deep", limits.max_depth));
    if (builder.stop == Stop::duplicate) {
        const auto [line, column] = line_column(m_nodes[builder.first_of_key].span.key.value_or(0));
        fail(path, stopped.span.key.value_or(stopped.span.begin),
             fmt::format("duplicate key '{}' (first at line {}, column {})",
                         printable(m_strings[stopped.key], 64), line, column));
    }
    const auto [line, column] = line_column(stopped.span.begin);
    throw ParseError(
        {m_file, path, line, column},
        fmt::format("expected at most {} JSON values (numbers, strings, "
                    "arrays and objects) in the file, found more: the value "
                    "limit{}",
                    limits.max_values,
                    limits.values_how_to_raise.empty() ? std::string()
                                                       : " (" + limits.values_how_to_raise + ")"),
        ErrorKind::limit);
}

std::string JsonDocument::path_of(std::uint32_t index) const {
    std::vector<std::uint32_t> chain;
    for (std::uint32_t i = index; i != none && i != 0; i = m_nodes[i].parent) chain.push_back(i);
    std::string path;
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
        const Node& n = m_nodes[*it];
        if (n.key != none) {
            path = member_path(path, m_strings[n.key]);
            continue;
        }
        // An array element: its index is the number of earlier siblings.
        std::size_t position = 0;
        for (std::uint32_t j = n.parent + 1; j < *it; ++j)
            if (m_nodes[j].parent == n.parent) ++position;
        path += fmt::format("[{}]", position);
    }
    return path;
}

void JsonDocument::link_children() {
    // Children in file order, contiguous per container: count, prefix sums, fill.
    for (const Node& n : m_nodes)
        if (n.parent != none) ++m_nodes[n.parent].count;
    std::uint32_t next = 0;
    for (Node& n : m_nodes) {
        n.first = next;
        next += n.count;
        n.count = 0;
    }
    m_children.resize(next);
    for (std::uint32_t i = 0; i < m_nodes.size(); ++i)
        if (const std::uint32_t p = m_nodes[i].parent; p != none) {
            Node& parent = m_nodes[p];
            m_children[parent.first + parent.count++] = i;
        }
}

std::pair<int, int> JsonDocument::line_column(std::size_t offset) const {
    offset = std::min(offset, m_text.size());
    int line = 1, column = 1;
    const std::size_t start =
        m_text.substr(0, 3) == "\xEF\xBB\xBF" ? std::min<std::size_t>(3, offset) : 0;
    for (std::size_t i = start; i < offset; ++i) {
        if (m_text[i] == '\n') {
            ++line;
            column = 1;
        } else if ((static_cast<unsigned char>(m_text[i]) & 0xC0) != 0x80) {
            ++column;
        }
    }
    return {line, column};
}

std::string JsonDocument::excerpt(const JsonSpan& span, std::size_t max_chars) const {
    std::string out;
    for (std::size_t i = span.begin; i < std::min(span.end, m_text.size()); ++i) {
        const bool space = std::isspace(static_cast<unsigned char>(m_text[i]));
        if (space && (out.empty() || out.back() == ' ')) continue;
        out += space ? ' ' : m_text[i];
        if (out.size() > max_chars + 4) break;
    }
    if (out.size() <= max_chars) return printable(out, out.size());
    std::size_t cut = max_chars;
    while (cut > 0 && (static_cast<unsigned char>(out[cut]) & 0xC0) == 0x80) --cut;
    return printable(out.substr(0, cut), cut) + "...";
}

void JsonDocument::fail(const std::string& json_path, std::size_t offset,
                        const std::string& detail) const {
    // A path 256 levels deep is shown by its two ends.
    SourceLocation where{m_file,
                         json_path.size() <= 200 ? json_path
                                                 : json_path.substr(0, 96) + "..." +
                                                       json_path.substr(json_path.size() - 96),
                         0, 0};
    if (offset != unknown_offset) std::tie(where.line, where.column) = line_column(offset);
    throw ParseError(std::move(where), detail);
}

// ---- JsonNode ---------------------------------------------------------------

JsonNode::JsonNode(const JsonDocument& doc) : JsonNode(doc, 0, "") {}

JsonNode::JsonNode(const JsonDocument& doc, std::uint32_t index, std::string path)
    : m_doc(&doc), m_index(index), m_path(std::move(path)) {}

namespace {
/// The member of object `n` with key `key`, or none. Linear in the members:
/// each reader looks up a fixed set of keys, so reading stays linear.
std::uint32_t member_index(const JsonDocument& doc, const JsonDocument::Node& n,
                           const std::string& key) {
    for (std::uint32_t k = 0; k < n.count; ++k) {
        const std::uint32_t c = doc.child(n, k);
        if (doc.string_at(doc.node(c).key) == key) return c;
    }
    return JsonDocument::none;
}
}  // namespace

bool JsonNode::has(const std::string& key) const {
    return is_object() && member_index(*m_doc, node(), key) != JsonDocument::none;
}

JsonNode JsonNode::at(const std::string& key) const {
    if (auto child = find(key)) return *child;
    m_doc->fail(member_path(m_path, key), span()->begin,
                fmt::format("missing required key '{}'", key));
}

std::optional<JsonNode> JsonNode::find(const std::string& key) const {
    expect_object();
    const std::uint32_t c = member_index(*m_doc, node(), key);
    if (c == JsonDocument::none) return std::nullopt;
    return JsonNode(*m_doc, c, member_path(m_path, key));
}

std::vector<JsonNode> JsonNode::elements() const {
    if (!is_array()) fail_type("an array");
    std::vector<JsonNode> out;
    out.reserve(size());
    for (std::uint32_t k = 0; k < size(); ++k)
        out.push_back(JsonNode(*m_doc, m_doc->child(node(), k), fmt::format("{}[{}]", m_path, k)));
    return out;
}

std::vector<std::pair<std::string, JsonNode>> JsonNode::members() const {
    expect_object();
    std::vector<std::pair<std::string, JsonNode>> out;
    out.reserve(size());
    for (std::uint32_t k = 0; k < size(); ++k) {
        const std::uint32_t c = m_doc->child(node(), k);
        const std::string& key = m_doc->string_at(m_doc->node(c).key);
        out.emplace_back(key, JsonNode(*m_doc, c, member_path(m_path, key)));
    }
    return out;
}

void JsonNode::fail(const std::string& detail) const {
    m_doc->fail(m_path, span()->begin, detail);
}

void JsonNode::fail_at_key(const std::string& detail) const {
    m_doc->fail(m_path, span()->key.value_or(span()->begin), detail);
}

void JsonNode::fail_type(const std::string& expected) const {
    std::string got = type_name();
    if (is_string())
        got += " " + found();
    else if (!is_object() && !is_array())
        got = found();
    fail(fmt::format("expected {}, got {}", expected, got));
}

void JsonNode::expect_object() const {
    if (!is_object()) fail_type("an object");
}

void JsonNode::expect_keys(
    const std::vector<std::string>& allowed,
    const std::function<std::optional<std::string>(const std::string&)>& explain) const {
    expect_object();
    for (std::uint32_t k = 0; k < size(); ++k) {
        const std::uint32_t c = m_doc->child(node(), k);
        const std::string& key = m_doc->string_at(m_doc->node(c).key);
        if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
        const JsonNode child(*m_doc, c, member_path(m_path, key));
        if (explain)
            if (auto note = explain(key)) child.fail_at_key(*note);
        child.fail_at_key(fmt::format("unknown key '{}'; did you mean '{}'?", printable(key, 64),
                                      nearest(key.substr(0, 256), allowed)));
    }
}

double JsonNode::number(const Bound& bound) const {
    if (!is_number()) fail_type("a number");
    const double v = node().number;
    if (!std::isfinite(v)) fail("expected a finite number, got " + found());
    if (!bound.contains(v))
        fail(fmt::format("expected a number {}, got {}", bound.text(), found()));
    return v;
}

int JsonNode::integer(int lo, int hi) const {
    if (!is_number()) fail_type("an integer");
    const double v = number();
    const bool too_big = v > hi && hi == INT_MAX;
    const std::string range =
        hi == INT_MAX && !too_big ? fmt::format(">= {}", lo) : fmt::format("in [{}, {}]", lo, hi);
    if (v != std::floor(v) || v < lo || v > hi)
        fail(fmt::format("expected an integer {}, got {}", range, found()));
    return static_cast<int>(v);
}

bool JsonNode::boolean() const {
    if (type() != JsonType::boolean) fail_type("true or false");
    return node().boolean;
}

std::string JsonNode::string() const {
    if (!is_string()) fail_type("a string");
    return m_doc->string_at(node().text);
}

std::string JsonNode::one_of(const std::vector<std::string>& allowed) const {
    std::string list;
    for (const std::string& a : allowed) list += (list.empty() ? "\"" : ", \"") + a + "\"";
    if (!is_string()) fail_type("one of " + list);
    const std::string& s = m_doc->string_at(node().text);
    if (std::find(allowed.begin(), allowed.end(), s) != allowed.end()) return s;
    std::string detail = fmt::format("expected one of {}, got {}", list, found());
    const std::string near = nearest(s.substr(0, 256), allowed);
    if (edit_distance(s.substr(0, 256), near) <= 2)
        detail += fmt::format("; did you mean \"{}\"?", near);
    fail(detail);
}

Vec3 JsonNode::vec3(const Bound& bound) const {
    const std::string expected = "an array of 3 numbers";
    if (!is_array()) fail_type(expected);
    if (size() != 3) fail(fmt::format("expected {}, got an array of {}", expected, size()));
    const std::vector<JsonNode> e = elements();
    return Vec3(e[0].number(bound), e[1].number(bound), e[2].number(bound));
}

Vec3 JsonNode::nonzero_vec3() const {
    const Vec3 v = vec3();
    if (!(v.stableNorm() > 0)) fail("expected a non-zero vector, got " + found());
    return v;
}

std::string JsonNode::found() const {
    return m_doc->excerpt(*span());
}

std::string JsonNode::type_name() const {
    switch (type()) {
        case JsonType::null:
            return "null";
        case JsonType::boolean:
            return "a boolean";
        case JsonType::string:
            return "a string";
        case JsonType::array:
            return "an array";
        case JsonType::object:
            return "an object";
        case JsonType::number:
            break;
    }
    return "a number";
}

// ---- helpers ------------------------------------------------------------------

std::string member_path(const std::string& parent, const std::string& key) {
    const bool plain =
        !key.empty() && key.size() <= 64 && std::all_of(key.begin(), key.end(), [](char c) {
            return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
        });
    if (!plain) {
        // Escaped as JSON, shortened: the key comes from the file.
        const std::string shown = key.size() > 64 ? key.substr(0, 64) : key;
        std::string quoted =
            nlohmann::json(shown).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
        if (shown.size() < key.size()) quoted.insert(quoted.size() - 1, "...");
        return parent + "[" + quoted + "]";
    }
    return parent.empty() ? key : parent + "." + key;
}

}  // namespace shadecheck::scene
