#!/usr/bin/env bash
# ./run demo: the best end-to-end thing Loom does today. Usage: demo.sh PATH/TO/loom
set -euo pipefail
loom="$1"; shift || true
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="$here/out/demo"
mkdir -p "$out"
"$loom" sheet --width 1 --height 1 --nx 16 --ny 16 -o "$out/sheet.obj"
"$loom" check "$out/sheet.obj"
"$loom" validate "$here/experiments/scenes/hanging_sheet.json"
echo "demo: outputs in $out"
