#!/usr/bin/env bash
# Draws the strokes of each style's test case (tests/sketch/cases/*.json) on
# the body into docs/sketch/STYLE.png, for docs/sketch.md. Run after a build:
#   scripts/sketch_pictures.sh [build/release/drape]
set -euo pipefail
cd "$(dirname "$0")/.."
drape=${1:-build/release/drape}
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
mkdir -p docs/sketch
for f in tests/sketch/cases/*.json; do
  style=$(basename "$f" .json)
  "$drape" sketch "$f" -o "$scratch/$style.drape" --png "docs/sketch/$style.png" > /dev/null
  echo "wrote docs/sketch/$style.png"
done
# The README's whole loop for one drape: the wrap-around's strokes become a
# script, and the script is draped (about a minute).
"$drape" sketch tests/sketch/cases/wrap_around.json -o "$scratch/my_wrap.drape" > /dev/null
"$drape" run "$scratch/my_wrap.drape" -q -o "$scratch/my_wrap.glb" --png docs/sketch/wrap_around_draped.png
echo "wrote docs/sketch/wrap_around_draped.png"
