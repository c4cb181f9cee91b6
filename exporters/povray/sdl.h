#pragma once
/// Writing POV-Ray scene description language (SDL) text: numbers that
/// round-trip, vectors, matrices, and comment text that no scene string can
/// turn into SDL.
#include <string>
#include <string_view>

#include "scene/math.h"

namespace shadecheck::exporters::povray {

/// The shortest decimal that reads back as the same double (what %.17g
/// guarantees, without its trailing noise: 0.1 is written "0.1").
/// Throws Error for NaN or infinity, which SDL cannot hold.
std::string num(double v);

/// "<x, y, z>".
std::string vec(const Vec3& v);

/// "rgb <r, g, b>".
std::string rgb(const Color& c);

/// "matrix <...>": POV-Ray's 4×3 row-vector form of an affine map, i.e. the
/// images of the X, Y, Z axes (the columns of the linear part) and then the
/// translation. Applied to the object as P' = A·P + t.
std::string matrix(const Affine& world_from_object);

/// Text safe inside a `//` comment: every character outside
/// [A-Za-z0-9 _.,:+=()\[\]-] becomes '_' (so no newline, control character,
/// quote, '#', '/', '*', '{' or '}' survives), then cut to `max_length`
/// characters with "..." marking the cut.
std::string comment_text(std::string_view text, std::size_t max_length = 80);

/// Our own text (never a scene string) made safe for one `//` comment line:
/// control characters and anything outside printable ASCII become ' '.
std::string comment_line(std::string_view text);

/// True if `name` can be used as a POV-Ray identifier we generate: it starts
/// with "SC_" and holds only [A-Za-z0-9_]. (Identifiers never come from a scene.)
bool is_generated_identifier(std::string_view name);

}  // namespace shadecheck::exporters::povray
