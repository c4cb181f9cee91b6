#!/usr/bin/env python3
"""The examples are written from shadecheck's documentation, not its code.

No file under examples/ may include a shadecheck header (an #include whose
path starts with one of the repository's source folders, or names a file of
the repository outside examples/), and no CMake file there may name a
shadecheck target (a name from an add_library or add_executable outside
examples/, or anything spelled shadecheck::...), nor reach outside examples/
with a relative path. Exit 1 names every offence.

`--self-test` plants each offence in a scratch tree and checks that it is
found, and that a clean tree passes.
"""
import pathlib
import re
import sys
import tempfile

SOURCE_FOLDERS = {"util", "scene", "renderer", "compare", "exporters", "reference", "validate",
                  "cli", "tests", "bench", "fuzz"}
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]')
TARGET_DEF = re.compile(r'\b(?:add_library|add_executable)\s*\(\s*([A-Za-z0-9_.+-]+)')
TOKEN = re.compile(r'[A-Za-z0-9_.+:-]+')
CPP_SUFFIXES = {".h", ".hpp", ".hh", ".c", ".cc", ".cpp", ".cxx", ".inl"}


def cmake_files(root: pathlib.Path):
    return [f for f in root.rglob("*")
            if f.is_file() and (f.name == "CMakeLists.txt" or f.suffix == ".cmake")]


def shadecheck_targets(root: pathlib.Path, examples: pathlib.Path) -> set:
    targets = set()
    for f in cmake_files(root):
        if examples in f.parents or "build" in f.relative_to(root).parts[:1]:
            continue
        targets.update(TARGET_DEF.findall(f.read_text(errors="replace")))
    return targets


def without_comments(cmake_text: str) -> str:
    return "\n".join(line.split("#", 1)[0] for line in cmake_text.splitlines())


def offences(root: pathlib.Path) -> list:
    examples = root / "examples"
    if not examples.is_dir():
        return [f"{examples}: no examples folder"]
    targets = shadecheck_targets(root, examples)
    bad = []
    for f in sorted(examples.rglob("*")):
        if not f.is_file():
            continue
        rel = f.relative_to(root)
        text = f.read_text(errors="replace")
        if f.suffix in CPP_SUFFIXES:
            for n, line in enumerate(text.splitlines(), 1):
                m = INCLUDE.match(line)
                if not m:
                    continue
                header = m.group(1)
                first = header.split("/", 1)[0]
                in_repo = (root / header).is_file() and examples not in (root / header).parents
                if first in SOURCE_FOLDERS or in_repo or "shadecheck" in header:
                    bad.append(f"{rel}:{n}: includes the shadecheck header {header}")
        if f.name == "CMakeLists.txt" or f.suffix == ".cmake":
            for n, line in enumerate(without_comments(text).splitlines(), 1):
                for token in TOKEN.findall(line):
                    if token.startswith("shadecheck::") or token in targets:
                        bad.append(f"{rel}:{n}: names the shadecheck target {token}")
                if "../" in line or "PROJECT_SOURCE_DIR}/.." in line:
                    bad.append(f"{rel}:{n}: reaches outside examples/: {line.strip()}")
    return bad


def self_test() -> int:
    def tree(base: pathlib.Path, source: str, cmake: str) -> pathlib.Path:
        (base / "examples" / "x").mkdir(parents=True)
        (base / "util").mkdir()
        (base / "util" / "error.h").write_text("#pragma once\n")
        (base / "util" / "CMakeLists.txt").write_text("add_library(shadecheck_util error.cpp)\n")
        (base / "examples" / "x" / "main.cpp").write_text(source)
        (base / "examples" / "x" / "CMakeLists.txt").write_text(cmake)
        return base

    clean_cpp = "#include <vector>\n#include <nlohmann/json.hpp>\nint main() {}\n"
    clean_cmake = ("# shadecheck_util is named in a comment only\n"
                   "add_executable(x main.cpp)\n"
                   "target_link_libraries(x PRIVATE nlohmann_json::nlohmann_json)\n")
    cases = [
        ("clean", clean_cpp, clean_cmake, 0),
        ("a layer header", '#include "util/error.h"\n', clean_cmake, 1),
        ("a shadecheck header by name", '#include <shadecheck/x.h>\n', clean_cmake, 1),
        ("a shadecheck target", clean_cpp, "target_link_libraries(x shadecheck_util)\n", 1),
        ("a shadecheck:: alias", clean_cpp, "target_link_libraries(x shadecheck::scene)\n", 1),
        ("a path outside", clean_cpp, "include_directories(../../util)\n", 1),
    ]
    failed = 0
    for name, cpp, cmake, expected in cases:
        with tempfile.TemporaryDirectory() as d:
            found = offences(tree(pathlib.Path(d), cpp, cmake))
        ok = len(found) == expected
        print(f"self-test: {name}: {len(found)} offence(s), expected {expected}: "
              f"{'ok' if ok else 'WRONG'} {found}")
        failed += not ok
    return 1 if failed else 0


def main(argv: list) -> int:
    if argv[1:] == ["--self-test"]:
        return self_test()
    if len(argv) != 2:
        print("usage: check_independent.py ROOT | --self-test", file=sys.stderr)
        return 2
    root = pathlib.Path(argv[1]).resolve()
    bad = offences(root)
    for b in bad:
        print(b)
    files = sum(1 for f in (root / "examples").rglob("*") if f.is_file())
    if bad:
        print(f"{len(bad)} offence(s): the examples must be written from the docs alone")
        return 1
    print(f"examples/: {files} files, no shadecheck header included, no shadecheck target named")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
