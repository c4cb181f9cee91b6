#pragma once
/// The optional time limit of a native render (`--time-limit`), checked
/// cooperatively: at the start of each block of rows or tile that is shaded
/// and after each set-up step, never per pixel.
#include <fmt/format.h>

#include <chrono>
#include <optional>

#include "scene/error.h"

namespace shadecheck::renderer {

class Deadline {
  public:
    using Clock = std::chrono::steady_clock;

    /// `limit` in seconds from `start`; none: never expires.
    Deadline(Clock::time_point start, std::optional<double> limit)
        : m_start(start), m_limit(limit) {}

    /// Throws Error when the limit has passed, naming the limit and the flag
    /// that raises it.
    void check() const {
        if (!m_limit) return;
        const double elapsed = std::chrono::duration<double>(Clock::now() - m_start).count();
        if (elapsed > *m_limit)
            throw Error(fmt::format(
                "render: time limit exceeded: expected the render to finish within {:g} s, it was "
                "still running after {:.3g} s (raise the limit with --time-limit SECONDS)",
                *m_limit, elapsed));
    }

  private:
    Clock::time_point m_start;
    std::optional<double> m_limit;
};

}  // namespace shadecheck::renderer
