#include "reference/blender.h"

#include <unistd.h>

#include <fmt/format.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <sstream>
#include <thread>

#include "reference/process.h"
#include "reference/runner_identity.h"
#include "reference/scratch_folder.h"
#include "scene/error.h"
#include "util/atomic_write.h"
#include "util/escape.h"
#include "util/read_file.h"

namespace shadecheck::reference {

namespace fs = std::filesystem;
using exporters::blender::Export;

namespace {

constexpr const char* kMissing =
    "install Blender 3.4 or later (Debian/Ubuntu: apt-get install blender) or pass --blender PATH";

std::string version_of(const fs::path& exe, const BlenderOptions& options) {
    ScratchFolder sb("blender", options.scratch_parent);
    const ProcessResult r = run_process({{exe.string(), "--factory-startup", "--version"},
                                         sb.environment(),
                                         sb.work(),
                                         sb.out() / "version.out",
                                         sb.out() / "version.err",
                                         120});
    const std::string text = r.out + "\n" + r.err;
    std::smatch m;
    if (r.exit_code != 0 ||
        !std::regex_search(text, m, std::regex(R"(Blender ([0-9]+)\.([0-9]+)(\.[0-9]+)?)")))
        throw Error(fmt::format(
            "{}: expected Blender to report its version with --version, got exit code {}: {}",
            exe.string(), r.exit_code, last_lines(text, 3)));
    const int major = std::stoi(m[1].str()), minor = std::stoi(m[2].str());
    const std::string version = m[1].str() + "." + m[2].str() + m[3].str();
    if (major < 3 || (major == 3 && minor < 4))
        throw Error(fmt::format(
            "{}: expected Blender 3.4 or later (the version whose Cycles the driver matches), "
            "found {}; {}",
            exe.string(), version, kMissing));
    return version;
}

void write_file(const fs::path& file, const std::string& text) {
    std::ofstream f(file, std::ios::binary);
    f << text;
    f.close();
    if (!f) throw Error(fmt::format("{}: cannot write", file.string()));
}

struct DriverRun {
    ProcessResult process;
    std::vector<fs::path> outs;  ///< per export
};

/// One Blender process running the fixed driver on every export; does not
/// judge how it ended (driver_failure does). Each export has the whole
/// timeout: it starts again as each scene's result.json appears.
DriverRun run_driver(const BlenderInstall& install, const ScratchFolder& sb,
                     const std::vector<const Export*>& exports, const BlenderOptions& options,
                     const fs::path& blend, bool render,
                     const std::function<void(std::size_t, const fs::path&)>& finished = {}) {
    write_file(sb.in() / "driver.py", exporters::blender::driver_source());
    const int threads = options.threads > 0
                            ? options.threads
                            : int(std::max(1u, std::thread::hardware_concurrency()));
    std::vector<std::string> argv = {install.executable.string()};
    argv.insert(argv.end(), blender_fixed_flags().begin(), blender_fixed_flags().end());
    argv.insert(argv.end(), {"-P", (sb.in() / "driver.py").string(), "--", "--threads",
                             std::to_string(threads)});
    if (!blend.empty()) argv.insert(argv.end(), {"--save-blend", blend.string()});
    if (!render) argv.push_back("--no-render");
    argv.push_back(sb.out().string());
    DriverRun run;
    for (std::size_t k = 0; k < exports.size(); ++k) {
        const fs::path data = sb.in() / fmt::format("scene{}.json", k);
        write_file(data, exports[k]->data_json);
        argv.push_back(data.string());
        run.outs.push_back(exports.size() > 1 ? sb.out() / fmt::format("scene{}", k) : sb.out());
    }
    ProcessSpec spec{argv,
                     sb.environment(),
                     sb.work(),
                     sb.out() / "blender.out",
                     sb.out() / "blender.log",
                     options.timeout_seconds};
    // The driver renames each scene's result.json into place once the scene
    // is whole, so `finished` may read it while the process goes on.
    spec.progressed = [outs = run.outs, next = std::size_t(0), &finished]() mutable {
        const std::size_t before = next;
        while (next < outs.size() && fs::exists(outs[next] / "result.json")) {
            if (finished) finished(next, outs[next]);
            ++next;
        }
        return next > before;
    };
    run.process = run_process(spec);
    return run;
}

/// Why a Blender process did not end well, or nothing when it exited 0.
std::optional<std::string> driver_failure(const BlenderInstall& install, const ProcessResult& r,
                                          const std::string& names, const BlenderOptions& options) {
    const std::string log = r.out + "\n" + r.err;
    const std::string what =
        fmt::format("Blender ({}) rendering scene {}", install.executable.string(), names);
    if (r.timed_out)
        return fmt::format("{}: timed out after {:g} s and was stopped; last output: {}", what,
                           options.timeout_seconds, last_lines(log, 6));
    if (r.exit_code != 0)
        return fmt::format("{}: failed ({}); last output: {}", what,
                           r.signal ? fmt::format("signal {}", r.signal)
                                    : fmt::format("exit code {}", r.exit_code),
                           last_lines(log, 6));
    return std::nullopt;
}

/// The scenes' names as messages list them: 'a', 'b'.
std::string quoted_names(const std::vector<const Export*>& exports) {
    std::string names;
    for (const Export* e : exports) names += (names.empty() ? "'" : ", '") + e->name + "'";
    return names;
}

/// run_driver, throwing Error when the process failed or timed out.
DriverRun run_driver_or_throw(const BlenderInstall& install, const ScratchFolder& sb,
                              const std::vector<const Export*>& exports,
                              const BlenderOptions& options, const fs::path& blend, bool render) {
    DriverRun run = run_driver(install, sb, exports, options, blend, render);
    if (const auto why = driver_failure(install, run.process, quoted_names(exports), options))
        throw Error(*why);
    return run;
}

/// A term file name as the driver writes it: a plain name inside its folder.
bool plain_file_name(const std::string& name) {
    return !name.empty() && name != "." && name != ".." &&
           name.find_first_of(std::string("/\\\0", 3)) == std::string::npos;
}

/// The driver's result.json, checked field by field. Throws Error naming
/// the field and what it holds.
nlohmann::json parse_result(const fs::path& file, const Export& e, const std::string& what,
                            const std::string& log) {
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(
            read_regular_file(file, "Blender driver's result.json", 1u << 20, {}, Links::refuse));
    } catch (const std::exception& ex) {
        throw Error(fmt::format("{}: expected the driver's result.json, got: {}; last output: {}",
                                what, escape_control_bytes(ex.what()), last_lines(log, 6)));
    }
    const auto bad = [&](const std::string& field, const std::string& expected) {
        return Error(fmt::format(
            "{}: {}: expected {} at {}, found {}", what, file.string(), expected, field,
            escape_control_bytes(j.is_object() && j.contains(field)
                                     ? j[field].dump().substr(0, 80)
                                     : (j.is_object() ? "none" : j.dump().substr(0, 80)))));
    };
    if (!j.is_object()) throw bad("the top level", "an object");
    if (j.contains("blender_version") && !j["blender_version"].is_string())
        throw bad("blender_version", "a string");
    if (j.contains("render_seconds") &&
        !(j["render_seconds"].is_number() && j["render_seconds"].get<double>() >= 0))
        throw bad("render_seconds", "a number >= 0");
    if (!j.contains("terms") || !j["terms"].is_array())
        throw bad("terms", "an array of {\"term\", \"file\"} objects");
    const auto& terms = j["terms"];
    if (terms.size() != e.terms.size())
        throw Error(
            fmt::format("{}: expected {} term images, got {}", what, e.terms.size(), terms.size()));
    for (std::size_t k = 0; k < terms.size(); ++k) {
        const auto& t = terms[k];
        const std::string field = fmt::format("terms[{}]", k);
        if (!t.is_object() || !t.contains("file") || !t["file"].is_string() ||
            !plain_file_name(t["file"].get<std::string>()))
            throw Error(fmt::format(
                "{}: {}: expected {} to be an object whose \"file\" is a "
                "file name in its folder, found {}",
                what, file.string(), field, escape_control_bytes(t.dump().substr(0, 80))));
        if (t.contains("term") && t["term"] != e.terms[k])
            throw Error(fmt::format("{}: {}: expected {} to be the term '{}', found {}", what,
                                    file.string(), field, e.terms[k],
                                    escape_control_bytes(t["term"].dump().substr(0, 80))));
    }
    return j;
}

BlenderResult read_result(const Export& e, const fs::path& out, const BlenderInstall& install,
                          const std::string& log) {
    const std::string what =
        fmt::format("Blender ({}) rendering scene '{}'", install.executable.string(), e.name);
    const nlohmann::json j = parse_result(out / "result.json", e, what, log);
    BlenderResult result;
    result.version = j.value("blender_version", install.version);
    result.render_seconds = j.value("render_seconds", 0.0);
    result.fidelity = e.fidelity;
    const auto& terms = j["terms"];
    std::vector<double> sum(3 * std::size_t(e.width) * std::size_t(e.height), 0.0);
    for (std::size_t k = 0; k < terms.size(); ++k) {
        const fs::path file = out / terms[k]["file"].get<std::string>();
        const std::string term = fmt::format("{}: {}", what, e.terms[k]);
        LinearImage img;
        try {
            img = read_linear_rgb(file, {e.width, e.height});
        } catch (const Error& ex) {
            throw Error(fmt::format("{}: {}", term, ex.what()));
        }
        check_pixels(img, 0, std::numeric_limits<float>::max(), term + ": " + file.string());
        for (std::size_t p = 0; p < sum.size(); ++p) sum[p] += img.rgb[p];
        result.terms.push_back({e.terms[k], std::move(img)});
    }
    result.image = {e.width, e.height, std::vector<float>(sum.begin(), sum.end())};
    check_pixels(result.image, 0, std::numeric_limits<float>::max(),
                 what + ": the sum of the terms");
    return result;
}

/// A file the driver saved, before it is copied out: a regular file, never a link.
void require_regular(const fs::path& file, const std::string& what) {
    std::error_code ec;
    const fs::file_status st = fs::symlink_status(file, ec);
    if (!fs::is_regular_file(st))
        throw Error(
            fmt::format("{}: {}: expected a regular file, found {}", what, file.string(),
                        fs::exists(st) ? "something else (a link, FIFO or device)" : "none"));
}

}  // namespace

BlenderInstall locate_blender(const BlenderOptions& options) {
    BlenderInstall install;
    if (!options.blender.empty()) {
        install.executable = fs::absolute(options.blender);
        if (access(install.executable.c_str(), X_OK) != 0 ||
            !fs::is_regular_file(install.executable))
            throw Error(fmt::format("--blender {}: expected an executable file, found none; {}",
                                    options.blender.string(), kMissing));
    } else {
        install.executable = find_on_path("blender");
        if (install.executable.empty())
            throw Error(fmt::format("blender: not found on PATH; {}", kMissing));
    }
    return install;
}

BlenderInstall find_blender(const BlenderOptions& options) {
    BlenderInstall install = locate_blender(options);
    // Blender takes seconds to start: ask each executable once per process.
    static std::mutex mutex;
    static std::map<std::string, std::string> versions;
    std::error_code ec;
    const std::string key =
        fmt::format("{}@{}", install.executable.string(),
                    fs::last_write_time(install.executable, ec).time_since_epoch().count());
    {
        std::lock_guard lock(mutex);
        if (auto it = versions.find(key); it != versions.end()) {
            install.version = it->second;
            return install;
        }
    }
    install.version = version_of(install.executable, options);
    std::lock_guard lock(mutex);
    versions[key] = install.version;
    return install;
}

std::vector<BlenderResult> render_blender_batch(const std::vector<Export>& exports,
                                                const BlenderOptions& options) {
    if (exports.empty()) return {};
    BlenderInstall install = locate_blender(options);
    // The driver checks the version (3.4 or later) in the same process.
    ScratchFolder sb("blender", options.scratch_parent, options.keep_scratch);
    const bool one = exports.size() == 1;
    const fs::path blend =
        one && !options.save_blend.empty() ? sb.out() / "scene.blend" : fs::path();
    std::vector<const Export*> all;
    for (const Export& e : exports) all.push_back(&e);
    const DriverRun run = run_driver_or_throw(install, sb, all, options, blend, true);
    const std::string log = run.process.out + "\n" + run.process.err;
    std::vector<BlenderResult> results;
    for (std::size_t k = 0; k < exports.size(); ++k) {
        results.push_back(read_result(exports[k], run.outs[k], install, log));
        results.back().seconds = run.process.seconds / double(exports.size());
    }
    if (!blend.empty()) {
        if (!fs::exists(blend))
            throw Error(fmt::format("Blender {}: the driver saved no .blend; last output: {}",
                                    install.executable.string(), last_lines(log, 6)));
        require_regular(blend, "Blender's .blend");
        write_atomically(options.save_blend,
                         [&](const fs::path& tmp) { fs::copy_file(blend, tmp); });
    }
    return results;
}

std::vector<BlenderBatchItem> render_blender_each(
    const std::vector<Export>& exports, const BlenderOptions& options, BlenderBatchStats* stats,
    const std::function<void(std::size_t, const BlenderBatchItem&)>& done) {
    std::vector<BlenderBatchItem> items(exports.size());
    if (exports.empty()) return items;
    BlenderInstall install;
    try {
        install = locate_blender(options);
    } catch (const Error& e) {
        for (BlenderBatchItem& item : items) item.error = e.what();
        return items;
    }
    // The driver renders the scenes in order and writes each one's result.json
    // last: when the process fails, the scenes before the first without one
    // are done, that one is the cause, and the rest go to a new process.
    std::vector<bool> reported(exports.size());
    auto report = [&](std::size_t i) {
        reported[i] = true;
        if (done) done(i, items[i]);
    };
    for (std::size_t first = 0; first < exports.size();) {
        std::vector<const Export*> rest;
        for (std::size_t k = first; k < exports.size(); ++k) rest.push_back(&exports[k]);
        try {
            ScratchFolder sb("blender", options.scratch_parent, options.keep_scratch);
            // Each scene is read and reported as soon as its result.json is in
            // place, its time the wall time since the scene before it ended.
            auto last = std::chrono::steady_clock::now();
            auto early = [&](std::size_t k, const fs::path& out) {
                const auto now = std::chrono::steady_clock::now();
                BlenderBatchItem& item = items[first + k];
                try {
                    item.result = read_result(*rest[k], out, install,
                                              "(the Blender process was still running)");
                    item.result->seconds = std::chrono::duration<double>(now - last).count();
                } catch (const std::exception& e) {
                    item.error = e.what();
                }
                last = now;
                report(first + k);
            };
            const DriverRun run = run_driver(install, sb, rest, options, {}, true, early);
            if (stats) ++stats->processes, stats->seconds += run.process.seconds;
            const std::string log = run.process.out + "\n" + run.process.err;
            std::size_t whole = 0;  // the scenes with their result.json
            while (whole < rest.size() && fs::exists(run.outs[whole] / "result.json")) ++whole;
            const auto failure = driver_failure(install, run.process, "", options);
            for (std::size_t k = 0; k < whole; ++k) {
                if (reported[first + k]) continue;
                BlenderBatchItem& item = items[first + k];
                try {
                    item.result = read_result(*rest[k], run.outs[k], install, log);
                    item.result->seconds = run.process.seconds / double(whole + (failure ? 1 : 0));
                } catch (const std::exception& e) {
                    item.error = e.what();
                }
                report(first + k);
            }
            if (whole == rest.size()) break;
            const std::string culprit = "'" + rest[whole]->name + "'";
            items[first + whole].error =
                failure ? *driver_failure(install, run.process, culprit, options)
                        : fmt::format(
                              "Blender ({}) rendering scene {}: the driver ended without "
                              "its result.json; last output: {}",
                              install.executable.string(), culprit, last_lines(log, 6));
            first += whole + 1;
        } catch (const std::exception& e) {  // the process could not be started at all
            for (std::size_t k = first; k < exports.size(); ++k) items[k].error = e.what();
            break;
        }
    }
    for (std::size_t i = 0; i < items.size(); ++i)
        if (!reported[i]) report(i);
    return items;
}

BlenderResult render_blender(const Export& e, const BlenderOptions& options) {
    return std::move(render_blender_batch({e}, options).front());
}

void save_blend(const Export& e, const BlenderOptions& options, const fs::path& target) {
    BlenderInstall install = locate_blender(options);
    // The driver checks the version (3.4 or later) in the same process.
    ScratchFolder sb("blender", options.scratch_parent, options.keep_scratch);
    const fs::path blend = sb.out() / "scene.blend";
    const DriverRun run = run_driver_or_throw(install, sb, {&e}, options, blend, false);
    if (!fs::exists(blend))
        throw Error(
            fmt::format("Blender {}: the driver saved no .blend for scene '{}'; last "
                        "output: {}",
                        install.executable.string(), e.name,
                        last_lines(run.process.out + "\n" + run.process.err, 6)));
    require_regular(blend, "Blender's .blend");
    write_atomically(target, [&](const fs::path& tmp) { fs::copy_file(blend, tmp); });
}

void write_blender_result(const BlenderResult& r, const std::string& scene_name,
                          const fs::path& exr) {
    std::string terms;
    for (const BlenderTerm& t : r.terms) terms += (terms.empty() ? "" : " ") + t.name;
    const Metadata meta = {{"shadecheck:scene", scene_name},
                           {"shadecheck:renderer", "Blender " + r.version + " Cycles"},
                           {"shadecheck:terms", terms},
                           {"shadecheck:seconds", fmt::format("{:.6f}", r.seconds)},
                           {"shadecheck:render_seconds", fmt::format("{:.6f}", r.render_seconds)}};
    fs::path json = exr;
    json.replace_extension(".fidelity.json");
    const std::string text = exporters::to_json(r.fidelity, scene_name);
    write_text_atomically(json, text);
    write_linear_exr(r.image, exr, meta);
}

}  // namespace shadecheck::reference
