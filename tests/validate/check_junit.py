#!/usr/bin/env python3
"""Reads a validate junit.xml back with a real XML parser (xml.etree) and
checks it against the console's summary: the totals of <testsuites> are the
sums of its suites and the numbers of the summary's "junit:" line; every
comparison's case has a real time; every <failure> and <error> carries its
metrics and the paths of its maps and cites no command-line flag; render
times are <properties>. Usage: check_junit.py JUNIT_XML SUMMARY_TXT.
Exit 0 when all holds, 1 with the reasons otherwise."""
import re
import sys
import xml.etree.ElementTree as ET


def main(junit, summary_file):
    problems = []
    root = ET.parse(junit).getroot()
    if root.tag != "testsuites":
        problems.append(f"root is <{root.tag}>, expected <testsuites>")
    totals = {"tests": 0, "failures": 0, "errors": 0, "skipped": 0}
    for suite in root.findall("testsuite"):
        cases = suite.findall("testcase")
        counted = {
            "tests": len(cases),
            "failures": sum(len(c.findall("failure")) for c in cases),
            "errors": sum(len(c.findall("error")) for c in cases),
            "skipped": sum(len(c.findall("skipped")) for c in cases),
        }
        for key, n in counted.items():
            if int(suite.get(key)) != n:
                problems.append(f"{suite.get('name')}: {key}={suite.get(key)}, counted {n}")
            totals[key] += n
        scene = suite.get("name").startswith("scene.")
        for case in cases:
            name = f"{suite.get('name')}/{case.get('name')}"
            compared = not case.findall("skipped") and not case.findall("error")
            if scene and compared and float(case.get("time")) <= 0:
                problems.append(f"{name}: time {case.get('time')}, expected > 0")
            for bad in case.findall("failure") + case.findall("error"):
                text = bad.text or ""
                if re.search(r"(^|\s)--[a-z]", bad.get("message", "")):
                    problems.append(f"{name}: its message cites a flag: {bad.get('message')}")
                if bad.tag == "failure":
                    for needed in ("metrics:", "gate.png", "abs.png", "region "):
                        if needed not in text:
                            problems.append(f"{name}: the failure's text lacks '{needed}'")
        if scene and suite.find("properties/property") is None:
            problems.append(f"{suite.get('name')}: no <properties> (render times)")
    for key, n in totals.items():
        if int(root.get(key)) != n:
            problems.append(f"<testsuites {key}={root.get(key)}>, its suites hold {n}")
    with open(summary_file, encoding="utf-8") as f:
        summary = f.read()
    m = re.search(r"junit: (\d+) tests, (\d+) failures, (\d+) errors, (\d+) skipped", summary)
    if not m:
        problems.append("the summary has no 'junit:' counts")
    else:
        console = dict(zip(("tests", "failures", "errors", "skipped"), map(int, m.groups())))
        for key, n in console.items():
            if int(root.get(key)) != n:
                problems.append(f"the console says {n} {key}, junit.xml {root.get(key)}")
    for p in problems:
        print("FAILED:", p)
    if not problems:
        print(f"junit.xml agrees with the summary: {totals}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
