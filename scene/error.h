#pragma once
#include <string>

#include "util/error.h"

namespace shadecheck {

/// Where in a scene file something went wrong. line/column are 1-based, 0 when unknown.
struct SourceLocation {
    std::string file;
    std::string json_path;  ///< e.g. "objects[2].radius"; empty for the whole file
    int line = 0;
    int column = 0;
};

/// A scene file that does not follow docs/scene-format.md, or reaches a limit
/// (kind limit). what() is "file:line:column: json.path: detail".
class ParseError : public Error {
  public:
    ParseError(SourceLocation where, const std::string& detail, ErrorKind kind = ErrorKind::input);
    const SourceLocation& where() const { return m_where; }
    const std::string& detail() const { return m_detail; }

  private:
    SourceLocation m_where;
    std::string m_detail;
};

}  // namespace shadecheck
