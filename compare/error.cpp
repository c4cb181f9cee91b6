#include "compare/error.h"

namespace shadecheck::compare {

Error::Error(ErrorKind kind, const std::string& message)
    : std::runtime_error(message), m_kind(kind) {}

}  // namespace shadecheck::compare
