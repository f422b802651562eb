#!/usr/bin/env bash
# ./run demo: the default scene end to end. Usage: demo.sh PATH/TO/loom [FRAMES]
# Today that is a 24x24 sheet draped over a sphere on a fixed mesh (implicit dynamics, exact
# CCD and impact zones, invariant checker every frame), rendered to a montage.
set -euo pipefail
loom="$1"; shift || true
frames="${1:-40}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="$here/out/demo"
rm -rf "$out"
mkdir -p "$out"
"$loom" run "$here/experiments/scenes/drape_fixed_mesh.json" --out "$out/drape" --frames "$frames"
"$loom" render "$out/drape" >/dev/null
"$loom" check "$out/drape/frames/$(printf '%05d' "$frames").obj"
echo
echo "demo: frames       $out/drape/frames/"
echo "demo: telemetry    $out/drape/telemetry.jsonl"
echo "demo: summary      $out/drape/summary.json"
echo "demo: pictures     $out/drape/render/montage.png (and one PNG per rendered frame, plots)"
