#!/usr/bin/env bash
# `make run`: the main job on generated surfaces with exact answers, then on the real scans.
# Usage: scripts/run-samples.sh CLI OUT_DIR MESH_DIR
set -euo pipefail
cli=$1 out=$2 meshes=$3
mkdir -p "$out"

summarize() {  # reads `module --json` on stdin; $1 label, $2 exact value or "-"
  python3 -c '
import json, sys
label, exact = sys.argv[1], sys.argv[2]
j = json.load(sys.stdin)
m, (lo, hi) = j["module"], j["bounds"]
err = "%.1e" % (abs(m - float(exact)) / float(exact)) if exact != "-" else "-"
ok = "" if exact == "-" else ("  bracket holds exact" if lo <= float(exact) <= hi else "")
print("%-34s %8d  %-13s %.9f  [%.6f, %.6f]  %-8s %6.3f s%s" % (label, j["input"]["vertices"], j["method"], m, lo, hi, err,
      j["timings_s"]["total"], ok))' "$1" "$2"
}

printf '%-34s %8s  %-13s %-11s  %-22s  %-8s %s\n' surface vertices method module bounds rel.err time
gen() {  # $1 label, $2 kind, rest: generate options
  local label=$1 kind=$2; shift 2
  local info corners exact
  info=$("$cli" generate "$kind" "$out/$label.obj" "$@")
  exact=${EXACT:-$(python3 -c 'import json,sys; print(json.load(sys.stdin).get("exact_module","-"))' <<<"$info")}
  corners=$(python3 -c 'import json,sys; c=json.load(sys.stdin).get("corners"); print(",".join(map(str,c)) if c else "")' <<<"$info")
  if [ -n "$corners" ]; then
    "$cli" module "$out/$label.obj" --corners "$corners" --json --map "$out/$label.map.obj" | summarize "$label" "$exact"
  else
    "$cli" module "$out/$label.obj" --json --map "$out/$label.map.obj" | summarize "$label" "$exact"
  fi
}
gen rectangle-2x1 rectangle --width 2 --height 1 -n 64
gen bent-rectangle bent-rectangle --width 3 --height 1 --radius 1 -n 96
gen disk-0-1-2.5-4 disk --angles 0,1,2.5,4 --max-edge 0.02
gen hemisphere cap --angles 0,1,2.5,4 --z-cut 0 --max-edge 0.02
# Schwarz–Christoffel values from docs/math.md "Quadrilateral" (the generator cannot know them)
EXACT=1.17336589158553 gen polygon-7+5i_-1+2i polygon --A 7,5 --B -1,2 --max-edge 0.06
EXACT=0.71853428024898 gen polygon-8+3i_-1+i polygon --A 8,3 --B -1,1 --max-edge 0.06
gen cylinder cylinder --radius 1 -H 1.5 -n 256
gen cone-frustum frustum --R1 0.5 --R2 1 --slant 1 -n 400
gen catenoid catenoid --waist 1 -H 1 -n 400

# Surfaces of higher genus: a closed genus-3 pretzel, Silhol's L-shaped origami (exact Ω = (i/3)[[5,-4],[-4,5]] up to
# Sp(4, Z)), and an annulus through its Schottky double (a torus, τ = i·max(π/L, L/π), L = ln(1/r)).
echo
printf '%-34s %8s  %-6s %-44s %s\n' surface vertices genus "smallest energies [rigorous brackets]" "Im Omega (reduced)"
periodic() {  # $1 label, $2 mesh, rest: module options
  local label=$1 mesh=$2; shift 2
  "$cli" module "$mesh" --json "$@" | python3 -c '
import json, sys
j = json.load(sys.stdin); p = j["period_matrix"]; s = j["energy_spectrum"][:2]
spec = "  ".join("%.6f [%.6f, %.6f]" % (e["energy"], e["bounds"][0], e["bounds"][1]) for e in s)
im = "; ".join(" ".join("%.5f" % x for x in row) for row in p["reduced"]["im"])
print("%-34s %8d  %-6d %-44s %s" % (sys.argv[1], p["vertices"], p["genus"], spec, im))' "$label"
}
"$cli" generate pretzel "$out/pretzel-g3.obj" --genus 3 --max-edge 0.075 > /dev/null
periodic pretzel-genus-3 "$out/pretzel-g3.obj"
"$cli" generate square-tiled "$out/silhol-L3.obj" --surface L3 -n 4 > /dev/null
periodic "silhol-L3 (--lengths-from uv)" "$out/silhol-L3.obj" --lengths-from uv
periodic "cylinder via --method double" "$out/cylinder.obj" --method double

if [ -d "$meshes" ]; then
  echo
  for f in "$meshes"/disk_*.obj "$meshes"/annulus_*.obj; do
    "$cli" module "$f" --corners auto --json --uv "$out/$(basename "$f" .obj).uv.obj" 2>/dev/null | summarize "$(basename "$f")" -
  done
  f="$meshes/disk_face_bff.obj"
  "$cli" module "$f" --corners 610,106,2303,14923 --refine-to 1e-3 --json | summarize "face_bff 610,106,2303,14923 1e-3" -
  echo
  printf '%-34s %8s  %-13s %-11s  %-7s %-10s %s\n' surface vertices method r1 circles roundness time
  for f in "$meshes"/multi*.obj "$meshes"/multi*.off; do
    [ -e "$f" ] || continue
    name=$(basename "$f"); name=${name%.*}
    "$cli" module "$f" --json --png "$out/$name.png" 2>/dev/null | python3 -c '
import json, sys
j = json.load(sys.stdin)
worst = max(c["roundness"] for c in j["circles"])
print("%-34s %8d  %-13s %.9f  %-7d %-10.1e %6.3f s" % (sys.argv[1], j["input"]["vertices"], j["method"], j["module"],
      len(j["circles"]), worst, j["timings_s"]["total"]))' "$name"
  done
  # The same library from Python (the module built beside the CLI).
  pydir="$(dirname "$cli")/python"
  if [ -d "$pydir" ]; then
    echo
    PYTHONPATH="$pydir" /usr/bin/python3 -c '
import sys, conformod as cm
r = cm.module_file(sys.argv[1], corners=[610, 106, 2303, 14923])
print("python: conformod.module_file(face_bff) ->", r)' "$meshes/disk_face_bff.obj"
  fi
else
  echo "run-samples: no real scans at $meshes (the repository's data/meshes; MESH_DIR=... to use another folder)" >&2
  exit 1
fi
echo
echo "maps, textured surfaces and circle-domain pictures written to $out"
