#pragma once
/// JSON with source positions, so that every message about a scene file can
/// point at the offending value: nlohmann's SAX parser checks the syntax and
/// builds a compact tree, a scanner then records the byte span of every value,
/// and JsonNode reads values with checks that throw ParseError.
#include <climits>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "scene/math.h"
#include "util/suggest.h"

namespace shadecheck::scene {

enum class JsonType : std::uint8_t { null, boolean, number, string, array, object };

/// Where one value sits in the source text (byte offsets, end exclusive).
struct JsonSpan {
    std::size_t begin = 0;
    std::size_t end = 0;
    std::optional<std::size_t> key;  ///< opening quote of its key, for object members
};

/// A numeric condition and how messages phrase it ("> 0", "in [0, 1]").
struct Bound {
    double lo = -1e308, hi = 1e308;
    bool lo_open = false, hi_open = false;
    bool contains(double v) const;
    std::string text() const;  ///< "> 0", ">= 0", "in (0, 180)", ...
};
inline constexpr Bound any_number{};
inline constexpr Bound positive{0, 1e308, true, false};
inline constexpr Bound non_negative{0, 1e308, false, false};
inline constexpr Bound unit_interval{0, 1, false, false};

/// Limits checked while the text is parsed, before the work they guard.
struct JsonLimits {
    std::size_t max_depth = 256;         ///< arrays and objects open at once
    std::size_t max_values = 2'000'000;  ///< values of every kind in the file
    std::string values_how_to_raise;     ///< e.g. "raise it with --max-scene-values"
};

/// A parsed document with the span of every value, in time and memory linear
/// in the text: nlohmann's SAX lexer checks the syntax and a compact tree
/// (one node per value, children in file order) is built as it goes, the
/// depth and value limits checked at each value. Throws ParseError at the
/// line:column of a syntax error, a number that overflows to infinity, a
/// duplicate key or nesting deeper than max_depth; Error (kind limit) past
/// max_values. The text must outlive the document.
class JsonDocument {
  public:
    struct Node {
        JsonType type = JsonType::null;
        bool boolean = false;
        double number = 0;
        std::uint32_t text = none;    ///< string value: index into m_strings
        std::uint32_t key = none;     ///< object member: its key, index into m_strings
        std::uint32_t parent = none;  ///< while parsing
        std::uint32_t first = 0;      ///< arrays, objects: first child in m_children
        std::uint32_t count = 0;      ///< arrays, objects: number of children
        JsonSpan span;
    };
    static constexpr std::uint32_t none = UINT32_MAX;

    JsonDocument(std::string_view text, std::string file_label, const JsonLimits& limits = {});

    const std::string& file_label() const { return m_file; }
    const Node& node(std::uint32_t index) const { return m_nodes[index]; }
    std::uint32_t child(const Node& n, std::uint32_t k) const { return m_children[n.first + k]; }
    const std::string& string_at(std::uint32_t index) const { return m_strings[index]; }
    /// 1-based line and column (counted in UTF-8 code points) of a byte offset.
    std::pair<int, int> line_column(std::size_t offset) const;
    /// Source text of a span, whitespace runs collapsed, shortened past max_chars,
    /// control bytes escaped.
    std::string excerpt(const JsonSpan& span, std::size_t max_chars = 48) const;
    /// Throws ParseError{file, json_path, line:column of offset}.
    [[noreturn]] void fail(const std::string& json_path, std::size_t offset,
                           const std::string& detail) const;

  private:
    friend class TreeBuilder;
    void link_children();
    std::string path_of(std::uint32_t index) const;
    std::string_view m_text;
    std::string m_file;
    std::vector<Node> m_nodes;
    std::vector<std::uint32_t> m_children;
    std::vector<std::string> m_strings;
};

/// One value of a JsonDocument with its display path ("objects[2].radius").
/// Readers check type and range and throw ParseError located at the value
/// ("expected a number > 0, got -1"); a missing key is located at the
/// enclosing object, an unknown key at the key.
class JsonNode {
  public:
    explicit JsonNode(const JsonDocument& doc);  ///< the root

    JsonType type() const { return m_doc->node(m_index).type; }
    bool is_number() const { return type() == JsonType::number; }
    bool is_array() const { return type() == JsonType::array; }
    bool is_object() const { return type() == JsonType::object; }
    bool is_string() const { return type() == JsonType::string; }
    const std::string& path() const { return m_path; }
    bool has(const std::string& key) const;
    /// A member that must exist (throws "missing required key").
    JsonNode at(const std::string& key) const;
    std::optional<JsonNode> find(const std::string& key) const;
    /// Elements of an array (throws unless the value is one).
    std::vector<JsonNode> elements() const;
    /// Members of an object in file order (throws unless the value is one).
    std::vector<std::pair<std::string, JsonNode>> members() const;

    [[noreturn]] void fail(const std::string& detail) const;         ///< at the value
    [[noreturn]] void fail_at_key(const std::string& detail) const;  ///< at its key

    /// Throws unless the value is an object whose keys are all in `allowed`.
    /// For an unknown key, `explain` may say why (e.g. it belongs to another
    /// shape); otherwise the nearest allowed key is suggested.
    void expect_keys(
        const std::vector<std::string>& allowed,
        const std::function<std::optional<std::string>(const std::string&)>& explain = {}) const;
    void expect_object() const;

    double number(const Bound& bound = any_number) const;  ///< finite, within bound
    /// An integral number (3 and 3.0 alike) in [lo, hi].
    int integer(int lo, int hi) const;
    bool boolean() const;
    std::string string() const;
    /// One of `allowed`, or throws listing them.
    std::string one_of(const std::vector<std::string>& allowed) const;
    /// An array of three numbers, each within bound (errors at the element).
    Vec3 vec3(const Bound& bound = any_number) const;
    /// A vec3 that must not be zero ("expected a non-zero vector").
    Vec3 nonzero_vec3() const;

    /// What a message says was found: the source text, or "a string \"x\"", "an object".
    std::string found() const;
    /// Which type the value has: "a number", "a string", "an array", ...
    std::string type_name() const;

  private:
    JsonNode(const JsonDocument& doc, std::uint32_t index, std::string path);
    const JsonDocument::Node& node() const { return m_doc->node(m_index); }
    const JsonSpan* span() const { return &node().span; }
    std::size_t size() const { return node().count; }
    [[noreturn]] void fail_type(const std::string& expected) const;

    const JsonDocument* m_doc;
    std::uint32_t m_index;
    std::string m_path;
};

/// `parent.key`, or `parent["key"]` when the key is not a plain identifier.
std::string member_path(const std::string& parent, const std::string& key);

}  // namespace shadecheck::scene
