#!/usr/bin/env bash
# Builds the libFuzzer harnesses (clang-14, -fsanitize=fuzzer,address,undefined; only the readers' and the
# cleaning's sources) in BUILD_DIR and runs each for SECONDS. Exits non-zero on the first crash, leak, timeout
# or sanitizer report; the input that caused it is in BUILD_DIR/artifacts/. The growing corpus is kept in
# BUILD_DIR/corpus/<target> (seeded from tests/fuzz/corpus and the bad-input corpus).
# Compiles and fuzzes FUZZ_JOBS (default: the number of cores) at a time: each fuzzer is one process on one core.
#   usage: tests/fuzz/run-fuzz.sh BUILD_DIR SECONDS [obj off ply stl clean]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
out=$1
seconds=$2
shift 2
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(obj off ply stl clean)
CXX=${FUZZ_CXX:-clang++-14}
mkdir -p "$out/obj" "$out/artifacts"
flags=(-std=c++20 -O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,address,undefined
       -fno-sanitize-recover=undefined -I"$root/include" -I/usr/include/eigen3)
readers=(src/errors.cpp src/file_checks.cpp src/mesh/polygon_soup.cpp src/mesh/reader_tokens.cpp src/mesh/read_obj.cpp src/mesh/read_off.cpp
         src/mesh/read_ply.cpp src/mesh/read_stl.cpp)
cleaning=(src/mesh/triangle_mesh.cpp src/mesh/load_mesh.cpp src/mesh/surface_mesh.cpp src/mesh/topology.cpp
          src/mesh/polygon_triangulation.cpp src/mesh/exact_weld.cpp)

object() {  # compiles $1 (relative to the root) unless its object is newer than it and every header
  local src=$1 obj="$out/obj/$(echo "$1" | tr / _).o" extra=("${@:2}")
  if [ ! -f "$obj" ] || [ -n "$(find "$root/$src" "$root/include" "$root/src/mesh" -newer "$obj" -name '*.[ch]*' -print -quit)" ]; then
    "$CXX" "${flags[@]}" "${extra[@]}" -c "$root/$src" -o "$obj"
  fi
  echo "$obj"
}

build() {  # build TARGET
  local t=$1 objs=()
  for s in "${readers[@]}"; do objs+=("$(object "$s")"); done
  if [ "$t" = clean ]; then
    for s in "${cleaning[@]}"; do objs+=("$(object "$s")"); done
    objs+=("$(object tests/fuzz/fuzz_clean.cpp)")
  else
    local h="$out/obj/fuzz_reader_$t.o"
    [ -f "$h" ] && [ "$h" -nt "$here/fuzz_reader.cpp" ] ||
      "$CXX" "${flags[@]}" "-DFUZZ_EXTENSION=\".$t\"" -c "$here/fuzz_reader.cpp" -o "$h"
    objs+=("$h")
  fi
  "$CXX" -fsanitize=fuzzer,address,undefined "${objs[@]}" -o "$out/fuzz_$t"
}

seed() {  # seed TARGET: the committed seeds plus the bad-input corpus of that format
  local t=$1
  local dir="$out/corpus/$t"
  mkdir -p "$dir"
  if [ "$t" = clean ]; then  # first byte: format (0 obj, 1 off, 2 ply, 3 stl) and bit 4 = --weld exact
    local i=0
    for f in "$root"/tests/data/bad/*.{obj,off,ply,stl} "$root"/tests/data/layouts/*.{obj,off,ply,stl} \
             "$here"/corpus/*/*; do
      [ -f "$f" ] || continue
      case "$f" in *.obj) b=0 ;; *.off) b=1 ;; *.ply) b=2 ;; *.stl) b=3 ;; *) continue ;; esac
      [ $((i % 2)) -eq 1 ] && b=$((b + 4))
      { printf "\\$(printf %o $b)"; head -c 16384 "$f"; } > "$dir/seed_$i"
      i=$((i + 1))
    done
  else
    for f in "$root"/tests/data/bad/*."$t" "$root"/tests/data/layouts/*."$t" "$here/corpus/$t"/*; do
      [ -f "$f" ] && [ "$(stat -c %s "$f")" -le 16384 ] && cp -n "$f" "$dir/" || true
    done
  fi
}

fuzz() {  # fuzz TARGET: runs it for SECONDS; prints its stats, or its report and fails
  local t=$1
  echo "== fuzz_$t: $seconds s" >&2
  if ! nice -n "${FUZZ_NICE:-0}" "$out/fuzz_$t" -max_total_time="$seconds" -dict="$here/mesh.dict" -max_len=16384 \
       -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$out/artifacts/$t-" \
       "$out/corpus/$t" 2> "$out/fuzz_$t.log"; then
    tail -n 40 "$out/fuzz_$t.log" >&2
    return 1
  fi
  grep -E "^stat::number_of_executed_units|^#[0-9]+.*DONE|cov:" "$out/fuzz_$t.log" | tail -n 2 >&2
}

parallel=${FUZZ_JOBS:-$(nproc)}
each() {  # each FUNCTION ARG...: FUNCTION ARG for every ARG, FUZZ_JOBS at a time; fails if one failed (then starts no more)
  local f=$1 a
  shift
  rm -f "$out/.failed"
  for a in "$@"; do
    while [ "$(jobs -rp | wc -l)" -ge "$parallel" ]; do wait -n || true; done
    [ -e "$out/.failed" ] && break
    { set +e; (set -e; "$f" "$a"); [ $? -eq 0 ] || touch "$out/.failed"; } &
  done
  wait
  [ ! -e "$out/.failed" ]
}
compile() { object "$1" > /dev/null; }
prepare() { build "$1"; seed "$1"; }
# The objects the harnesses share first (build() then finds them up to date), then each harness, then the runs.
sources=("${readers[@]}")
printf '%s\n' "${targets[@]}" | grep -qx clean && sources+=("${cleaning[@]}" tests/fuzz/fuzz_clean.cpp)
each compile "${sources[@]}"
each prepare "${targets[@]}"
each fuzz "${targets[@]}"
