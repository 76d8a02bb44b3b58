#!/usr/bin/env bash
# The standard library's speed bars (issue 7), measured: every style on the
# built-in default body at normal quality and its own resolution, and at
# draft quality, one run at a time. Prints one row per run: style, quality,
# triangles, the wall time of the whole command (what a user waits: compile,
# drape, files) and of the draping alone (the report's), the bar, and
# whether the command met it (the toga's bar also asks for at least 40 000
# triangles). A run stopped by the timeout has not
# met its bar; a run that completes but fails its `expect` lines still
# counts for speed, and says so.
#
# Long (the toga at normal quality takes many minutes): not part of
# scripts/test.sh. Run on an otherwise idle machine, or the times say more
# about the other work than about drape.
#
#   bench/styles.sh                              every style, both qualities
#   bench/styles.sh --styles "lungi kshatriya" --qualities draft --timeout 120
#   options: --styles "...", --qualities "normal draft", --timeout S (per
#            run, default 900), -o DIR (reports; default build/bench-styles)
set -euo pipefail
cd "$(dirname "$0")/.."

drape=${DRAPE:-build/release/drape}
out=build/bench-styles
timeout_s=900
styles=""
qualities="normal draft"
while [ $# -gt 0 ]; do
  case "$1" in
    --styles) styles=$2; shift 2 ;;
    --qualities) qualities=$2; shift 2 ;;
    --timeout) timeout_s=$2; shift 2 ;;
    -o) out=$2; shift 2 ;;
    -h|--help) sed -n '2,19p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench/styles.sh: unknown option \`$1\` (see --help)" >&2; exit 2 ;;
  esac
done
[ -x "$drape" ] || scripts/setup.sh
[ -n "$styles" ] || styles=$("$drape" list | awk '{print $1}')
mkdir -p "$out"

printf '%-18s %-7s %9s %9s %9s %6s  %s\n' style quality triangles command_s drape_s bar_s result
for style in $styles; do
  for quality in $qualities; do
    if [ "$quality" = draft ]; then bar=30
    elif [ "$style" = toga_virilis ]; then bar=180
    else bar=90
    fi
    report="$out/$style.$quality.json"
    rm -f "$report"
    start=$(date +%s.%N)
    rc=0
    timeout "$timeout_s" "$drape" run "$style" -q --quality "$quality" -o "$out/$style.$quality.glb" --no-png \
      --report "$report" >"$out/$style.$quality.log" 2>&1 || rc=$?
    wall=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { print b - a }')
    if [ ! -f "$report" ]; then
      why="not done"
      [ "$rc" = 124 ] && why="stopped at the ${timeout_s} s timeout"
      printf '%-18s %-7s %9s %9.1f %9s %6s  %s\n' "$style" "$quality" "-" "$wall" "-" "$bar" "MISSED ($why, exit $rc)"
      continue
    fi
    python3 - "$report" "$bar" "$style" "$quality" "$wall" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))
bar, style, quality, wall = float(sys.argv[2]), sys.argv[3], sys.argv[4], float(sys.argv[5])
tris = r["triangles"]
notes = []
met = r["completed"] and wall < bar
if not r["completed"]:
    notes.append("did not complete")
if style == "toga_virilis" and quality == "normal" and tris < 40000:
    met = False
    notes.append("fewer than 40 000 triangles")
failed = [e["text"] for e in r["expectations"] if not e["passed"]]
if failed:
    notes.append("expect failed: " + "; ".join(failed))
print("%-18s %-7s %9d %9.1f %9.1f %6.0f  %s%s" % (style, quality, tris, wall, r["wall_seconds"], bar, "met" if met else "MISSED",
                                            " (" + ", ".join(notes) + ")" if notes else ""))
EOF
  done
done
