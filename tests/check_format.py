#!/usr/bin/env python3
"""Every C++ file of the project formatted as .clang-format says.

Runs clang-format-14 (Debian's clang-format package, Makefile PACKAGES) in
--dry-run --Werror mode over each .h/.cpp under the source folders and exits 1
naming every file it would change; `make format` applies it. Before the real
check the script proves it can fail: a planted, badly indented copy of a file
must be reported, or the check itself fails.
"""
import pathlib
import shutil
import subprocess
import sys
import tempfile

FOLDERS = ("util", "scene", "renderer", "exporters", "reference", "compare", "validate",
           "cli", "tests", "bench", "fuzz", "examples")


def clang_format() -> str:
    for name in ("clang-format-14", "clang-format"):
        path = shutil.which(name)
        if path:
            return path
    sys.exit("check_format: clang-format not found (Debian package clang-format; "
             "`make deps` installs it)")


def unformatted(tool: str, files: list, style_dir: pathlib.Path) -> list:
    bad = []
    # In batches, so that one command line never grows past the system's limit.
    for i in range(0, len(files), 64):
        batch = [str(f) for f in files[i:i + 64]]
        run = subprocess.run([tool, "--dry-run", "--Werror",
                              f"--style=file:{style_dir / '.clang-format'}"] + batch,
                             capture_output=True, text=True)
        for line in run.stderr.splitlines():
            if "error:" in line or "warning:" in line:
                name = line.split(":", 1)[0]
                if name not in bad:
                    bad.append(name)
        if run.returncode != 0 and not bad:
            sys.exit(f"check_format: {tool} failed: {run.stderr.strip()}")
    return bad


def main(root: pathlib.Path) -> int:
    tool = clang_format()
    files = sorted(f for d in FOLDERS for f in (root / d).rglob("*")
                   if f.suffix in (".h", ".cpp") and f.is_file())
    if not files:
        sys.exit(f"check_format: no C++ files under {root}")
    with tempfile.TemporaryDirectory() as tmp:
        planted = pathlib.Path(tmp) / "planted.cpp"
        planted.write_text("int  main( ){return 0 ;}\n")
        if unformatted(tool, [planted], root) != [str(planted)]:
            sys.exit("check_format: a planted unformatted file was not reported; "
                     "the check cannot fail")
    bad = unformatted(tool, files, root)
    for name in bad:
        print(f"not formatted: {name} (run `make format`)")
    print(f"check_format: {len(files)} files, {len(bad)} not formatted")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()))
