#pragma once
// A strict little XML reader for the JUnit check: elements, attributes
// (quoted, entity-decoded), text and the XML declaration; anything else —
// unbalanced tags, unquoted or duplicate attributes, stray '<' or '&' — throws.
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace shadecheck::test {

struct XmlNode {
    std::string name;
    std::map<std::string, std::string> attributes;
    std::vector<XmlNode> children;
    std::string text;
};

namespace xml_detail {

struct Reader {
    const std::string& s;
    std::size_t i = 0;

    [[noreturn]] void fail(const std::string& why) const {
        throw std::runtime_error("XML: " + why + " at offset " + std::to_string(i));
    }
    void skip_space() {
        while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    }
    std::string name() {
        const std::size_t start = i;
        while (i < s.size() && (std::isalnum(static_cast<unsigned char>(s[i])) || s[i] == '_' ||
                                s[i] == '-' || s[i] == ':' || s[i] == '.'))
            ++i;
        if (i == start) fail("expected a name");
        return s.substr(start, i - start);
    }
    std::string decode(const std::string& raw) const {
        std::string out;
        for (std::size_t k = 0; k < raw.size(); ++k) {
            if (raw[k] == '<') throw std::runtime_error("XML: '<' in text or attribute");
            if (raw[k] != '&') {
                out += raw[k];
                continue;
            }
            const auto semi = raw.find(';', k);
            if (semi == std::string::npos) throw std::runtime_error("XML: unterminated entity");
            const std::string e = raw.substr(k + 1, semi - k - 1);
            if (e == "amp")
                out += '&';
            else if (e == "lt")
                out += '<';
            else if (e == "gt")
                out += '>';
            else if (e == "quot")
                out += '"';
            else if (e == "apos")
                out += '\'';
            else
                throw std::runtime_error("XML: unknown entity &" + e + ";");
            k = semi;
        }
        return out;
    }
    XmlNode element() {
        if (s[i] != '<') fail("expected '<'");
        ++i;
        XmlNode n;
        n.name = name();
        for (;;) {
            skip_space();
            if (i >= s.size()) fail("unterminated tag");
            if (s.compare(i, 2, "/>") == 0) {
                i += 2;
                return n;
            }
            if (s[i] == '>') {
                ++i;
                break;
            }
            const std::string key = name();
            skip_space();
            if (i >= s.size() || s[i] != '=') fail("expected '=' after attribute " + key);
            ++i;
            skip_space();
            if (i >= s.size() || (s[i] != '"' && s[i] != '\'')) fail("unquoted attribute " + key);
            const char q = s[i++];
            const auto end = s.find(q, i);
            if (end == std::string::npos) fail("unterminated attribute " + key);
            if (!n.attributes.emplace(key, decode(s.substr(i, end - i))).second)
                fail("duplicate attribute " + key);
            i = end + 1;
        }
        for (;;) {
            const auto lt = s.find('<', i);
            if (lt == std::string::npos) fail("unterminated element " + n.name);
            n.text += decode(s.substr(i, lt - i));
            i = lt;
            if (s.compare(i, 2, "</") == 0) {
                i += 2;
                if (name() != n.name) fail("mismatched end tag for " + n.name);
                skip_space();
                if (i >= s.size() || s[i] != '>') fail("expected '>'");
                ++i;
                return n;
            }
            n.children.push_back(element());
        }
    }
};

}  // namespace xml_detail

/// Parses a whole document (an optional <?xml …?> declaration, one root).
inline XmlNode parse_xml(const std::string& text) {
    xml_detail::Reader r{text};
    r.skip_space();
    if (text.compare(r.i, 5, "<?xml") == 0) {
        const auto end = text.find("?>", r.i);
        if (end == std::string::npos) r.fail("unterminated declaration");
        r.i = end + 2;
    }
    r.skip_space();
    XmlNode root = r.element();
    r.skip_space();
    if (r.i != text.size()) r.fail("content after the root element");
    return root;
}

}  // namespace shadecheck::test
