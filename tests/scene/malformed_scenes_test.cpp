// Every file in tests/data/malformed/ must be refused with a message that names
// the file, the JSON path (the substring in expected.tsv) and a line:column
// inside the file. expected.tsv is also read by the CLI tests: two
// tab-separated columns, no header.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "scene/error.h"
#include "scene/loader.h"

namespace {

namespace fs = std::filesystem;

const fs::path malformed_dir = fs::path(SHADECHECK_TEST_DATA) / "malformed";

struct Expectation {
    std::string file;
    std::string substring;
};

std::vector<Expectation> read_expectations() {
    std::ifstream in(malformed_dir / "expected.tsv");
    REQUIRE(in);
    std::vector<Expectation> out;
    std::string line;
    while (std::getline(in, line)) {
        INFO("expected.tsv line: " << line);
        const std::size_t tab = line.find('\t');
        REQUIRE(tab != std::string::npos);
        REQUIRE(line.find('\t', tab + 1) == std::string::npos);
        REQUIRE(tab > 0);
        REQUIRE(tab + 1 < line.size());
        out.push_back({line.substr(0, tab), line.substr(tab + 1)});
    }
    return out;
}

std::optional<shadecheck::ParseError> load_error(const fs::path& file) {
    try {
        shadecheck::scene::load_scene(file);
    } catch (const shadecheck::ParseError& e) {
        return e;
    }
    return std::nullopt;
}

std::vector<std::string> lines_of(const fs::path& file) {
    std::ifstream in(file);
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
}

}  // namespace

TEST_CASE("malformed scenes: expected.tsv has two tab-separated columns, each file once") {
    const std::vector<Expectation> expectations = read_expectations();
    CHECK(expectations.size() >= 25);
    std::set<std::string> files;
    for (const Expectation& e : expectations) {
        INFO(e.file);
        CHECK(files.insert(e.file).second);
        CHECK(fs::is_regular_file(malformed_dir / e.file));
        // Otherwise the message check below would pass on the file name alone.
        CHECK(e.file.find(e.substring) == std::string::npos);
    }
}

TEST_CASE("malformed scenes: every .json in the malformed folder is listed in expected.tsv") {
    std::set<std::string> listed;
    for (const Expectation& e : read_expectations()) listed.insert(e.file);
    int json_files = 0;
    for (const fs::directory_entry& entry : fs::directory_iterator(malformed_dir)) {
        if (entry.path().extension() != ".json") continue;
        ++json_files;
        INFO(entry.path().filename().string());
        CHECK(listed.count(entry.path().filename().string()) == 1);
    }
    CHECK(json_files >= 25);
}

TEST_CASE("malformed scenes: each is refused naming the file, the JSON path and line:column") {
    for (const Expectation& e : read_expectations()) {
        const fs::path file = malformed_dir / e.file;
        INFO(e.file);
        const std::optional<shadecheck::ParseError> error = load_error(file);
        REQUIRE(error);
        const std::string what = error->what();
        INFO(what);
        CHECK_THAT(what, Catch::Contains(file.string()));
        CHECK_THAT(what, Catch::Contains(e.substring));

        const shadecheck::SourceLocation& where = error->where();
        REQUIRE(where.line > 0);
        REQUIRE(where.column > 0);
        CHECK_THAT(what, Catch::Contains(file.string() + ":" + std::to_string(where.line) + ":" +
                                         std::to_string(where.column) + ": "));
        // The position lies inside the file (column one past the end at most).
        const std::vector<std::string> lines = lines_of(file);
        if (lines.empty()) {
            CHECK(where.line == 1);
            CHECK(where.column == 1);
        } else {
            REQUIRE(where.line <= static_cast<int>(lines.size()));
            CHECK(where.column <= static_cast<int>(lines[where.line - 1].size()) + 1);
        }
    }
}
