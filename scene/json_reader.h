#pragma once
/// JSON with source positions, so that every message about a scene file can
/// point at the offending value: nlohmann::json parses (and reports syntax
/// errors), a scanner then records the byte span of every value by JSON
/// pointer, and JsonNode reads values with checks that throw ParseError.
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "scene/math.h"
#include "util/suggest.h"

namespace shadecheck::scene {

/// Object members keep file order, so "first unknown key" means first in the file.
using Json = nlohmann::ordered_json;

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

/// A parsed document with the span of every value. Throws ParseError at the
/// line:column of a syntax error, a number that overflows to infinity, a
/// duplicate key or nesting deeper than max_depth.
class JsonDocument {
  public:
    static constexpr int max_depth = 256;
    JsonDocument(std::string text, std::string file_label);

    const Json& root() const { return m_root; }
    const std::string& file_label() const { return m_file; }
    /// The span of the value at a JSON pointer ("" is the root); nullptr if absent.
    const JsonSpan* span(const std::string& pointer) const;
    /// 1-based line and column (counted in UTF-8 code points) of a byte offset.
    std::pair<int, int> line_column(std::size_t offset) const;
    /// Source text of a span, whitespace runs collapsed, shortened past max_chars.
    std::string excerpt(const JsonSpan& span, std::size_t max_chars = 48) const;
    /// Throws ParseError{file, json_path, line:column of offset}.
    [[noreturn]] void fail(const std::string& json_path, std::size_t offset,
                           const std::string& detail) const;

  private:
    void parse_with_nlohmann();
    std::string m_text;
    std::string m_file;
    Json m_root;
    std::vector<std::size_t> m_line_starts;
    std::unordered_map<std::string, JsonSpan> m_spans;
};

/// One value of a JsonDocument with its display path ("objects[2].radius").
/// Readers check type and range and throw ParseError located at the value
/// ("expected a number > 0, got -1"); a missing key is located at the
/// enclosing object, an unknown key at the key.
class JsonNode {
  public:
    explicit JsonNode(const JsonDocument& doc);  ///< the root

    const Json& value() const { return *m_value; }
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
    JsonNode(const JsonDocument& doc, const Json& value, std::string path, std::string pointer);
    const JsonSpan* span() const { return m_doc->span(m_pointer); }
    [[noreturn]] void fail_type(const std::string& expected) const;

    const JsonDocument* m_doc;
    const Json* m_value;
    std::string m_path;
    std::string m_pointer;
};

/// `parent.key`, or `parent["key"]` when the key is not a plain identifier.
std::string member_path(const std::string& parent, const std::string& key);

}  // namespace shadecheck::scene
