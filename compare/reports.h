#pragma once
/// Reports of comparisons: a text summary (stdout), JSON (one comparison),
/// a self-contained HTML folder (one comparison), JUnit XML (many).
#include <filesystem>
#include <string>
#include <vector>

#include "compare/compare.h"
#include "util/escape.h"

namespace shadecheck::compare {

/// idiff-like lines: inputs, per-mask metrics, findings, warnings, failed and
/// warned checks, and the verdict ("PASS", "WARNING", "FAILURE") last.
std::string text_summary(const CompareResult& result);

/// The default output, about as short as idiff's: the inputs and size; the
/// mean, RMS and PSNR of mask all; the worst value with both images' values;
/// the pixels over the fail and warn thresholds of each gated mask; findings,
/// warnings, every check that did not pass; the verdict last.
std::string text_brief(const CompareResult& result);

/// Every metric, threshold, check and the verdict; schema "shadecheck-compare/1".
/// Infinite numbers (PSNR of identical images, unset limits) are the string "inf".
std::string to_json(const CompareResult& result);
void write_json(const std::filesystem::path& file, const CompareResult& result);

/// The script every shadecheck HTML page installs first in <head>: it records
/// the page's health in the DOM for headless tests — data-errors="n" on
/// <html> (script errors, images that failed, console.error/warn, listed in
/// <pre id="errors">) and, once loaded, data-images-loaded="k/n".
const char* html_health_script();

/// Writes DIR/index.html with a.png, b.png (preview display transform of
/// error_maps.h), abs.png, signed.png, flip.png and result.json beside it.
/// Works from file:// with no server: images are referenced relatively.
void write_html(const std::filesystem::path& dir, const CompareResult& result, const Image& a,
                const Image& b, double scale);

/// One <testcase>. WARNING passes (JUnit has no warning) with the warnings in
/// <system-out>; FAILURE is a <failure>; an input that could not be compared
/// is an <error>.
struct JunitCase {
    enum class Status { pass, warn, fail, error };
    std::string classname, name;
    double seconds = 0.0;
    Status status = Status::pass;
    std::string message;  ///< one line: the first failing check, or the error
    std::string details;  ///< the text summary
};
JunitCase junit_case(const CompareResult& result, const std::string& classname,
                     const std::string& name);
JunitCase junit_error_case(const std::string& classname, const std::string& name,
                           const std::string& message);
/// One <testsuite> holding every case, inside <testsuites>.
std::string junit_xml(const std::string& suite, const std::vector<JunitCase>& cases);
void write_junit(const std::filesystem::path& file, const std::string& suite,
                 const std::vector<JunitCase>& cases);

}  // namespace shadecheck::compare
