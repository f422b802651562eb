#!/usr/bin/env bash
# ./run demo: the default scene end to end. Usage: demo.sh PATH/TO/loom [FRAMES]
# A 1 m sheet dropped on a sphere, starting from a two-triangle square (as in the paper): adaptive
# anisotropic remeshing every frame, implicit dynamics, proximity repulsion and friction, exact
# CCD with impact zones, separation after remeshing, the invariant checker on every frame. About
# four minutes on two cores. Leaves frames, telemetry, a summary and a rendered montage.
set -euo pipefail
loom="$1"; shift || true
frames="${1:-100}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="$here/out/demo"
run="$out/sheet_on_sphere"
rm -rf "$out"
mkdir -p "$out"
"$loom" run "$here/experiments/scenes/sheet_on_sphere.json" --out "$run" --frames "$frames"
"$loom" render "$run" --count 6 >/dev/null
"$loom" check "$run/frames/$(printf '%05d' "$frames").obj"
echo
echo "demo: frames       $run/frames/ (cloth NNNNN.obj with vt = material coordinates, obstacle_0_NNNNN.obj)"
echo "demo: telemetry    $run/telemetry.jsonl (one JSON object per frame)"
echo "demo: summary      $run/summary.json"
echo "demo: pictures     $run/render/montage.png (one PNG per rendered frame; faces.png, time_per_frame.png)"
echo "demo: compare with the uniform baseline: $loom run $here/experiments/scenes/sheet_on_sphere.json --uniform --out $out/uniform"
