#pragma once
/// The JavaScript and CSS of compare's HTML report, from the files beside
/// this header (compare/web/*.js, *.css), embedded at build time.

namespace shadecheck::compare::web {

const char* health_script();  ///< health.js (html_health_script(), reports.h)
const char* viewer_script();  ///< viewer.js: zoom, pan and A/B flip
const char* report_style();   ///< report.css

}  // namespace shadecheck::compare::web
