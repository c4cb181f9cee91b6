// The utility layer: bounded reads of regular files only, outputs that never
// replace a non-file, one temporary naming scheme, escaping, suggestions.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>

#include "util/atomic_write.h"
#include "util/error.h"
#include "util/escape.h"
#include "util/read_file.h"
#include "util/suggest.h"

namespace fs = std::filesystem;
using shadecheck::Error;
using shadecheck::ErrorKind;

namespace {

/// A fresh empty folder under the system's temporary folder, removed at the end.
struct ScratchDir {
    fs::path path;
    ScratchDir() {
        char tmpl[] = "/tmp/shadecheck-util-test-XXXXXX";
        path = ::mkdtemp(tmpl);
    }
    ~ScratchDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
};

ErrorKind kind_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.kind();
    }
    FAIL("no Error thrown");
    return ErrorKind::input;
}

std::string message_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    FAIL("no Error thrown");
    return {};
}

}  // namespace

TEST_CASE("util: read_regular_file returns a regular file's bytes") {
    ScratchDir dir;
    std::ofstream(dir.path / "a.txt", std::ios::binary) << std::string("abc\0def", 7);
    CHECK(shadecheck::read_regular_file(dir.path / "a.txt", "test file", 100) ==
          std::string("abc\0def", 7));
    CHECK(shadecheck::check_regular_file(dir.path / "a.txt", "test file", 7) == 7);
}

TEST_CASE("util: a file over the limit is refused, naming the limit and how to raise it") {
    ScratchDir dir;
    std::ofstream(dir.path / "big.txt") << std::string(101, 'x');
    const auto read = [&] {
        shadecheck::read_regular_file(dir.path / "big.txt", "test file", 100, "--max-bytes");
    };
    CHECK(kind_of(read) == ErrorKind::limit);
    CHECK_THAT(message_of(read), Catch::Contains("101 bytes") && Catch::Contains("limit of 100") &&
                                     Catch::Contains("--max-bytes") && Catch::Contains("big.txt"));
}

TEST_CASE("util: a FIFO, a device and a folder are refused at once, never read") {
    ScratchDir dir;
    REQUIRE(::mkfifo((dir.path / "fifo").c_str(), 0600) == 0);
    const auto start = std::chrono::steady_clock::now();
    const std::string fifo =
        message_of([&] { shadecheck::read_regular_file(dir.path / "fifo", "scene file", 1000); });
    CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(2));
    CHECK_THAT(fifo, Catch::Contains("a FIFO, not a regular file"));
    CHECK_THAT(message_of([] { shadecheck::read_regular_file("/dev/zero", "MTL file", 1000); }),
               Catch::Contains("/dev/zero: cannot read the MTL file: it is a character device"));
    CHECK_THAT(message_of([&] { shadecheck::check_regular_file(dir.path, "scene file", 1000); }),
               Catch::Contains("a folder"));
    CHECK_THAT(
        message_of([&] { shadecheck::read_regular_file(dir.path / "none", "scene file", 9); }),
        Catch::Contains("no such file"));
}

TEST_CASE("util: a link to a device is judged by what it points to") {
    ScratchDir dir;
    fs::create_symlink("/dev/zero", dir.path / "zero.obj");
    CHECK_THAT(message_of([&] {
                   shadecheck::read_regular_file(dir.path / "zero.obj", "OBJ file", 1 << 20);
               }),
               Catch::Contains("character device"));
}

TEST_CASE("util: an output never replaces a device, a FIFO, a folder or a link") {
    ScratchDir dir;
    REQUIRE(::mkfifo((dir.path / "fifo.json").c_str(), 0600) == 0);
    fs::create_directory(dir.path / "folder.json");
    fs::create_symlink(dir.path / "elsewhere.json", dir.path / "link.json");
    for (const char* name : {"fifo.json", "folder.json", "link.json"}) {
        const fs::path target = dir.path / name;
        const fs::file_type before = fs::symlink_status(target).type();
        CHECK(kind_of([&] { shadecheck::write_text_atomically(target, "{}"); }) == ErrorKind::io);
        CHECK(fs::symlink_status(target).type() == before);
    }
    CHECK_THAT(message_of([] { shadecheck::check_replaceable("/dev/null"); }),
               Catch::Contains("/dev/null: cannot write: it is a character device"));
    // Nothing was left behind: the folder holds only what the test made.
    CHECK(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator()) == 3);
}

TEST_CASE("util: write_text_atomically replaces a regular file and leaves no temporary") {
    ScratchDir dir;
    const fs::path target = dir.path / "out.json";
    std::ofstream(target) << "old";
    shadecheck::write_text_atomically(target, "new");
    CHECK(shadecheck::read_regular_file(target, "output", 10) == "new");
    CHECK(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator()) == 1);
}

TEST_CASE("util: a short write is an error naming the file and the system's reason") {
    // A file-size limit makes the kernel refuse the write (EFBIG) as a full
    // disk would (ENOSPC): the same checked-write path reports both.
    ScratchDir dir;
    const fs::path target = dir.path / "report.html";
    rlimit old{};
    REQUIRE(::getrlimit(RLIMIT_FSIZE, &old) == 0);
    const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
    rlimit small = old;
    small.rlim_cur = 10;
    REQUIRE(::setrlimit(RLIMIT_FSIZE, &small) == 0);
    const std::string message =
        message_of([&] { shadecheck::write_text_atomically(target, std::string(100000, 'x')); });
    ::setrlimit(RLIMIT_FSIZE, &old);
    std::signal(SIGXFSZ, old_handler);
    CHECK_THAT(message, Catch::Contains("report.html: cannot write: File too large"));
    CHECK(!fs::exists(target));
    CHECK(fs::is_empty(dir.path));
}

TEST_CASE("util: temporaries sit beside the target, hidden, keeping the extension, never equal") {
    const fs::path a = shadecheck::temporary_beside("/x/y/image.exr");
    const fs::path b = shadecheck::temporary_beside("/x/y/image.exr");
    CHECK(a.parent_path() == "/x/y");
    CHECK(a.extension() == ".exr");
    CHECK(a.filename().string().rfind(".image.tmp-", 0) == 0);
    CHECK(a != b);
}

TEST_CASE("util: html_escape leaves no markup and no attribute break") {
    CHECK(shadecheck::html_escape("x\"><svg onload=alert(1)>'&") ==
          "x&quot;&gt;&lt;svg onload=alert(1)&gt;&#39;&amp;");
    CHECK(shadecheck::xml_escape("a\x01<b>'\n") == "a&lt;b&gt;&apos;\n");
}

TEST_CASE("util: printable escapes control bytes and invalid UTF-8, keeps valid UTF-8") {
    CHECK(shadecheck::printable("ok\x1b[31mred\n") == "ok\\x1b[31mred\\x0a");
    CHECK(shadecheck::printable("csi \xc2\x9b") == "csi \\xc2\\x9b");
    CHECK(shadecheck::printable("caf\xc3\xa9") == "caf\xc3\xa9");
    CHECK(shadecheck::printable("bad\xff\xc3") == "bad\\xff\\xc3");
    CHECK(shadecheck::printable(std::string(10, 'a'), 4) == "aaaa…");
}

TEST_CASE("util: suggestions pick the nearest candidate") {
    CHECK(shadecheck::edit_distance("kitten", "sitting") == 3);
    CHECK(shadecheck::nearest("raytarce", {"raster", "raytrace", "auto"}) == "raytrace");
    CHECK(shadecheck::nearest("x", {}).empty());
}
