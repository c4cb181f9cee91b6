#include "scene/error.h"

namespace shadecheck {

namespace {
std::string format_parse_error(const SourceLocation& w, const std::string& detail) {
    std::string s = w.file.empty() ? std::string("<scene>") : w.file;
    if (w.line > 0) {
        s += ":" + std::to_string(w.line);
        if (w.column > 0) s += ":" + std::to_string(w.column);
    }
    s += ": ";
    if (!w.json_path.empty()) s += w.json_path + ": ";
    return s + detail;
}
}  // namespace

ParseError::ParseError(SourceLocation where, const std::string& detail)
    : Error(format_parse_error(where, detail)), m_where(std::move(where)), m_detail(detail) {}

}  // namespace shadecheck
