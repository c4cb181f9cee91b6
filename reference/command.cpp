#include "reference/command.h"

#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "reference/process.h"
#include "reference/scratch_folder.h"
#include "scene/error.h"
#include "util/atomic_write.h"
#include "util/escape.h"
#include "util/image_file.h"
#include "util/read_file.h"

extern char** environ;

namespace shadecheck::reference {

namespace fs = std::filesystem;

namespace {

constexpr const char* kNoShell =
    "the command is not run through a shell (no pipes, redirections, variables, command "
    "substitution or lists); quote it if it is meant literally";

bool blank(char c) {
    return c == ' ' || c == '\t' || c == '\n';
}

bool shell_operator(char c) {
    return c == '|' || c == '&' || c == ';' || c == '<' || c == '>' || c == '$' || c == '`' ||
           c == '(' || c == ')';
}

const char* const kNames[] = {"scene", "out", "width", "height", "dir"};

}  // namespace

std::vector<std::string> split_command(const std::string& command) {
    std::vector<std::string> words;
    std::string word;
    bool in_word = false;  // a word has started (it may be empty: '')
    for (std::size_t k = 0; k < command.size(); ++k) {
        const char c = command[k];
        if (blank(c)) {
            if (in_word) words.push_back(word), word.clear(), in_word = false;
            continue;
        }
        if (c == '\\') {
            if (k + 1 == command.size())
                throw Error(fmt::format(
                    "renderer command: a backslash at its end (character {}) escapes nothing",
                    k + 1));
            if (command[k + 1] != '\n') word += command[k + 1], in_word = true;
            ++k;
            continue;
        }
        if (c == '\'') {
            const std::size_t end = command.find('\'', k + 1);
            if (end == std::string::npos)
                throw Error(fmt::format(
                    "renderer command: an unterminated single quote (the ' at character {})",
                    k + 1));
            word += command.substr(k + 1, end - k - 1), in_word = true;
            k = end;
            continue;
        }
        if (c == '"') {
            const std::size_t open = k;
            in_word = true;
            for (++k;; ++k) {
                if (k >= command.size())
                    throw Error(fmt::format(
                        "renderer command: an unterminated double quote (the \" at character {})",
                        open + 1));
                const char d = command[k];
                if (d == '"') break;
                if (d == '\\' && k + 1 < command.size()) {
                    const char e = command[k + 1];
                    if (e == '"' || e == '\\' || e == '$' || e == '`') {
                        word += e, ++k;
                        continue;
                    }
                    if (e == '\n') {
                        ++k;
                        continue;
                    }
                }
                word += d;
            }
            continue;
        }
        if (shell_operator(c))
            throw Error(fmt::format("renderer command: an unquoted '{}' at character {}: {}", c,
                                    k + 1, kNoShell));
        word += c, in_word = true;
    }
    if (in_word) words.push_back(word);
    return words;
}

namespace {

/// Walks `word`, calling `literal(text)` and `placeholder(name)` in order.
template <class Literal, class Placeholder>
void scan(const std::string& word, const Literal& literal, const Placeholder& placeholder) {
    for (std::size_t k = 0; k < word.size(); ++k) {
        const char c = word[k];
        if (c == '{' && k + 1 < word.size() && word[k + 1] == '{') {
            literal("{"), ++k;
            continue;
        }
        if (c == '}' && k + 1 < word.size() && word[k + 1] == '}') {
            literal("}"), ++k;
            continue;
        }
        if (c == '}')
            throw Error(fmt::format(
                "renderer command: a lone '}}' in the word '{}' (write }}}} for a literal brace)",
                escape_control_bytes(word)));
        if (c != '{') {
            literal(std::string(1, c));
            continue;
        }
        const std::size_t end = word.find('}', k + 1);
        if (end == std::string::npos)
            throw Error(fmt::format(
                "renderer command: an unmatched '{{' in the word '{}' (write {{{{ for a literal "
                "brace)",
                escape_control_bytes(word)));
        const std::string name = word.substr(k + 1, end - k - 1);
        if (std::find(std::begin(kNames), std::end(kNames), name) == std::end(kNames))
            throw Error(fmt::format(
                "renderer command: unknown placeholder {{{}}} in the word '{}'; expected "
                "{{scene}}, "
                "{{out}}, {{width}}, {{height}} or {{dir}} ({{{{ and }}}} for literal braces)",
                escape_control_bytes(name), escape_control_bytes(word)));
        placeholder(name);
        k = end;
    }
}

}  // namespace

std::vector<std::string> placeholders_in(const std::string& word) {
    std::vector<std::string> names;
    scan(
        word, [](const std::string&) {}, [&](const std::string& n) { names.push_back(n); });
    return names;
}

std::string substitute(const std::string& word, const Placeholders& v) {
    std::string out;
    scan(
        word, [&](const std::string& s) { out += s; },
        [&](const std::string& n) {
            out += n == "scene"   ? v.scene
                   : n == "out"   ? v.out
                   : n == "dir"   ? v.dir
                   : n == "width" ? std::to_string(v.width)
                                  : std::to_string(v.height);
        });
    return out;
}

RenderCommand parse_render_command(const std::string& text) {
    RenderCommand c;
    c.text = text;
    c.words = split_command(text);
    if (c.words.empty())
        throw Error("renderer command: expected a program and its arguments, got no word");
    bool out = false;
    for (const std::string& w : c.words)
        for (const std::string& n : placeholders_in(w)) out |= n == "out";
    if (!out)
        throw Error(
            "renderer command: expected {out} in some word (the renderer must be told where to "
            "write its OpenEXR), found none");
    return c;
}

fs::path resolve_program(const RenderCommand& command) {
    const std::string& program = command.words.front();
    if (program.find('{') != std::string::npos || program.find('}') != std::string::npos)
        for (const std::string& n : placeholders_in(program))
            throw Error(ErrorKind::renderer,
                        fmt::format("renderer command: the program '{}' holds the placeholder "
                                    "{{{}}}; expected the program itself",
                                    escape_control_bytes(program), n));
    const std::string name = substitute(program, {});
    fs::path path;
    if (name.find('/') != std::string::npos) {
        std::error_code ec;
        path = fs::absolute(name, ec);
        struct stat st {};
        if (ec || ::stat(path.c_str(), &st) != 0)
            throw Error(ErrorKind::renderer,
                        fmt::format("renderer program {}: not found (a path, relative to the "
                                    "current folder {})",
                                    escape_control_bytes(name), fs::current_path().string()));
        if (!S_ISREG(st.st_mode) || access(path.c_str(), X_OK) != 0)
            throw Error(ErrorKind::renderer,
                        fmt::format("renderer program {}: not an executable file", path.string()));
        return path;
    }
    path = find_on_path(name);
    if (path.empty())
        throw Error(
            ErrorKind::renderer,
            fmt::format("renderer program {}: not found on PATH ({})", escape_control_bytes(name),
                        escape_control_bytes(std::getenv("PATH") ? std::getenv("PATH") : "unset")));
    return path;
}

std::size_t max_command_output_bytes(int width, int height) {
    return 20 * std::size_t(std::max(width, 0)) * std::size_t(std::max(height, 0)) +
           (std::size_t(1) << 20);
}

std::optional<std::string> changed_scene_text(const scene::Scene& s) {
    using Json = nlohmann::ordered_json;
    if (s.source.empty())
        throw Error(fmt::format("scene '{}': has no scene file to give the renderer", s.name));
    const std::string text =
        read_regular_file(s.source, "scene file", std::uintmax_t(1) << 30, {}, Links::follow);
    Json j = Json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object())
        throw Error(fmt::format("{}: cannot read the scene file again as JSON", s.source.string()));
    const Json before = j;
    if (j.contains("image") && j["image"].is_object())
        j["image"]["width"] = s.image.width, j["image"]["height"] = s.image.height;
    else if (s.image.width != 256 || s.image.height != 256)
        j["image"] = {{"width", s.image.width}, {"height", s.image.height}};
    const bool objects = j.contains("objects") && j["objects"].is_array();
    if (objects)
        for (std::size_t i = 0; i < j["objects"].size() && i < s.objects.size(); ++i) {
            Json& o = j["objects"][i];
            const scene::Object& so = s.objects[i];
            // An object's shading is one of flat, gouraud, phong ("auto" is the scene's only).
            if (o.is_object() && !scene::is_analytic(so.shape) && so.shading &&
                *so.shading != scene::Shading::automatic &&
                o.value("shading", std::string()) != scene::to_string(*so.shading))
                o["shading"] = scene::to_string(*so.shading);
        }
    if (j.contains("materials") && j["materials"].is_object())
        for (auto& [key, m] : j["materials"].items())
            for (const scene::Material& sm : s.materials) {
                if (sm.name != key || !m.is_object()) continue;
                const std::string h = sm.highlight == scene::Highlight::blinn ? "blinn" : "phong";
                if (m.value("highlight", std::string("phong")) != h) m["highlight"] = h;
            }
    if (j == before) return std::nullopt;
    // The copy lives elsewhere: its mesh files by their absolute paths.
    if (objects)
        for (std::size_t i = 0; i < j["objects"].size() && i < s.objects.size(); ++i)
            if (const auto* mesh = std::get_if<scene::MeshFile>(&s.objects[i].shape))
                j["objects"][i]["file"] = fs::absolute(mesh->file).lexically_normal().string();
    return j.dump(2) + "\n";
}

CommandResult read_command_output(const fs::path& file, int width, int height,
                                  const std::string& what) {
    const std::string name = file.string();
    struct stat st {};
    if (::lstat(file.c_str(), &st) != 0)
        throw Error(ErrorKind::renderer,
                    fmt::format("{}: no output file {} (it exited with status 0 but wrote "
                                "nothing there)",
                                what, name));
    if (S_ISLNK(st.st_mode))
        throw Error(
            ErrorKind::renderer,
            fmt::format("{}: {}: expected a regular file, found a symbolic link", what, name));
    if (!S_ISREG(st.st_mode))
        throw Error(ErrorKind::renderer,
                    fmt::format("{}: {}: expected a regular file, found {}", what, name,
                                describe_file_type(fs::symlink_status(file).type())));
    const std::size_t limit = max_command_output_bytes(width, height);
    if (std::size_t(st.st_size) > limit)
        throw Error(ErrorKind::renderer,
                    fmt::format("{}: {}: {} bytes, expected at most {} for {}x{} (20 bytes per "
                                "pixel plus 1 MiB)",
                                what, name, st.st_size, limit, width, height));
    std::string bytes;
    try {
        bytes = read_regular_file(file, "renderer's output", limit, {}, Links::refuse);
    } catch (const Error& e) {
        throw Error(ErrorKind::renderer, fmt::format("{}: {}", what, e.what()));
    }
    std::unique_ptr<image_file::Reader> in;
    try {
        in = image_file::open_memory(bytes, file);
    } catch (const Error& e) {
        throw Error(ErrorKind::renderer,
                    fmt::format("{}: not an OpenEXR file it can read: {}", what, e.what()));
    }
    const image_file::Header& h = in->header();
    if (h.format != "openexr")
        throw Error(ErrorKind::renderer,
                    fmt::format("{}: {}: expected an OpenEXR file, found {}", what, name,
                                h.format.empty() ? std::string("another format") : h.format));
    if (h.deep)
        throw Error(ErrorKind::renderer,
                    fmt::format("{}: {}: expected a flat image, found a deep one", what, name));
    if (h.width != width || h.height != height)
        throw Error(ErrorKind::renderer, fmt::format("{}: {}: wrong size {}x{}, expected {}x{}",
                                                     what, name, h.width, h.height, width, height));
    const auto index_of = [&](const std::string& channel) {
        const auto it = std::find(h.channels.begin(), h.channels.end(), channel);
        return it == h.channels.end() ? -1 : int(it - h.channels.begin());
    };
    std::string found;
    for (const std::string& c : h.channels)
        found += (found.empty() ? "" : ", ") + escape_control_bytes(c);
    for (const char* c : {"R", "G", "B"})
        if (index_of(c) < 0)
            throw Error(ErrorKind::renderer,
                        fmt::format("{}: {}: missing channel {} (found {}); expected R, G, B "
                                    "(half or float) and optionally objectId",
                                    what, name, c, found.empty() ? "none" : found));
    if (!h.floating_point)
        throw Error(ErrorKind::renderer,
                    fmt::format("{}: {}: expected half or float channels, found {}", what, name,
                                h.pixel_type));
    const std::size_t n = std::size_t(width) * std::size_t(height);
    const auto channel = [&](int k) {
        try {
            return in->read(k, 1);
        } catch (const Error& e) {
            throw Error(ErrorKind::renderer, fmt::format("{}: {}", what, e.what()));
        }
    };
    CommandResult r;
    r.image = {width, height, std::vector<float>(3 * n)};
    for (int c = 0; c < 3; ++c) {
        const std::vector<float> v = channel(index_of(std::string(1, "RGB"[c])));
        for (std::size_t p = 0; p < n; ++p) r.image.rgb[3 * p + std::size_t(c)] = v[p];
    }
    try {
        check_pixels(r.image, -std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
                     fmt::format("{}: {}", what, name));
    } catch (const Error& e) {
        throw Error(ErrorKind::renderer, e.what());
    }
    if (const int k = index_of("objectId"); k >= 0) {
        std::vector<float> ids = channel(k);
        for (std::size_t p = 0; p < n; ++p) {
            const float v = ids[p];
            if (std::isfinite(v) && v >= 0 && v == std::floor(v) && v < 16777216.0f) continue;
            throw Error(
                ErrorKind::renderer,
                fmt::format("{}: {}: objectId {:g} at pixel ({}, {}): expected a whole "
                            "number >= 0 (object index + 1, 0 for the background)",
                            what, name, double(v), p % std::size_t(width), p / std::size_t(width)));
        }
        r.object_id = std::move(ids);
    }
    return r;
}

CommandResult render_command(const RenderCommand& command, const scene::Scene& s,
                             const CommandOptions& o) {
    const fs::path program = resolve_program(command);
    ScratchFolder sb("command", o.scratch_parent, o.keep_scratch);
    const fs::path dir = sb.work();
    const std::string what =
        fmt::format("renderer {} ({}) rendering scene '{}'", o.name,
                    escape_control_bytes(program.string()), escape_control_bytes(s.name));
    Placeholders values;
    values.dir = dir.string();
    values.out = (dir / "out.exr").string();
    values.width = s.image.width, values.height = s.image.height;
    if (const std::optional<std::string> copy = changed_scene_text(s)) {
        values.scene = (dir / "scene.json").string();
        write_text_atomically(values.scene, *copy);
    } else {
        values.scene = fs::absolute(s.source).lexically_normal().string();
    }
    ProcessSpec spec;
    spec.argv.push_back(program.string());
    for (std::size_t k = 1; k < command.words.size(); ++k)
        spec.argv.push_back(substitute(command.words[k], values));
    for (char** e = environ; e && *e; ++e) spec.env.emplace_back(*e);
    spec.cwd = dir;
    spec.stdout_file = dir / "renderer.stdout";
    spec.stderr_file = dir / "renderer.stderr";
    spec.timeout_seconds = o.timeout_seconds;
    spec.memory_limit_bytes = o.memory_limit_bytes;
    const ProcessResult p = run_process(spec);
    const std::string tail = escape_control_bytes(last_lines(p.err, 4));
    const std::string said =
        tail.empty() ? " (stderr is empty)" : "; last lines of stderr: " + tail;
    if (p.timed_out)
        throw Error(ErrorKind::renderer,
                    fmt::format("{}: timed out after {:g} s and was stopped (its whole process "
                                "group was killed){}",
                                what, o.timeout_seconds, said));
    if (p.signal != 0)
        throw Error(ErrorKind::renderer, fmt::format("{}: killed by signal {} ({}){}", what,
                                                     p.signal, strsignal(p.signal), said));
    if (p.exit_code != 0)
        throw Error(ErrorKind::renderer,
                    fmt::format("{}: exited with status {}{}", what, p.exit_code, said));
    CommandResult r = read_command_output(values.out, s.image.width, s.image.height, what);
    r.program = program;
    r.seconds = p.seconds;
    r.scratch = sb.root();
    r.argv = spec.argv;
    return r;
}

}  // namespace shadecheck::reference
