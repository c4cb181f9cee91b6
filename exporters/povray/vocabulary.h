#pragma once
/// The closed vocabulary of the SDL this exporter writes, and a check that a
/// text uses nothing else. POV-Ray 3.7.0.10 does not enforce povray.conf's
/// [File I/O Security] (docs/povray.md, "Security"), so this check is what
/// keeps an SDL text from reading or writing files: no string literal, no
/// directive but #version/#declare/#ifndef/#if/#else/#end, no keyword outside
/// the list, identifiers only SC_*.
#include <optional>
#include <string>

namespace shadecheck::exporters::povray {

/// The first token of `sdl` (outside `//` comments) that the exporter never
/// writes, with its line number ("line 12: 'fopen'"), or nothing if the
/// text keeps to the vocabulary.
std::optional<std::string> foreign_token(const std::string& sdl);

}  // namespace shadecheck::exporters::povray
