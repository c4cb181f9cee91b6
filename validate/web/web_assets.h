#pragma once
/// The CSS and JavaScript of validate's pages (validate/web/), embedded at
/// build time. Their health script is compare's (compare/reports.h).

namespace shadecheck::validate::web {

const char* report_style();   ///< report.css
const char* report_script();  ///< report.js: the verdict filter of index.html

}  // namespace shadecheck::validate::web
