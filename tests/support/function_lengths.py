#!/usr/bin/env python3
"""Lists the C++ functions longer than a limit (120 lines by default) in the given folders.

A brace-matching scan, no compiler: comments, string and character literals (raw strings too) and preprocessor
lines are blanked first; then every `{` at namespace or class scope whose declaration has a parameter list opens a
function, which ends at its matching `}`. A lambda or local class inside a function counts as part of that function;
a lambda initialising a namespace-scope variable counts as a function of its own. A function's length is the number
of lines from the first line of its declaration to its closing brace, both included.

Usage: function_lengths.py [--limit N] [--allow FILE] ROOT [FOLDER ...]
Exit status 1 if a function over the limit is not allowed; each is printed as `path:line: name N lines`.
--allow names a file of `path name` lines (paths relative to ROOT): functions that may stay over the limit for now,
each printed as a note; an allowed function that is no longer over the limit is noted too, to be taken off the list.
"""

import argparse
import os
import re
import sys

SOURCE_SUFFIXES = (".cpp", ".cc", ".h", ".hpp")


def source_files(root, folders):
    """(path relative to root, text) of every C++ source and header below the folders, in a stable order."""
    for folder in folders:
        for dirpath, dirs, files in os.walk(os.path.join(root, folder)):
            dirs.sort()
            for file in sorted(files):
                if file.endswith(SOURCE_SUFFIXES):
                    path = os.path.join(dirpath, file)
                    with open(path, encoding="utf-8", errors="replace") as f:
                        yield os.path.relpath(path, root), f.read()


def blank_non_code(text, literals=None):
    """`text` with comments, literals and preprocessor lines replaced by spaces (newlines kept, so lines match).
    With a list `literals`, appends (line, text) of every string literal outside comments and directives."""
    out = []
    i, n = 0, len(text)
    at_line_start = True
    while i < n:
        c = text[i]
        if at_line_start and c == "#":
            j = i
            while j < n and text[j] != "\n":  # a directive, with its backslash continuations
                j += 2 if text[j] == "\\" and j + 1 < n else 1
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
            continue
        if c == "\n":
            at_line_start = True
            out.append(c)
            i += 1
            continue
        if not c.isspace():
            at_line_start = False
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == "R" and text.startswith('"', i + 1) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            m = re.match(r'R"([^(\s]*)\(', text[i:])
            if not m:
                out.append(c)
                i += 1
                continue
            end = text.find(")" + m.group(1) + '"', i + m.end())
            j = n if end < 0 else end + len(m.group(1)) + 2
            if literals is not None:
                literals.append((text.count("\n", 0, i) + 1, text[i + m.end():max(end, i + m.end())]))
            out.append('""' + re.sub(r"[^\n]", " ", text[i + 2:j]))
            i = j
        elif c in "\"'":
            if c == "'" and i > 0 and text[i - 1].isalnum():  # a digit separator: 3'000'000
                out.append(" ")
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            if literals is not None and c == '"':
                literals.append((text.count("\n", 0, i) + 1, text[i + 1:j]))
            out.append(c + " " * (j - i - 1) + c)
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def strip_template_heads(decl):
    """The declaration without its `template <...>` prefixes."""
    while True:
        m = re.match(r"\s*template\s*<", decl)
        if not m:
            return decl
        depth, i = 1, m.end()
        while i < len(decl) and depth:
            depth += {"<": 1, ">": -1}.get(decl[i], 0)
            i += 1
        decl = decl[i:]


def depth_zero(decl):
    """`decl` with the inside of every (), [] or {} group removed (the outermost brackets kept: "f(int x)" -> "f()")."""
    depth, out = 0, []
    for c in decl:
        if c in "([{":
            if depth == 0:
                out.append(c)
            depth += 1
        elif c in ")]}":
            depth -= 1
            if depth == 0:
                out.append(c)
        elif depth == 0:
            out.append(c)
    return "".join(out)


def classify(decl):
    """What a `{` at namespace or class scope opens, from the declaration before it."""
    decl = strip_template_heads(decl)
    words = re.findall(r"[A-Za-z_]\w*", decl)
    first = words[0] if words else ""
    if first in ("namespace", "extern"):
        return "scope"
    if first in ("class", "struct", "union") and "(" not in decl.split(":")[0]:
        return "scope"
    if first == "enum":
        return "block"
    outside = depth_zero(decl)
    if "=" in re.sub(r"operator\s*\S+", "", outside) or outside.rstrip().endswith("="):
        return "function" if re.search(r"\]\s*(\(|\{|$|mutable)", decl) else "block"
    if "(" in decl:
        return "function"
    return "block"


def function_name(decl):
    head = strip_template_heads(decl).split("(")[0]
    names = re.findall(r"[~A-Za-z_][\w:~<>,]*(?:operator\s*\S+)?", head)
    return names[-1] if names else "(lambda)"


def functions(code):
    """(name, first line, last line) of every function in the blanked source `code`."""
    found = []
    line_of = [0] * (len(code) + 1)
    line = 1
    for k, c in enumerate(code):
        line_of[k] = line
        if c == "\n":
            line += 1
    line_of[len(code)] = line

    def match_brace(i):
        depth = 0
        for j in range(i, len(code)):
            if code[j] == "{":
                depth += 1
            elif code[j] == "}":
                depth -= 1
                if depth == 0:
                    return j
        return len(code) - 1

    def scan(start, end):
        decl_start = start
        i = start
        while i < end:
            c = code[i]
            if c in ";}":
                decl_start = i + 1
            elif c == ":" and re.search(r"\b(public|private|protected)\s*$", code[decl_start:i]):
                decl_start = i + 1
            elif c == "{":
                decl = code[decl_start:i]
                kind = classify(decl)
                close = match_brace(i)
                if kind == "function" and re.search(r"\)[^()]*:[^:]", depth_zero(decl) + " ") and \
                        re.search(r"[\w>]\s*$", decl) and not re.search(r"\)\s*(const|noexcept|override|final|\s)*$", decl):
                    i = close + 1  # a member's brace initialiser in a constructor's initialiser list
                    continue
                if kind == "scope":
                    scan(i + 1, close)
                elif kind == "function":
                    first = decl_start + len(decl) - len(decl.lstrip())
                    found.append((function_name(decl), line_of[first], line_of[close]))
                decl_start = close + 1
                i = close + 1
                continue
            i += 1

    scan(0, len(code))
    return found


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--limit", type=int, default=120)
    parser.add_argument("--allow", help="file of 'path name' lines allowed over the limit")
    parser.add_argument("root")
    parser.add_argument("folders", nargs="*", default=["src", "cli", "python"])
    args = parser.parse_args()

    allowed = set()
    if args.allow:
        with open(args.allow, encoding="utf-8") as f:
            for raw in f:
                raw = raw.split("#")[0].strip()
                if raw:
                    path, name = raw.split()
                    allowed.add((path, name))

    failures, notes, seen_allowed = [], [], set()
    for rel, text in source_files(args.root, args.folders):
        for name, first, last in functions(blank_non_code(text)):
            length = last - first + 1
            if length <= args.limit:
                continue
            entry = f"{rel}:{first}: {name} {length} lines"
            if (rel, name) in allowed:
                seen_allowed.add((rel, name))
                notes.append(entry + " (allowed for now)")
            else:
                failures.append(entry)
    for path, name in sorted(allowed - seen_allowed):
        notes.append(f"{path}: {name} is on the allowed list but not over {args.limit} lines: take it off the list")
    for line in notes:
        print("note: " + line)
    for line in failures:
        print("error: " + line)
    print(f"{len(failures)} function(s) over {args.limit} lines" if failures else f"every function is at most {args.limit} lines")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
