#pragma once
/// Escaping for every text shadecheck writes into a format: HTML, XML, and a
/// terminal. Each output writer escapes at this one place.
#include <string>
#include <string_view>

namespace shadecheck {

/// Text for HTML element content and quoted attributes: & < > " ' escaped.
std::string html_escape(std::string_view s);

/// Text for XML content and attributes: & < > " ' escaped, and the control
/// characters XML 1.0 forbids dropped (tab and newline kept).
std::string xml_escape(std::string_view s);

/// Text from outside (a renderer's output, a file name) made safe to print on
/// one terminal line: control bytes and DEL as \xNN, a newline as "\n", bytes
/// that are not valid UTF-8 as \xNN. At most `max_bytes` of input are shown,
/// then "…".
std::string printable(std::string_view s, std::size_t max_bytes = 400);

}  // namespace shadecheck
