#!/usr/bin/env bash
# The paper's experiment in spirit, on the real scans: prints a markdown table of `conformod compare` results.
#  - the same face with different corner choices has different modules (reciprocity: a quarter turn gives 1/h);
#  - the face re-embedded by a rigid motion + scaling, or remeshed by midpoint (1-to-4) subdivision (the same
#    piecewise-linear surface, finer mesh), is recognised as the same conformal shape (brackets overlap);
#  - different faces are told apart (disjoint rigorous brackets).
# Then indexes every variant with labels and classifies the transformed copies by k-NN.
# Usage: scripts/shape-demo.sh BUILD_DIR [MESH_DIR]   (BUILD_DIR holds the conformod executable)
set -euo pipefail
build=${1:?usage: scripts/shape-demo.sh BUILD_DIR [MESH_DIR]}
meshes=${2:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/data/meshes}
cli="$build/conformod"
[ -x "$cli" ] || { echo "shape-demo: $cli not built" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# Rigid motion (rotation about (1,2,3), scale, translation) and midpoint subdivision of an OBJ/OFF, written as
# OBJ with the input vertices first, in input order, so input vertex ids (corners) stay valid.
python3 - "$meshes" "$work" <<'PY'
import math, sys
src, out = sys.argv[1], sys.argv[2]

def read(path):
    V, F = [], []
    with open(path) as f:
        for line in f:
            t = line.split()
            if not t: continue
            if t[0] == 'v': V.append(tuple(float(x) for x in t[1:4]))
            elif t[0] == 'f':
                ids = [int(x.split('/')[0]) - 1 for x in t[1:]]
                for k in range(1, len(ids) - 1): F.append((ids[0], ids[k], ids[k + 1]))
    return V, F

def write(path, V, F):
    with open(path, 'w') as f:
        f.writelines('v %.17g %.17g %.17g\n' % v for v in V)
        f.writelines('f %d %d %d\n' % (a + 1, b + 1, c + 1) for a, b, c in F)

def rigid(V, scale=3.7, angle=0.7, axis=(1, 2, 3), shift=(10.0, -4.0, 2.5)):
    n = math.sqrt(sum(a * a for a in axis)); x, y, z = (a / n for a in axis)
    c, s, C = math.cos(angle), math.sin(angle), 1 - math.cos(angle)
    R = [[c + x*x*C, x*y*C - z*s, x*z*C + y*s], [y*x*C + z*s, c + y*y*C, y*z*C - x*s], [z*x*C - y*s, z*y*C + x*s, c + z*z*C]]
    return [tuple(scale * sum(R[i][j] * v[j] for j in range(3)) + shift[i] for i in range(3)) for v in V]

def subdivide(V, F):
    V = list(V); mid = {}; G = []
    def m(a, b):
        k = (min(a, b), max(a, b))
        if k not in mid:
            mid[k] = len(V); V.append(tuple((V[a][i] + V[b][i]) / 2 for i in range(3)))
        return mid[k]
    for a, b, c in F:
        ab, bc, ca = m(a, b), m(b, c), m(c, a)
        G += [(a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca)]
    return V, G

def arc_corners(V, F, fractions):
    # Boundary loop (edges of one face), walked from its smallest vertex id; the vertices nearest to the given
    # fractions of its 3D length. The same rule on every disk: a labelling that is comparable across shapes.
    directed = {(F[k][i], F[k][(i + 1) % 3]) for k in range(len(F)) for i in range(3)}
    nxt = {a: b for (a, b) in directed if (b, a) not in directed}
    start = min(nxt); loop = [start]
    while nxt[loop[-1]] != start: loop.append(nxt[loop[-1]])
    dist = lambda a, b: math.dist(V[a], V[b])
    s = [0.0]
    for i in range(1, len(loop) + 1): s.append(s[-1] + dist(loop[i - 1], loop[i % len(loop)]))
    total = s[-1]
    return [loop[min(range(len(loop)), key=lambda i: abs(s[i] - f * total))] for f in fractions]

with open(f'{out}/skew_corners.tsv', 'w') as c:
    for name in ['disk_face_bff.obj', 'disk_face_dense_gpp.obj', 'disk_chinese_lion_choi.obj', 'disk_cowhead_bff.obj']:
        V, F = read(f'{src}/{name}')
        c.write('%s\t%s\n' % (name, ','.join(map(str, arc_corners(V, F, [0, 0.1, 0.5, 0.6])))))

for name in ['disk_face_bff.obj', 'annulus_face_sophie_mouth_choi.obj', 'multi4_face_mask_eyes_mouth_choi.obj']:
    V, F = read(f'{src}/{name}')
    stem = name[:-4]
    write(f'{out}/{stem}_rigid.obj', rigid(V), F)
    write(f'{out}/{stem}_sub1.obj', *subdivide(V, F))
PY

face="$meshes/disk_face_bff.obj"
sophie="$meshes/annulus_face_sophie_mouth_choi.obj"
skew() { awk -v f="$1" '$1 == f { print $2 }' "$work/skew_corners.tsv"; }
corners=$(skew disk_face_bff.obj)  # arc-length fractions 0, 0.1, 0.5, 0.6 from the smallest boundary id
IFS=, read -r c1 c2 c3 c4 <<< "$corners"
turned="$c2,$c3,$c4,$c1"

echo "| experiment | A | B | module A [bracket] | module B [bracket] | log distance [range] | equivalent |"
echo "|---|---|---|---|---|---|---|"
row() {  # label A B extra-args...
  local label=$1 a=$2 b=$3; shift 3
  local out
  if ! out=$("$cli" compare "$a" "$b" --json "$@" 2>"$work/err"); then
    echo "| $label | $(basename "$a") | $(basename "$b") | error: $(tail -1 "$work/err") | | | |"
    return
  fi
  python3 -c "
import json, sys
d = json.load(sys.stdin)
def mod(x):
    s = x['descriptor']; i = s['invariants'][0]; b = s['bounds']
    if b: return '%.5f [%.5f, %.5f]' % (i, b[0], b[1])
    return 'r1 = %.5f (%d invariants, roundness %.1e)' % (i, len(s['invariants']), s['quality'])
name = lambda p: p.split('/')[-1]
num = lambda x: 'inf' if x is None else '%.5f' % x
print('| %s | %s | %s | %s | %s | %s [%s, %s] | **%s** |' % ('$label', name(d['a']['path']), name(d['b']['path']),
      mod(d['a']), mod(d['b']), num(d['distance']), num(d['distance_bounds'][0]), num(d['distance_bounds'][1]), d['verdict']))" <<< "$out"
}
row "same face: corners at arc 0,.1,.5,.6 vs auto (0,.25,.5,.75)" "$face" "$face" --corners-a "$corners" --corners-b auto
row "same face: corners turned by one (p2,p3,p4,p1): h -> 1/h" "$face" "$face" --corners-a "$corners" --corners-b "$turned"
row "rigid motion + scale x3.7" "$face" "$work/disk_face_bff_rigid.obj" --corners "$corners"
row "midpoint subdivision (same PL surface)" "$face" "$work/disk_face_bff_sub1.obj" --corners "$corners"
for other in disk_face_dense_gpp disk_chinese_lion_choi disk_cowhead_bff; do
  row "different disk, same corner rule" "$face" "$meshes/$other.obj" --corners-a "$corners" --corners-b "$(skew $other.obj)"
done
row "annulus: rigid motion + scale x3.7" "$sophie" "$work/annulus_face_sophie_mouth_choi_rigid.obj"
row "annulus: midpoint subdivision" "$sophie" "$work/annulus_face_sophie_mouth_choi_sub1.obj"
row "annulus: mouth-open face vs planar amoeba" "$sophie" "$meshes/annulus_amoeba_planar_choi.obj"
mask="$meshes/multi4_face_mask_eyes_mouth_choi.obj"
row "circle domain (4 loops): rigid motion + scale" "$mask" "$work/multi4_face_mask_eyes_mouth_choi_rigid.obj"
row "circle domain (4 loops): midpoint subdivision" "$mask" "$work/multi4_face_mask_eyes_mouth_choi_sub1.obj"
row "circle domain: face mask vs alex face (4 loops)" "$mask" "$meshes/multi4_face_alex_eyes_mouth_choi.obj"

# The index: originals labelled by name, then the transformed copies classified by k-NN (k = 1).
db="$work/demo.db"
cp "$work/skew_corners.tsv" "$work/corners.tsv"
for f in disk_face_bff disk_face_dense_gpp disk_chinese_lion_choi disk_cowhead_bff; do
  "$cli" index add "$db" "$meshes/$f.obj" --label "$f" --corners-file "$work/corners.tsv" >/dev/null
done
for f in annulus_face_sophie_mouth_choi annulus_amoeba_planar_choi; do
  "$cli" index add "$db" "$meshes/$f.obj" --label "$f" >/dev/null
done
echo
echo "| query (not in the index) | k-NN label (k = 1) | distance | equivalent |"
echo "|---|---|---|---|"
for q in disk_face_bff_rigid disk_face_bff_sub1 annulus_face_sophie_mouth_choi_rigid annulus_face_sophie_mouth_choi_sub1; do
  c=()
  case $q in disk_*) c=(--corners "$corners");; esac
  "$cli" index classify "$db" "$work/$q.obj" -k 1 --json "${c[@]}" 2>/dev/null | python3 -c "
import json, sys
d = json.load(sys.stdin); n = d['neighbours'][0]
print('| %s | %s | %.2e | **%s** |' % ('$q', d['label'], n['distance'], n['verdict']))"
done
