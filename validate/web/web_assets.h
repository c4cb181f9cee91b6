#pragma once
/// The CSS of validate's pages (validate/web/report.css), embedded at build
/// time. Their script is compare's health script (compare/reports.h).

namespace shadecheck::validate::web {

const char* report_style();  ///< report.css

}  // namespace shadecheck::validate::web
