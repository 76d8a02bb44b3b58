#!/usr/bin/env bash
# Judges a solver change over several runs instead of one. A style's result
# flips with any change to the solver (which run crosses itself more, which
# passes its `expect` lines, is chance from one resolution to the next:
# docs/solver.md), so one run before and one after says little. This runs
# each style at draft quality at each of a few resolutions near draft's,
# prints a row a run (wall time, crossing triangle pairs, cloth vertices in
# the body, worst edge strain, expect lines failed) and the totals, to be
# compared with the same command on the build before the change
# (DRAPE=path/to/other/drape bench/style_spread.sh).
#
#   bench/style_spread.sh
#   bench/style_spread.sh --styles "lungi sari_monk" --resolutions "4.6cm 5.4cm"
#   options: --styles "..." (default: lungi sari_monk dhoti_pleated
#            dhoti_tucked_back), --resolutions "..." (default: 4.6cm 5.4cm),
#            --timeout S (per run, default 300), -o DIR (default
#            build/bench-spread)
set -euo pipefail
cd "$(dirname "$0")/.."

drape=${DRAPE:-build/release/drape}
out=build/bench-spread
timeout_s=300
styles="lungi sari_monk dhoti_pleated dhoti_tucked_back"
resolutions="4.6cm 5.4cm"
while [ $# -gt 0 ]; do
  case "$1" in
    --styles) styles=$2; shift 2 ;;
    --resolutions) resolutions=$2; shift 2 ;;
    --timeout) timeout_s=$2; shift 2 ;;
    -o) out=$2; shift 2 ;;
    -h|--help) sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench/style_spread.sh: unknown option \`$1\` (see --help)" >&2; exit 2 ;;
  esac
done
[ -x "$drape" ] || scripts/setup.sh
mkdir -p "$out"

reports=()
printf '%-18s %-7s %8s %9s %7s %7s  %s\n' style res wall_s crossings in_body strain failed
for style in $styles; do
  for res in $resolutions; do
    report="$out/$style.$res.json"
    rm -f "$report"
    rc=0
    timeout "$timeout_s" "$drape" run "$style" -q --quality draft --set "resolution=$res" -o "$out/$style.$res.glb" \
      --no-png --report "$report" >"$out/$style.$res.log" 2>&1 || rc=$?
    if [ ! -f "$report" ]; then
      printf '%-18s %-7s %8s %9s %7s %7s  %s\n' "$style" "$res" - - - - "no report (exit $rc; see $out/$style.$res.log)"
      continue
    fi
    reports+=("$report")
    python3 - "$report" "$style" "$res" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))
failed = [e["text"] for e in r["expectations"] if not e["passed"]]
if not r["completed"]:
    failed.insert(0, "did not complete")
print("%-18s %-7s %8.1f %9d %7d %6.0f%%  %s" % (sys.argv[2], sys.argv[3], r["wall_seconds"], r["self_intersections"],
                                             r["penetration"]["count"], 100 * r["strain"]["max"], "; ".join(failed) or "-"))
EOF
  done
done
[ ${#reports[@]} -gt 0 ] || exit 1
python3 - "${reports[@]}" <<'EOF'
import json, sys
rs = [json.load(open(f)) for f in sys.argv[1:]]
failing = sum(1 for r in rs if not r["completed"] or any(not e["passed"] for e in r["expectations"]))
print("total: %d runs, %.1f s, %d crossing pairs, %d vertices in the body, %d runs with an expect line failed"
      % (len(rs), sum(r["wall_seconds"] for r in rs), sum(r["self_intersections"] for r in rs),
         sum(r["penetration"]["count"] for r in rs), failing))
EOF
