#pragma once
/// Failures of a comparison that are not a verdict: the inputs cannot be
/// compared. Each kind carries the exit code `shadecheck compare` returns.
#include <stdexcept>
#include <string>

namespace shadecheck::compare {

enum class ErrorKind {
    mismatch = 3,  ///< sizes, channels or data windows differ (never padded)
    io = 4,        ///< a file cannot be read or written, or an input is unusable
};

/// One line that says what was expected, what was found, and where.
class Error : public std::runtime_error {
public:
    Error(ErrorKind kind, const std::string& message);
    ErrorKind kind() const { return m_kind; }
    int exit_code() const { return static_cast<int>(m_kind); }

private:
    ErrorKind m_kind;
};

}  // namespace shadecheck::compare
