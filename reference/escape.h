#pragma once
/// Text from outside (a renderer's stderr, a file name) made safe to print:
/// control bytes cannot move the cursor, clear the screen or retitle the
/// terminal once they are shown as escapes.
#include <string>
#include <string_view>

namespace shadecheck::reference {

/// `text` with every C0 control byte (0x00–0x1F, so also tab, CR and LF),
/// DEL (0x7F), C1 control (U+0080–U+009F) and byte that is not part of valid
/// UTF-8 written as \xNN; other UTF-8 is kept, so are backslashes.
std::string escape_control_bytes(std::string_view text);

}  // namespace shadecheck::reference
