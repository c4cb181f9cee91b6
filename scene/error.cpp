#include "scene/error.h"

#include <fmt/format.h>

namespace shadecheck {

namespace {
std::string format_parse_error(const SourceLocation& w, const std::string& detail) {
    std::string where = w.file.empty() ? std::string("<scene>") : w.file;
    if (w.line > 0)
        where +=
            w.column > 0 ? fmt::format(":{}:{}", w.line, w.column) : fmt::format(":{}", w.line);
    if (w.json_path.empty()) return fmt::format("{}: {}", where, detail);
    return fmt::format("{}: {}: {}", where, w.json_path, detail);
}
}  // namespace

ParseError::ParseError(SourceLocation where, const std::string& detail, ErrorKind kind)
    : Error(kind, format_parse_error(where, detail)), m_where(std::move(where)), m_detail(detail) {}

}  // namespace shadecheck
