#!/usr/bin/env python3
"""Fails when a Catch2 test name holds a ';'.

CMake splits a list at ';', so catch_discover_tests turns such a name into two
ctest entries whose filters match no test case: Catch2 then exits 0 with "No
tests ran" and ctest counts a pass for a test that never ran.
Usage: check_test_names.py TESTS_DIR
"""
import pathlib
import re
import sys

NAME = re.compile(r'TEST_CASE\(\s*((?:"(?:[^"\\]|\\.)*"\s*)+)')
PIECE = re.compile(r'"((?:[^"\\]|\\.)*)"')

bad = []
for path in sorted(pathlib.Path(sys.argv[1]).rglob("*.cpp")):
    text = path.read_text(encoding="utf-8")
    for m in NAME.finditer(text):
        name = "".join(PIECE.findall(m.group(1)))
        if ";" in name:
            line = text.count("\n", 0, m.start()) + 1
            bad.append(f"{path}:{line}: test name holds ';' (CMake splits it, and neither half runs): {name}")
for b in bad:
    print(b)
print(f"{len(bad)} test names with ';'")
sys.exit(1 if bad else 0)
