#!/usr/bin/env bash
# The README's pictures (docs/images/*.png), made by the CLI from the sample meshes.
# Usage: scripts/readme-images.sh [CLI]   (default build/conformod)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cli=${1:-$root/build/conformod} meshes=$root/data/meshes out=$root/docs/images
mkdir -p "$out"
face=(--corners 610,106,2303,14923 --width 360)
"$cli" render "$meshes/disk_face_bff.obj" "${face[@]}" --iso 10 --png "$out/face-checkerboard.png" >/dev/null
"$cli" module "$meshes/disk_face_bff.obj" "${face[@]}" --png "$out/face-rectangle.png" >/dev/null
"$cli" module "$meshes/multi4_face_alex_eyes_mouth_choi.obj" --width 360 --png "$out/alex-circle-domain.png" >/dev/null
