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

/// Text from outside (a renderer's stderr, a file name, a key in a scene)
/// made safe to print on one terminal line: every C0 control byte (0x00–0x1F,
/// so also tab, CR and LF), DEL (0x7F), C1 control (U+0080–U+009F, such as
/// CSI) and byte that is not part of valid UTF-8 written as \xNN; other UTF-8
/// is kept, so are backslashes. Control bytes cannot then move the cursor,
/// clear the screen or retitle the terminal.
std::string escape_control_bytes(std::string_view text);

/// escape_control_bytes of at most the first `max_bytes` bytes, then "…" if
/// the text was longer.
std::string printable(std::string_view s, std::size_t max_bytes = 400);

}  // namespace shadecheck
