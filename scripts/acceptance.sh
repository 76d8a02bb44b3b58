#!/usr/bin/env bash
# Acceptance: every standard style on every built-in body preset and on the
# real bodies in ../shared/bodies, as `drape run` drapes them. Prints one row
# per run: style, body, PASS or FAIL (and why), wall time, triangles.
#
# A run passes when it completes, every `expect` line passes, no cloth
# triangles intersect, no cloth vertex is deeper in the body than the
# thickness, and no edge is stretched past the material's strain limit.
#
# Long: at the styles' own resolution a run takes minutes (the toga far
# more), so this is not part of scripts/test.sh. It builds drape if it is
# not built (scripts/setup.sh), and needs python3 to read the JSON reports.
#
#   scripts/acceptance.sh                        everything, default settings
#   scripts/acceptance.sh --styles "lungi wrap_around" --bodies "default slim"
#   scripts/acceptance.sh --quality draft --timeout 300   (a draft: 5 cm)
#   options: --quality Q, --set NAME=VALUE (repeatable), --timeout S (per run,
#            default 3600), --styles "...", --bodies "..." (preset names or
#            mesh files), -o DIR (reports and .glb files; default
#            build/acceptance)
set -euo pipefail
cd "$(dirname "$0")/.."

drape=${DRAPE:-build/release/drape}
out=build/acceptance
timeout_s=3600
quality=""
sets=()
styles=""
bodies=""
while [ $# -gt 0 ]; do
  case "$1" in
    --quality) quality=$2; shift 2 ;;
    --set) sets+=(--set "$2"); shift 2 ;;
    --timeout) timeout_s=$2; shift 2 ;;
    --styles) styles=$2; shift 2 ;;
    --bodies) bodies=$2; shift 2 ;;
    -o) out=$2; shift 2 ;;
    -h|--help) sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "acceptance: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[ -x "$drape" ] || scripts/setup.sh
command -v python3 > /dev/null || { echo "acceptance: python3 is needed to read the reports" >&2; exit 2; }

if [ -z "$styles" ]; then
  styles=$("$drape" list | awk '{print $1}')
fi
if [ -z "$bodies" ]; then
  bodies="default slim broad tall short child"
  for f in ../shared/bodies/Quaternius_Superhero_Female_FullBody_notex.glb \
           ../shared/bodies/Quaternius_Superhero_Male_FullBody_notex.glb \
           ../shared/bodies/makehuman_base_body_tri.obj; do
    if [ -f "$f" ]; then bodies="$bodies $f"; else echo "acceptance: $f not found; skipped" >&2; fi
  done
fi
args=()
[ -n "$quality" ] && args+=(--quality "$quality")
args+=("${sets[@]+"${sets[@]}"}")

mkdir -p "$out"
table="$out/acceptance.md"
{
  echo "| style | body | result | wall s | triangles | why not |"
  echo "|---|---|---|---|---|---|"
} > "$table.tmp"
cat "$table.tmp"
failed=0
for style in $styles; do
  for body in $bodies; do
    if [ -f "$body" ]; then
      body_args=(--body "$body")
      body_name=$(basename "$body" | sed 's/\.[^.]*$//')
    else
      body_args=(--preset "$body")
      body_name=$body
    fi
    base="$out/$style.$body_name"
    rc=0
    timeout "$timeout_s" "$drape" run "$style" "${body_args[@]}" "${args[@]}" -q --no-png \
      -o "$base.glb" --report "$base.json" > "$base.log" 2>&1 || rc=$?
    row=$(python3 - "$base.json" "$rc" "$timeout_s" "$style" "$body_name" <<'EOF'
import json, sys
path, rc, limit, style, body = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5]
why = []
wall = tris = "-"
if rc == 124:
    why.append(f"stopped after {limit} s")
elif rc > 1:
    why.append(f"drape exited {rc} (see {path[:-5]}.log)")
else:
    try:
        r = json.load(open(path))
        wall, tris = f"{r['wall_seconds']:.0f}", str(r['triangles'])
        if not r.get("completed", False): why.append("did not complete")
        why += [f"expect {e['text']}: {e['detail']}" for e in r["expectations"] if not e["passed"]]
        if r["self_intersections"] > 0: why.append(f"{r['self_intersections']} crossing triangle pairs")
        if r["penetration"]["count"] > 0: why.append(f"{r['penetration']['count']} vertices in the body")
        if r["strain"]["max"] > r["strain"]["limit"] + 1e-9:
            why.append(f"strain {100 * r['strain']['max']:.0f}% (limit {100 * r['strain']['limit']:.0f}%)")
    except (OSError, ValueError, KeyError) as e:
        why.append(f"no readable report ({e})")
print(f"| {style} | {body} | {'FAIL' if why else 'PASS'} | {wall} | {tris} | {'; '.join(why)} |")
EOF
)
    echo "$row" | tee -a "$table.tmp"
    case "$row" in *"| FAIL |"*) failed=$((failed + 1)) ;; esac
  done
done
mv "$table.tmp" "$table"
echo "acceptance: $failed run(s) failed; the table is in $table" >&2
[ "$failed" -eq 0 ]
