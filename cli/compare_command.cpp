// shadecheck compare A B [gates] [--mask FILE] [--json FILE] [--html DIR] [--junit FILE]
// Exit codes are the comparison's own (idiff's): 0 pass, 1 warning, 2 failure,
// 3 size/channel mismatch, 4 I/O error. Errors are caught here, not in main.
// idiff's single-dash spellings (-fail, -o, ...) are rewritten to these
// options before parsing (idiff_spellings).
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "cli/commands.h"
#include "cli/compare_fidelity.h"
#include "compare/compare.h"
#include "compare/diff_image.h"
#include "compare/error_maps.h"
#include "compare/reports.h"
#include "util/atomic_write.h"
#include "util/error.h"
#include "util/escape.h"
#include "util/image_file.h"
#include "util/read_file.h"

namespace shadecheck::cli {

namespace {

namespace cmp = shadecheck::compare;
namespace fs = std::filesystem;

struct CompareArgs {
    std::string a, b, mask, object_id, json, html, junit, maps, name;
    std::string diff, fidelity, scene, out;
    std::vector<std::string> channels, mask_gates;
    cmp::Gate gate;
    cmp::CompareOptions options;
    bool allow_nonfinite = false, no_flip = false, no_ssim = false, no_shift = false, quiet = false;
    bool verbose = false, diff_nonzero = false, all_subimages = false;
    cmp::DiffImageOptions diff_options;
    double scale = 0.0;
    std::uint64_t max_pixels = cmp::LoadOptions::kDefaultMaxPixels;
};

cmp::GateSet gates_from(const CompareArgs& a) {
    cmp::GateSet g;
    g.masks["all"] = a.gate;
    g.allow_nonfinite = a.allow_nonfinite;
    for (const auto& spec : a.mask_gates) cmp::apply_gate_spec(g, spec);
    return g;
}

std::vector<float> plane_of_size(const std::string& file, const std::string& channel,
                                 const cmp::Image& like, const char* what,
                                 std::uint64_t max_pixels) {
    int w = 0, h = 0;
    std::vector<float> v = cmp::load_plane(file, channel, w, h, max_pixels);
    if (w != like.width || h != like.height)
        throw shadecheck::Error(shadecheck::ErrorKind::mismatch,
                                fmt::format("{} {} is {}x{}, the images are {}x{}", what, file, w,
                                            h, like.width, like.height));
    return v;
}

void write_reports(const CompareArgs& a, const cmp::CompareResult& r, const cmp::Image& ia,
                   const cmp::Image& ib) {
    const double scale = a.scale > 0 ? a.scale : cmp::default_scale(r);
    if (!a.json.empty()) cmp::write_json(a.json, r);
    if (!a.html.empty()) cmp::write_html(a.html, r, ia, ib, scale);
    if (!a.maps.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(a.maps, ec);
        if (ec)
            throw shadecheck::Error(
                shadecheck::ErrorKind::io,
                fmt::format("{}: cannot create the --maps folder: {}", a.maps, ec.message()));
        cmp::write_error_maps(r, a.maps, scale);
    }
    if (!a.junit.empty())
        cmp::write_junit(a.junit, "shadecheck.compare", {cmp::junit_case(r, "compare", a.name)});
}

/// The largest |B − A| over every compared pixel (NaN and Inf count as a
/// difference), as idiff's -od tests it.
double max_difference(const cmp::CompareResult& r) {
    const cmp::MaskResult* all = cmp::find_mask(r, "all");
    if (!all) return 0;
    const auto& m = all->metrics;
    return m.nonfinite_a + m.nonfinite_b > 0 ? 1.0 : m.max_abs.error;
}

/// One comparison, B against A, with the command's options. Prints nothing,
/// writes nothing: the caller reports.
struct PairRun {
    cmp::Image a, b;
    cmp::CompareResult result;
};

/// idiff's -a compares every subimage and MIP level; shadecheck reads the
/// first, so -a is honoured only where that is all there is.
void check_single_subimage(const std::string& file) {
    check_regular_file(file, "image", std::numeric_limits<std::uintmax_t>::max());
    const auto in = image_file::open(file);
    const int subimages = in->header().subimages, levels = in->header().mip_levels;
    if (subimages > 1 || levels > 1)
        throw Error(ErrorKind::input,
                    fmt::format("{}: -a: the file has {} subimages and {} MIP levels; shadecheck "
                                "compare reads only the first subimage's first level",
                                file, subimages, levels));
}

PairRun compare_pair(const CompareArgs& a, const std::string& file_a, const std::string& file_b) {
    if (a.all_subimages) check_single_subimage(file_a), check_single_subimage(file_b);
    const cmp::LoadOptions load{a.channels, a.max_pixels};
    PairRun run{cmp::load_image(file_a, load), cmp::load_image(file_b, load), {}};
    const cmp::Image &ia = run.a, &ib = run.b;
    cmp::require_comparable(ia, ib);
    cmp::CompareOptions o = a.options;
    o.flip = !a.no_flip, o.ssim = !a.no_ssim, o.shift = !a.no_shift;
    if (!a.mask.empty())
        o.user_mask = cmp::mask_from_values(plane_of_size(a.mask, "", ia, "--mask", a.max_pixels));
    if (!a.object_id.empty()) {
        o.object_id = plane_of_size(a.object_id, "objectId", ia, "--object-id", a.max_pixels);
        o.object_id_source = "--object-id " + a.object_id;
    }
    std::optional<FidelityGate> fidelity;
    if (!a.fidelity.empty()) {
        fidelity = fidelity_gate(
            {a.fidelity, a.scene, file_a, o.object_id ? &*o.object_id : nullptr, a.max_pixels}, ia);
        if (!fidelity->ids.empty())
            o.object_id = fidelity->ids, o.object_id_source = fidelity->ids_source;
    }
    run.result = cmp::compare_images(
        ia, ib, o, fidelity ? validate::reporting_gates(fidelity->plan) : gates_from(a));
    if (fidelity) add_fidelity_checks(*fidelity, ia, ib, run.result);
    return run;
}

/// idiff's -o, -abs, -scale, -od: the difference image, only when some value
/// differs with --diff-nonzero.
void write_difference(const CompareArgs& a, const PairRun& run, const std::string& file) {
    if (!file.empty() && (!a.diff_nonzero || max_difference(run.result) != 0))
        cmp::write_difference_image(file, run.a, run.b, a.diff_options);
}

/// An option that does not fit the mode: exit 4 (an unusable input), with why.
int usage_error(const std::string& why) {
    std::cerr << "shadecheck compare: error: " << why << "\n";
    return 4;
}

// ---- Folder mode: DIR_A against DIR_B, images paired by relative path ----

/// What a folder holds at one relative path.
enum class Entry { image, other };

/// The extensions of the image formats folder mode pairs, lower case: those
/// of the formats Debian's OpenImageIO 2.4 reads (a fixed list, so that the
/// command need not load OpenImageIO to ask it; docs/compare.md).
std::set<std::string> image_extensions() {
    return {"exr",  "sxr", "mxr",  "png",  "tif",  "tiff", "tx",  "env", "sm",   "vsm", "hdr",
            "rgbe", "jpg", "jpe",  "jpeg", "jif",  "jfif", "jfi", "bmp", "dib",  "tga", "tpic",
            "ppm",  "pgm", "pbm",  "pnm",  "pfm",  "dpx",  "sgi", "rgb", "rgba", "bw",  "int",
            "inta", "psd", "pdd",  "psb",  "webp", "jp2",  "j2k", "j2c", "ico",  "cin", "fits",
            "dds",  "gif", "heic", "heif", "avif", "iff",  "z",   "rla", "pic",  "ptex"};
}

/// `s` in lower case (ASCII).
std::string lower(std::string s) {
    for (char& c : s)
        if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
    return s;
}

/// Every image file under `dir` by relative path, and every entry that is not
/// a regular file or folder (a symbolic link, a FIFO, ...), which is never
/// followed or read. Files that are not images by extension are left out.
std::map<std::string, Entry> folder_entries(const fs::path& dir,
                                            const std::set<std::string>& extensions) {
    std::map<std::string, Entry> out;
    for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator();
         ++it) {
        const fs::file_status st = it->symlink_status();
        const std::string rel = it->path().lexically_relative(dir).generic_string();
        if (fs::is_directory(st)) continue;
        if (!fs::is_regular_file(st)) {
            out[rel] = Entry::other;
            continue;
        }
        std::string ext = it->path().extension().string();
        if (!ext.empty()) ext = lower(ext.substr(1));
        if (extensions.count(ext)) out[rel] = Entry::image;
    }
    return out;
}

std::string entry_problem(const fs::path& file) {
    std::error_code ec;
    return fmt::format("{} is {}, not a regular file: not read", file.string(),
                       describe_file_type(fs::symlink_status(file, ec).type()));
}

/// One relative path's outcome in folder mode.
struct PairOutcome {
    std::string path;
    int exit_code = 0;
    std::string status;     ///< PASS, WARNING, FAILURE, MISSING, EXTRA, ERROR
    std::string message;    ///< the first failing check, or why the pair was not compared
    nlohmann::json result;  ///< compare's JSON, when compared
    cmp::JunitCase junit;
};

PairOutcome not_compared(const std::string& path, const std::string& status, int code,
                         const std::string& message) {
    PairOutcome o{path, code, status, message, nullptr, {}};
    o.junit = code >= 3 ? cmp::junit_error_case("compare", path, message)
                        : cmp::JunitCase{"compare", path,   0.0, cmp::JunitCase::Status::fail,
                                         message,   message};
    return o;
}

PairOutcome folder_pair(const CompareArgs& a, const std::string& rel, const fs::path& report) {
    const fs::path fa = fs::path(a.a) / rel, fb = fs::path(a.b) / rel;
    try {
        const PairRun run = compare_pair(a, fa.string(), fb.string());
        const cmp::CompareResult& r = run.result;
        PairOutcome o{rel,
                      int(r.evaluation.verdict),
                      cmp::to_string(r.evaluation.verdict),
                      "",
                      nlohmann::json::parse(cmp::to_json(r)),
                      cmp::junit_case(r, "compare", rel)};
        o.message = o.junit.message;
        if (!report.empty()) {
            const fs::path dir = report / "pairs" / rel;
            const double scale = a.scale > 0 ? a.scale : cmp::default_scale(r);
            cmp::write_html(dir, r, run.a, run.b, scale);
            write_difference(a, run, a.diff.empty() ? "" : (dir / a.diff).string());
        }
        return o;
    } catch (const shadecheck::Error& e) {
        return not_compared(rel, "ERROR", cmp::exit_code_for(e), e.what());
    }
}

std::vector<PairOutcome> compare_folders(const CompareArgs& a, const fs::path& report) {
    const std::set<std::string> ext = image_extensions();
    const auto in_a = folder_entries(a.a, ext), in_b = folder_entries(a.b, ext);
    std::set<std::string> paths;
    for (const auto& [p, e] : in_a) paths.insert(p);
    for (const auto& [p, e] : in_b) paths.insert(p);
    std::vector<PairOutcome> out;
    for (const std::string& rel : paths) {
        const auto ea = in_a.find(rel), eb = in_b.find(rel);
        if (ea != in_a.end() && ea->second == Entry::other)
            out.push_back(not_compared(rel, "FAILURE", 2, entry_problem(fs::path(a.a) / rel)));
        else if (eb != in_b.end() && eb->second == Entry::other)
            out.push_back(not_compared(rel, "FAILURE", 2, entry_problem(fs::path(a.b) / rel)));
        else if (eb == in_b.end())
            out.push_back(
                not_compared(rel, "MISSING", 2,
                             fmt::format("{}: in A ({}) but missing in B ({})", rel, a.a, a.b)));
        else if (ea == in_a.end())
            out.push_back(not_compared(
                rel, "EXTRA", 2, fmt::format("{}: in B ({}) but not in A ({})", rel, a.b, a.a)));
        else
            out.push_back(folder_pair(a, rel, report));
        const PairOutcome& o = out.back();
        if (!a.quiet)
            std::cout << fmt::format("{:<8} {}{}\n", o.status, o.path,
                                     o.exit_code ? ": " + printable(o.message) : "");
    }
    return out;
}

std::string folder_html(const CompareArgs& a, const std::vector<PairOutcome>& pairs,
                        const std::string& verdict) {
    std::string rows;
    for (int level = 4; level >= 0; --level)  // errors and failures first
        for (const PairOutcome& o : pairs) {
            if (o.exit_code != level) continue;
            const std::string name = html_escape(o.path);
            const std::string link = o.result.is_null()
                                         ? name
                                         : fmt::format("<a href=\"pairs/{}/index.html\">{}</a>",
                                                       html_escape(o.path), name);
            rows += fmt::format("<tr class=\"{}\"><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                                html_escape(o.status), html_escape(o.status), link,
                                html_escape(o.message));
        }
    return fmt::format(
        "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<script>{}</script>\n"
        "<title>shadecheck compare: {}</title></head>\n<body>\n<h1>{}: {} against {}</h1>\n"
        "<table>\n<tr><th>verdict</th><th>image</th><th>first failing check</th></tr>\n{}"
        "</table>\n</body></html>\n",
        cmp::html_health_script(), html_escape(verdict), html_escape(verdict), html_escape(a.b),
        html_escape(a.a), rows);
}

void write_folder_report(const CompareArgs& a, const fs::path& dir,
                         const std::vector<PairOutcome>& pairs, int code) {
    const std::string verdict = code >= 3 ? "ERROR" : cmp::to_string(cmp::Verdict(code));
    nlohmann::json j = {{"format", "shadecheck-compare-folder/1"},
                        {"a", a.a},
                        {"b", a.b},
                        {"verdict", verdict},
                        {"exit_code", code}};
    j["pairs"] = nlohmann::json::array();
    std::vector<cmp::JunitCase> cases;
    for (const PairOutcome& o : pairs) {
        j["pairs"].push_back({{"path", o.path},
                              {"status", o.status},
                              {"exit_code", o.exit_code},
                              {"message", o.message},
                              {"result", o.result}});
        cases.push_back(o.junit);
    }
    write_text_atomically(dir / "results.json", j.dump(2) + "\n");
    cmp::write_junit(dir / "junit.xml", "shadecheck.compare", cases);
    write_text_atomically(dir / "index.html", folder_html(a, pairs, verdict));
}

int run_folders(const CompareArgs& a) {
    if (!a.json.empty() || !a.html.empty() || !a.junit.empty() || !a.maps.empty())
        return usage_error(
            "A and B are folders: the report is --out DIR (results.json, "
            "junit.xml, index.html), not --json, --html, --junit or --maps");
    if (!a.diff.empty() && (a.out.empty() || fs::path(a.diff).has_parent_path()))
        return usage_error(
            "A and B are folders: -o NAME (a file name, no folder) writes each "
            "pair's difference image into its --out DIR/pairs/PATH/ folder");
    try {
        if (!a.out.empty()) create_output_folder(a.out, "--out");
        const std::vector<PairOutcome> pairs = compare_folders(a, a.out);
        int code = 0;
        std::size_t counts[5] = {};
        for (const PairOutcome& o : pairs)
            code = std::max(code, o.exit_code), ++counts[o.exit_code];
        if (!a.out.empty()) write_folder_report(a, a.out, pairs, code);
        const std::string verdict = code >= 3 ? "ERROR" : cmp::to_string(cmp::Verdict(code));
        if (!a.quiet)
            std::cout << fmt::format("{} pairs: {} passed, {} warned, {} failed, {} not compared\n",
                                     pairs.size(), counts[0], counts[1], counts[2],
                                     counts[3] + counts[4]);
        std::cout << verdict << "\n";
        return code;
    } catch (const shadecheck::Error& e) {
        return usage_error(e.what());
    } catch (const fs::filesystem_error& e) {
        return usage_error(fmt::format("{}: {}", e.path1().string(), e.code().message()));
    }
}

int run_single(CompareArgs a) {
    if (a.name.empty()) a.name = a.a + " vs " + a.b;
    if (!a.out.empty())
        return usage_error(
            "--out is for folder mode (A and B folders); one pair writes "
            "--json, --html and --junit");
    try {
        const PairRun run = compare_pair(a, a.a, a.b);
        const cmp::CompareResult& r = run.result;
        const std::string text = a.verbose ? cmp::text_summary(r) : cmp::text_brief(r);
        std::cout << (a.quiet ? cmp::to_string(r.evaluation.verdict) + "\n" : text);
        write_reports(a, r, run.a, run.b);
        write_difference(a, run, a.diff);
        return int(r.evaluation.verdict);
    } catch (const shadecheck::Error& e) {
        std::cerr << "shadecheck compare: error: " << e.what() << "\n";
        if (!a.junit.empty()) {
            try {
                cmp::write_junit(a.junit, "shadecheck.compare",
                                 {cmp::junit_error_case("compare", a.name, e.what())});
            } catch (const shadecheck::Error& e2) {
                std::cerr << "shadecheck compare: error: " << e2.what() << "\n";
            }
        }
        return cmp::exit_code_for(e);
    }
}

int run_compare(CompareArgs a) {
    std::error_code ec;
    const bool folders = fs::is_directory(a.a, ec) && fs::is_directory(a.b, ec);
    return folders ? run_folders(a) : run_single(a);
}

/// A gate flag's value through cmp::parse_gate_value: NaN, and inf where it
/// would make a gate that can never fail, are usage errors before any work.
CLI::Validator gate_value(const std::string& key) {
    return CLI::Validator(
        [key](std::string& text) {
            try {
                const double v = cmp::parse_gate_value(key, text);
                text = std::isinf(v) ? "inf" : fmt::format("{:.17g}", v);
                return std::string();
            } catch (const std::invalid_argument& e) {
                const std::string m = e.what();  // CLI11 puts the flag's name in front
                return m.rfind(key + ": ", 0) == 0 ? m.substr(key.size() + 2) : m;
            }
        },
        "", "gate value");
}

std::vector<CLI::Option*> add_gate_options(CLI::App* cmd, CompareArgs& a) {
    struct Flag {
        const char* key;
        double* value;
        const char* help;
    };
    const Flag flags[] = {
        {"fail", &a.gate.fail,
         "FAIL when more than --fail-percent % of pixels have |B-A| > T (default 1e-6)"},
        {"warn", &a.gate.warn, "WARN likewise with --warn-percent (default 1e-6)"},
        {"fail-percent", &a.gate.fail_percent,
         "Percent of pixels allowed over --fail, 0-100 (default 0)"},
        {"warn-percent", &a.gate.warn_percent,
         "Percent of pixels allowed over --warn, 0-100 (default 0)"},
        {"hard-fail", &a.gate.hard_fail, "FAIL when any |B-A| > T (default off; inf or off: off)"},
        {"hard-warn", &a.gate.hard_warn, "WARN when any |B-A| > T (default off; inf or off: off)"},
        {"fail-relative", &a.gate.fail_relative,
         "A value exceeds --fail only if also |B-A|/max(|A|,floor) > R (default off = 0)"},
        {"warn-relative", &a.gate.warn_relative, "Likewise for --warn"},
        {"fail-flip", &a.gate.fail_flip, "FAIL when the mean FLIP exceeds T (default off)"},
        {"warn-flip", &a.gate.warn_flip, "WARN when the mean FLIP exceeds T (default off)"},
        {"allow-failures", &a.gate.allow_failures,
         "idiff -allowfailures: pass the fail tests when at most N pixels exceed --fail, by any "
         "amount (default 0: off)"},
    };
    std::vector<CLI::Option*> options;
    for (const Flag& f : flags)
        options.push_back(cmd->add_option(std::string("--") + f.key, *f.value, f.help)
                              ->transform(gate_value(f.key)));
    options.push_back(
        cmd->add_option(
               "--mask-gate", a.mask_gates,
               "Per-mask gate MASK:KEY=VALUE[,KEY=VALUE...], e.g. "
               "interior:fail=1e-5,fail-percent=0; "
               "masks all interior silhouette background lit shadowed; starts from the global gate")
            ->check([](const std::string& spec) {
                try {
                    cmp::GateSet scratch;
                    cmp::apply_gate_spec(scratch, spec);
                } catch (const std::invalid_argument& e) {
                    return std::string(e.what());
                }
                return std::string();
            }));
    cmd->add_flag("--allow-nonfinite", a.allow_nonfinite,
                  "Do not fail on NaN/Inf pixels (still reported)");
    return options;
}

/// idiff's options that shadecheck does not take, each refused with why.
void add_refused_idiff_options(CLI::App* cmd) {
    const std::pair<const char*, const char*> refused[] = {
        {"--idiff-failrelative",
         "idiff's -failrelative is relative to the mean of |A| and |B|; shadecheck's "
         "--fail-relative R is relative to max(|A|, 0.01) (docs/compare.md)"},
        {"--idiff-warnrelative",
         "idiff's -warnrelative is relative to the mean of |A| and |B|; shadecheck's "
         "--warn-relative R is relative to max(|A|, 0.01) (docs/compare.md)"},
    };
    for (const auto& [name, why] : refused) {
        const std::string message = why;
        cmd->add_option(name, "")->group("")->check(
            CLI::Validator([message](std::string&) { return message; }, "", ""));
    }
    // idiff's -p takes no value: refused when met.
    cmd->add_flag_callback(
           "--idiff-p",
           [] {
               throw CLI::ValidationError(
                   "-p",
                   "idiff's -p (Yee's perceptual test) is not implemented; for a perceptual "
                   "gate use --fail-flip (FLIP, docs/compare.md)");
           })
        ->group("");
}

void add_output_options(CLI::App* cmd, CompareArgs& a) {
    cmd->add_option("-o,--diff", a.diff,
                    "idiff -o: write A-B (or |A-B| with --diff-abs), times --diff-scale, as an "
                    "image of the format the extension names (.exr: 32-bit float)");
    cmd->add_flag("--diff-abs", a.diff_options.absolute,
                  "idiff -abs: the difference image is |A-B|");
    cmd->add_option("--diff-scale", a.diff_options.scale,
                    "idiff -scale: multiply the difference image by this factor (default 1)");
    cmd->add_flag("--diff-nonzero", a.diff_nonzero,
                  "idiff -od: write the difference image only when some value differs");
    cmd->add_option("--scale", a.scale, "Full scale of the error maps (default: the max |B-A|)");
    cmd->add_option("--maps", a.maps, "Write abs.png, signed.png, flip.png into this folder");
    cmd->add_option("--json", a.json, "Write every metric, gate and the verdict as JSON");
    cmd->add_option("--html", a.html, "Write an HTML report folder (open DIR/index.html)");
    cmd->add_option("--junit", a.junit, "Write a JUnit XML file with this comparison");
    cmd->add_option("--name", a.name, "Test case name in JUnit (default 'A vs B')");
    cmd->add_option("--out", a.out,
                    "Folder mode (A and B folders): write DIR/results.json, DIR/junit.xml, "
                    "DIR/index.html and each pair's HTML report under DIR/pairs/");
    cmd->add_flag("-a,--all-subimages", a.all_subimages,
                  "idiff -a: compare every subimage and MIP level; refused (exit 4) when a file "
                  "has more than one, since only the first is read");
    auto* quiet = cmd->add_flag("-q,--quiet", a.quiet, "Print only the verdict");
    cmd->add_flag("-v,--verbose", a.verbose,
                  "Print every mask's metrics, the inputs' hashes, gain and shift")
        ->excludes(quiet);
}

}  // namespace

Run add_compare_command(CLI::App& app) {
    auto a = std::make_shared<CompareArgs>();
    CLI::App* cmd = app.add_subcommand(
        "compare",
        "Compare image B against reference A (exit 0 pass, 1 warn, 2 fail, 3 mismatch, 4 I/O)");
    cmd->add_option("a", a->a,
                    "Reference image (EXR, PNG, HDR, TIFF, ...), or a folder of them (folder mode)")
        ->required();
    cmd->add_option("b", a->b, "Image to check against A, or a folder: images paired by path")
        ->required();
    cmd->add_option("--max-pixels", a->max_pixels,
                    "Refuse images with more pixels than this before reading them (default 8192^2)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--channels", a->channels,
                    "Channels to compare (default: the R, G, B, A, Y present)")
        ->delimiter(',');
    const std::vector<CLI::Option*> gate_flags = add_gate_options(cmd, *a);
    add_refused_idiff_options(cmd);
    auto* fidelity = cmd->add_option(
        "--fidelity", a->fidelity,
        "Gate by this fidelity table (the FILE.fidelity.json `reference` writes), region by "
        "region as validate does, instead of --fail and the other global gates");
    for (CLI::Option* g : gate_flags) fidelity->excludes(g);
    cmd->add_option("--scene", a->scene,
                    "With --fidelity: the scene, for validate's exact regions (object ids, "
                    "shadow edges, the pixels each light reaches)")
        ->needs(fidelity);
    cmd->add_option("--mask", a->mask,
                    "User mask image: compare only pixels whose first channel > 0.5");
    cmd->add_option("--object-id", a->object_id,
                    "Object-id image (channel objectId, else the first) for the masks");
    cmd->add_option("--ignore-edges", a->options.ignore_edges,
                    "Leave out pixels within N px of a silhouette");
    cmd->add_option("--relative-floor", a->options.relative_floor,
                    "Relative error is |B-A|/max(|A|, floor) (default 0.01)");
    cmd->add_option("--psnr-peak", a->options.psnr_peak, "PSNR peak value (default 1.0)");
    cmd->add_option("--ppd", a->options.ppd, "FLIP pixels per degree (default 67.02)");
    cmd->add_option("--flip-exposure", a->options.flip_exposure,
                    "EV of the fixed tone map of HDR inputs for FLIP and SSIM (default 0)");
    cmd->add_flag("--hdr-flip", a->options.hdr_flip,
                  "HDR inputs: HDR-FLIP, the max of FLIP over NVIDIA's automatic exposure range "
                  "from A's luminance, instead of one fixed exposure (SSIM keeps it)");
    cmd->add_flag("--no-flip", a->no_flip, "Skip FLIP");
    cmd->add_flag("--no-ssim", a->no_ssim, "Skip SSIM");
    cmd->add_flag("--no-shift", a->no_shift, "Skip the shift estimate");
    add_output_options(cmd, *a);
    return [a] { return run_compare(*a); };
}

std::vector<std::string> idiff_spellings(int argc, char** argv) {
    // idiff 2.4's flags (src/idiff/idiff.cpp) and the options that mean the same.
    static const std::map<std::string, std::string> alias = {
        {"-fail", "--fail"},
        {"-failpercent", "--fail-percent"},
        {"-hardfail", "--hard-fail"},
        {"-warn", "--warn"},
        {"-warnpercent", "--warn-percent"},
        {"-hardwarn", "--hard-warn"},
        {"-allowfailures", "--allow-failures"},
        {"-failrelative", "--idiff-failrelative"},
        {"-warnrelative", "--idiff-warnrelative"},
        {"-p", "--idiff-p"},
        {"-abs", "--diff-abs"},
        {"-scale", "--diff-scale"},
        {"-od", "--diff-nonzero"},
    };
    std::vector<std::string> args(argv, argv + argc);
    if (args.size() < 2 || args[1] != "compare") return args;
    for (std::size_t i = 2; i < args.size() && args[i] != "--"; ++i)
        if (const auto it = alias.find(args[i]); it != alias.end()) args[i] = it->second;
    return args;
}

}  // namespace shadecheck::cli
