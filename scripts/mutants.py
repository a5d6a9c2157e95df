#!/usr/bin/env python3
"""`make mutants`: apply each documented mutation of the mathematics, one at a time, and check a test kills it.

A mutant is a marker comment in the source, on the line(s) just above the line it mutates:

    // mutant <name> [<ctest regex>]: "<exact original text>" -> "<replacement>"

The original text must occur exactly once on the next line that is not itself a marker, so a mutant whose code
moved or changed fails the run instead of silently mutating nothing. For each mutant the script writes the
mutation, rebuilds (incrementally, in its own build folder) the test executables whose tests match the regex,
runs those tests (never the JSON snapshot, which fails on any change right or wrong), restores the file and
records which tests failed. It exits non-zero if a mutant survives, its original is not found, it does not
compile, or the unmutated tests fail. docs/mutants.md describes the list and how to add a mutant.
"""

import argparse
import json
import os
import re
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

MARKER = re.compile(r'^\s*//\s*mutant\s+(?P<name>[\w.-]+)\s+\[(?P<tests>[^\]]*)\]:\s*"(?P<orig>.*)"\s*->\s*"(?P<repl>.*)"\s*$')
SOURCE_DIRS = ("src", "include", "cli")
SOURCE_SUFFIXES = (".cpp", ".h", ".hpp")
# The JSON contract snapshot: it notices every change, so it proves nothing about the mathematics.
EXCLUDED_TESTS = "ModuleJsonContract"


@dataclass
class Mutant:
    name: str
    tests: str
    original: str
    replacement: str
    path: str
    marker_line: int  # 1-based
    target_line: int = 0
    error: str = ""
    killers: list = field(default_factory=list)
    ran: int = 0
    seconds: float = 0.0


def find_mutants(root):
    mutants = []
    for top in SOURCE_DIRS:
        for dirpath, _, files in os.walk(os.path.join(root, top)):
            for f in sorted(files):
                if not f.endswith(SOURCE_SUFFIXES):
                    continue
                path = os.path.join(dirpath, f)
                with open(path, encoding="utf-8") as fh:
                    lines = fh.read().split("\n")
                for i, line in enumerate(lines):
                    if "mutant" not in line:
                        continue
                    m = MARKER.match(line)
                    if not m:
                        if re.match(r"^\s*//\s*mutant\s", line):
                            mutants.append(Mutant("?", "", "", "", os.path.relpath(path, root), i + 1,
                                                  error="marker does not parse"))
                        continue
                    mu = Mutant(m["name"], m["tests"], m["orig"], m["repl"], os.path.relpath(path, root), i + 1)
                    j = i + 1
                    while j < len(lines) and MARKER.match(lines[j]):
                        j += 1
                    if j >= len(lines) or lines[j].count(mu.original) != 1:
                        mu.error = "original text not found exactly once on line %d" % (j + 1)
                    mu.target_line = j + 1
                    mutants.append(mu)
    names = [m.name for m in mutants]
    for m in mutants:
        if names.count(m.name) > 1 and not m.error:
            m.error = "duplicate mutant name"
    return sorted(mutants, key=lambda m: m.name)


def run(cmd, cwd=None, quiet=True):
    return subprocess.run(cmd, cwd=cwd, stdout=subprocess.PIPE if quiet else None, stderr=subprocess.STDOUT,
                          text=True)


def configure(root, build, jobs):
    if not os.path.exists(os.path.join(build, "CMakeCache.txt")):
        args = ["cmake", "-S", root, "-B", build, "-DCMAKE_BUILD_TYPE=Release",
                "-DCMAKE_CXX_COMPILER_LAUNCHER=ccache", "-DCONFORMOD_VIEWER=OFF", "-DCONFORMOD_BUILD_BENCH=OFF",
                "-DCONFORMOD_BUILD_PYTHON=OFF"]
        if os.environ.get("CONFORMOD_MESH_DIR"):
            args.append("-DCONFORMOD_MESH_DIR=" + os.environ["CONFORMOD_MESH_DIR"])
        out = run(args)
        if out.returncode:
            sys.exit("mutants: cmake configure failed:\n" + out.stdout[-3000:])


def build(build_dir, targets, jobs):
    return run(["cmake", "--build", build_dir, "-j", str(jobs), "--target", *targets])


def test_executables(root, regex):
    """Test executables (tests/test_*.cpp) defining a test whose Suite.Name matches the regex as ctest -R would."""
    pattern = re.compile(regex)
    targets = []
    for f in sorted(os.listdir(os.path.join(root, "tests"))):
        if not (f.startswith("test_") and f.endswith(".cpp")):
            continue
        with open(os.path.join(root, "tests", f), encoding="utf-8") as fh:
            names = re.findall(r"\bTEST(?:_F|_P)?\(\s*(\w+)\s*,\s*(\w+)", fh.read())
        if any(pattern.search("%s.%s" % n) and not re.search(EXCLUDED_TESTS, n[0]) for n in names):
            targets.append(f[:-4])
    return targets


def run_tests(build_dir, regex, jobs):
    """Names of the failed tests and the number run."""
    junit = os.path.join(build_dir, "mutant-tests.xml")
    if os.path.exists(junit):
        os.remove(junit)
    run(["ctest", "-R", regex, "-E", EXCLUDED_TESTS, "-j", str(jobs), "--output-junit", junit,
         "--timeout", "600"], cwd=build_dir)
    if not os.path.exists(junit):
        return None, 0
    cases = ET.parse(junit).getroot().iter("testcase")
    failed, n = [], 0
    for c in cases:
        n += 1
        if c.get("status") == "fail" or c.find("failure") is not None:
            failed.append(c.get("name"))
    return sorted(failed), n


def apply(root, mutant):
    path = os.path.join(root, mutant.path)
    with open(path, encoding="utf-8") as fh:
        text = fh.read()
    lines = text.split("\n")
    lines[mutant.target_line - 1] = lines[mutant.target_line - 1].replace(mutant.original, mutant.replacement)
    with open(path, "w", encoding="utf-8") as fh:
        fh.write("\n".join(lines))
    return text


def restore(root, mutant, text):
    with open(os.path.join(root, mutant.path), "w", encoding="utf-8") as fh:
        fh.write(text)


def report_line(m):
    where = "%s:%d" % (m.path, m.target_line or m.marker_line)
    if m.error:
        return "| %s | %s | **%s** | |" % (m.name, where, m.error)
    status = "killed" if m.killers else "**survived**"
    return "| %s | %s | %s by %d of %d tests (%.0f s) | %s |" % (
        m.name, where, status, len(m.killers), m.ran, m.seconds, ", ".join(m.killers[:6]) +
        (", …" if len(m.killers) > 6 else ""))


def main():
    # A stopped run must still restore the mutated file (the `finally` below): SIGTERM and SIGINT (ignored in
    # background jobs by default) become exceptions.
    def stop(signum, frame):
        raise SystemExit("mutants: stopped by signal %d" % signum)
    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGINT, stop)
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--build", default=os.path.join(root, "build-mutants"))
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--only", help="regex over mutant names")
    p.add_argument("--list", action="store_true", help="list the mutants and check their originals, build nothing")
    p.add_argument("--report", help="write the markdown table here")
    a = p.parse_args()
    a.build = os.path.abspath(a.build)  # ctest runs inside it: a relative junit path would land one level deeper
    mutants = find_mutants(root)
    if a.only:
        mutants = [m for m in mutants if re.search(a.only, m.name)]
    if a.list:
        for m in mutants:
            print("%-28s %s:%d  (%s)%s" % (m.name, m.path, m.target_line, m.tests, "  ERROR: " + m.error if m.error else ""))
        return 1 if any(m.error for m in mutants) else 0
    configure(root, a.build, a.jobs)
    start = time.time()
    valid = [m for m in mutants if not m.error]
    # The unmutated build of every executable the mutants need; their tests must pass, or a failure under a
    # mutant would prove nothing.
    # (One ctest run per distinct regex: ctest's regular expressions hold at most ten groups, too few for a union.)
    regexes = sorted({m.tests for m in valid})
    needed = sorted({t for r in regexes for t in test_executables(root, r)})
    out = build(a.build, needed, a.jobs)
    if out.returncode:
        sys.exit("mutants: the unmutated build failed:\n" + out.stdout[-3000:])
    n = 0
    for regex in regexes:
        failed, ran = run_tests(a.build, regex, a.jobs)
        if failed is None or failed or ran == 0:
            sys.exit("mutants: unmutated tests of %s fail or none run (%s); fix them first" % (regex, ", ".join(failed or [])))
        n += ran
    print("unmutated: %d test runs pass (%.0f s)" % (n, time.time() - start), flush=True)
    for m in valid:
        t0 = time.time()
        targets = test_executables(root, m.tests)
        if not targets:
            m.error = "no test matches (%s)" % m.tests
            continue
        text = apply(root, m)
        try:
            out = build(a.build, targets, a.jobs)
            if out.returncode:
                m.error = "does not compile"
            else:
                failed, m.ran = run_tests(a.build, m.tests, a.jobs)
                m.killers = failed or []
                if m.ran == 0:
                    m.error = "no test ran"
        finally:
            restore(root, m, text)
        m.seconds = time.time() - t0
        print(report_line(m), flush=True)
    # Leave the build folder unmutated (the restored sources rebuild from ccache).
    build(a.build, needed, a.jobs)
    table = ["| mutant | mutated line | result | killed by (JSON snapshot excluded) |", "|---|---|---|---|"]
    table += [report_line(m) for m in mutants]
    summary = "%d mutants, %d killed, %d survived, %d errors; %.0f s" % (
        len(mutants), sum(1 for m in mutants if m.killers and not m.error),
        sum(1 for m in mutants if not m.killers and not m.error), sum(1 for m in mutants if m.error),
        time.time() - start)
    print("\n".join(table) + "\n\n" + summary)
    if a.report:
        with open(a.report, "w", encoding="utf-8") as fh:
            fh.write("\n".join(table) + "\n\n" + summary + "\n")
    return 0 if all(m.killers and not m.error for m in mutants) else 1


if __name__ == "__main__":
    sys.exit(main())
