#pragma once
/// The one error type of shadecheck. Every part throws it for a failure that
/// is not a bug: bad input, I/O, a limit reached, a renderer that cannot run.
/// The message is one line that says what, where and why; the kind decides
/// the exit code (cli/main.cpp, docs/cli.md).
#include <stdexcept>
#include <string>

namespace shadecheck {

enum class ErrorKind {
    input,  ///< a file or argument that does not follow its format (exit 1)
    io,     ///< a file cannot be read or written (exit 1; `compare`: 4)
    limit,  ///< a documented limit was reached; the message names it and how to raise it (exit 1)
    mismatch,  ///< two images cannot be compared: sizes, channels, windows (exit 1; `compare`: 3)
    renderer,  ///< an outside renderer is missing, failed or wrote unusable output (exit 1)
};

class Error : public std::runtime_error {
  public:
    explicit Error(const std::string& message) : Error(ErrorKind::input, message) {}
    Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), m_kind(kind) {}
    ErrorKind kind() const { return m_kind; }

  private:
    ErrorKind m_kind;
};

}  // namespace shadecheck
