#!/usr/bin/env python3
"""Lists the string literals of the library (src/, include/) that name a command-line flag (`--name`).

The library speaks in request fields (errors.h: RequestField, FieldText); the front ends name them as flags or
keywords. Exit status 1 if any literal names a flag; each is printed as `path:line: "literal"`.
Usage: flag_names_in_library.py ROOT [FOLDER ...]
"""

import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from function_lengths import blank_non_code, source_files  # noqa: E402

FLAG = re.compile(r"(^|[^\w-])--[a-z]")


def main():
    root = sys.argv[1]
    folders = sys.argv[2:] or ["src", "include"]
    found = []
    for rel, text in source_files(root, folders):
        literals = []
        blank_non_code(text, literals)
        found += [f'{rel}:{line}: "{literal}"' for line, literal in literals if FLAG.search(literal)]
    for line in found:
        print("error: " + line)
    print(f"{len(found)} literal(s) name a command-line flag" if found else "no literal names a command-line flag")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
