#pragma once
/// A user's renderer given as a command (docs/your-renderer.md, "The
/// protocol"): COMMAND is split into words as a POSIX shell splits them, but
/// never run through a shell; the placeholders {scene}, {out}, {width},
/// {height} and {dir} are replaced inside any word; the program runs like
/// the other references (reference/process.h: its own process group, a
/// timeout, an address-space limit, output captured to files) in a fresh
/// scratch folder, and its OpenEXR is read back and checked.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "reference/linear_image.h"
#include "scene/scene.h"

namespace shadecheck::reference {

/// Splits `command` into words: blanks (space, tab, newline) separate words;
/// 'single quotes' keep everything literally; "double quotes" keep everything
/// but \" \\ \$ \` (the backslash dropped) and backslash-newline (removed);
/// outside quotes a backslash keeps the next character literally
/// (backslash-newline is removed). An unquoted | & ; < > $ ` ( ) is refused:
/// the command is not run through a shell. Throws Error (input) naming the
/// character and its position, or the unterminated quote.
std::vector<std::string> split_command(const std::string& command);

/// The values of the placeholders.
struct Placeholders {
    std::string scene, out, dir;
    int width = 0, height = 0;
};

/// The names of the placeholders a word uses ("out", "scene", ...), in order.
/// `{{` and `}}` are literal braces. Throws Error (input) naming any other
/// `{...}`, an unmatched `{` or a lone `}`.
std::vector<std::string> placeholders_in(const std::string& word);

/// `word` with every placeholder replaced and `{{`, `}}` made single braces.
/// Throws as placeholders_in.
std::string substitute(const std::string& word, const Placeholders& values);

/// A checked command: its text and its words.
struct RenderCommand {
    std::string text;
    std::vector<std::string> words;
};

/// split_command, then the placeholders of every word checked, and {out}
/// required somewhere (the renderer must be told where to write). Throws
/// Error (input) naming the command and why.
RenderCommand parse_render_command(const std::string& text);

/// The program, the first word: with a `/` a path (relative to the current
/// folder), else searched on $PATH. Throws Error (renderer) naming it when it
/// is not found or not an executable file.
std::filesystem::path resolve_program(const RenderCommand& command);

struct CommandOptions {
    std::string name = "renderer";  ///< in messages: "renderer NAME"
    double timeout_seconds = 600;
    unsigned long long memory_limit_bytes = 8ull << 30;  ///< RLIMIT_AS, as the GL worker's
    std::filesystem::path scratch_parent;                ///< empty: the system temporary folder
    bool keep_scratch = false;
};

struct CommandResult {
    LinearImage image;
    std::optional<std::vector<float>> object_id;  ///< when the file had `objectId`
    std::filesystem::path program;
    double seconds = 0;             ///< the process, wall
    std::filesystem::path scratch;  ///< the scratch folder (gone unless kept)
    std::vector<std::string> argv;  ///< the words after substitution
};

/// The most bytes {out} may hold: 20 per pixel plus 1 MiB.
std::size_t max_command_output_bytes(int width, int height);

/// The text of `s`'s scene file, changed where `s` differs from it (the
/// image size, mesh shading, material highlights) and with relative file
/// paths made absolute; nothing when `s` is its file as written. Throws
/// Error naming the file when it cannot be read.
std::optional<std::string> changed_scene_text(const scene::Scene& s);

/// Runs the command for `s` in a fresh scratch folder ({dir}, also the
/// working folder; stdout and stderr go to {dir}/renderer.stdout and
/// {dir}/renderer.stderr) with shadecheck's environment, and reads {out}.
/// Throws Error (renderer) naming the renderer, the scene and what was
/// wrong: the exit status or signal with the last lines of stderr, a
/// timeout, no output file, a link, a file too large, not OpenEXR, a wrong
/// size, a missing channel, a value that is not finite, an objectId that is
/// not a whole number >= 0.
CommandResult render_command(const RenderCommand& command, const scene::Scene& s,
                             const CommandOptions& options);

/// Reads and checks an image a renderer wrote as the protocol asks (a regular
/// OpenEXR file of at most max_command_output_bytes, width x height, R, G, B
/// half or float, optional objectId). `what` heads every message.
CommandResult read_command_output(const std::filesystem::path& file, int width, int height,
                                  const std::string& what);

}  // namespace shadecheck::reference
