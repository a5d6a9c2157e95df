#!/bin/sh
# Regenerates tests/data/module_json/NAME.json (the `module --json` contract references) with the given CLI,
# for the cases of tests/data/module_json/cases.tsv. Usage: scripts/module_json_references.sh path/to/conformod
set -eu
cli=$(realpath "$1")
dir=$(cd "$(dirname "$0")/../tests/data/module_json" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
grep -v '^#' "$dir/cases.tsv" | while IFS="$(printf '\t')" read -r name generate module; do
  # shellcheck disable=SC2086  # the option lists are word lists
  (cd "$tmp" && "$cli" generate $generate "$name.obj" > /dev/null && "$cli" module "$name.obj" $module --json) \
    > "$dir/$name.json"
done
