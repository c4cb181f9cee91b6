#pragma once
/// Pass/warn/fail gates, idiff-like, evaluated per mask. Unlike idiff, every
/// test is always evaluated: warnings are reported even when nothing fails,
/// and a failure never hides a warning.
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "compare/metrics.h"

namespace shadecheck::compare {

struct CompareResult;

enum class Verdict { pass = 0, warn = 1, fail = 2 };  ///< also the exit codes
std::string to_string(Verdict v);                     ///< "PASS", "WARNING", "FAILURE"

/// One mask's thresholds. A value "exceeds" T when |b − a| > T and, if the
/// relative limit R > 0, also |b − a| / max(|a|, floor) > R. The mask fails
/// when more than fail_percent % of its pixels have an exceeding value, when
/// the maximum absolute error exceeds hard_fail, or when the mean FLIP
/// exceeds fail_flip (if set); likewise for warn. Defaults are idiff's.
struct Gate {
    static constexpr double off = std::numeric_limits<double>::infinity();
    double fail = 1e-6, warn = 1e-6;
    double fail_percent = 0.0, warn_percent = 0.0;
    double hard_fail = off, hard_warn = off;
    double fail_relative = 0.0, warn_relative = 0.0;
    double fail_flip = off, warn_flip = off;
    /// idiff's -allowfailures N: when at most N pixels exceed `fail`, the
    /// fail and hard-fail tests pass, however far those pixels are off
    /// (0: not used). The warn tests are still made.
    double allow_failures = 0.0;
};

/// Gates by mask name. "all" (the whole compared region) is set by the
/// command-line flags; other masks by --mask-gate.
struct GateSet {
    std::map<std::string, Gate> masks{{"all", Gate{}}};
    bool allow_nonfinite = false;  ///< otherwise any NaN/Inf pixel in the region fails
};

/// Parses one gate value for KEY (a --mask-gate key, which is also the global
/// flag's name without "--"). A gate that can never fail is refused, since it
/// would pass anything silently:
/// - NaN is refused for every key (no value is ever over a NaN threshold);
/// - `inf` and `off` switch a test off only where off is +inf: hard-fail,
///   hard-warn, fail-flip, warn-flip;
/// - allow-failures is a whole number of pixels (finite; `off` is 0);
/// - for fail-relative and warn-relative, `off` is 0 (the relative test is not
///   made) and `inf` is refused;
/// - for fail, warn, fail-percent and warn-percent, only finite values;
/// - every value is ≥ 0, and a percentage is at most 100.
/// Throws std::invalid_argument saying what was expected and what was found
/// (the caller adds where: the flag or the --mask-gate spec).
double parse_gate_value(const std::string& key, const std::string& text);

/// Applies "MASK:KEY=VALUE[,KEY=VALUE...]", e.g. "interior:fail=1e-5,fail-percent=0".
/// Keys: fail warn fail-percent warn-percent hard-fail hard-warn fail-relative
/// warn-relative fail-flip warn-flip allow-failures; values as parse_gate_value(). A mask's
/// gate starts as a copy of the "all" gate, so apply the global flags first.
/// Throws std::invalid_argument with a message naming the bad part.
void apply_gate_spec(GateSet& gates, const std::string& spec);

/// The percentage-over requests a gate needs (fail and warn thresholds).
std::vector<OverRequest> over_requests(const Gate& gate);

struct Check {
    /// test: "fail", "warn", "hard-fail", "fail-flip", "nonfinite", "mask" (the
    /// mask is unavailable or compared no pixels), "gate" (a NaN threshold)
    std::string mask, test;
    Verdict outcome = Verdict::pass;
    double value = 0.0, limit = 0.0;
    std::string message;
};

struct Evaluation {
    Verdict verdict = Verdict::pass;
    std::vector<Check> checks;  ///< every test that was evaluated, passed or not
};

/// Every gate's tests on its mask. A gate never passes by default: a gate on a
/// mask that is unavailable, or that compared no pixels (empty, or no pixel
/// finite in both images), fails; so does a gate holding a NaN threshold.
Evaluation evaluate(const CompareResult& result, const GateSet& gates);

}  // namespace shadecheck::compare
