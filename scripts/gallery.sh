#!/usr/bin/env bash
# Regenerates docs/gallery.md and its pictures: every standard style draped
# on the default body. Run after changing a style, the solver or the body.
#   scripts/gallery.sh            default quality
#   QUALITY=draft scripts/gallery.sh
#   QUALITY=draft SET=resolution=5cm TIMEOUT=200 scripts/gallery.sh
#       coarse; a style still running after TIMEOUT seconds gets no picture
set -euo pipefail
cd "$(dirname "$0")/.."
drape=${DRAPE:-build/release/drape}
quality=${QUALITY:-normal}
set_arg=()
[ -n "${SET:-}" ] && set_arg=(--set "$SET")
limit=${TIMEOUT:-0}
[ -x "$drape" ] || scripts/setup.sh
mkdir -p docs/gallery
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
{
  echo "# Gallery"
  echo
  echo "Every style of the standard library on the default body, front, left side and back."
  echo "Made by \`scripts/gallery.sh\` (quality: $quality${SET:+, $SET}); regenerate it after a change."
  echo "Each says whether the style's own \`expect\` lines passed, and what they do not check: how many cloth triangle pairs cross, how many cloth vertices are deeper than the thickness in the body, and the worst edge strain (\`scripts/acceptance.sh\` runs every body)."
  echo
} > "$tmp/gallery.md"
for f in stdlib/*.drape; do
  name=$(basename "$f" .drape)
  [ "$name" = materials ] && continue
  echo "gallery: $name" >&2
  start=$(date +%s)
  status=passed
  rc=0
  timeout "$limit" "$drape" run "$f" -q --quality "$quality" "${set_arg[@]}" -o "$tmp/$name.glb" \
    --png "$tmp/$name.png" --report "$tmp/$name.json" > /dev/null 2>&1 || rc=$?
  secs=$(( $(date +%s) - start ))
  picture=yes
  case $rc in
    0) mv "$tmp/$name.png" "docs/gallery/$name.png" ;;
    124) status="no picture: still running after $limit s"; picture=no; rm -f "docs/gallery/$name.png" ;;
    *) if [ -f "$tmp/$name.png" ]; then mv "$tmp/$name.png" "docs/gallery/$name.png"; status="expectations failed"
         blew=$(sed -n 's/.*"blew_up_at_s": \([0-9.]*\).*/\1/p' "$tmp/$name.json")
         [ -n "$blew" ] && status="the cloth blew up at $(printf "%.1f" "$blew") s of cloth time and the run stopped there"
       else status="failed (exit $rc), no picture"; picture=no; rm -f "docs/gallery/$name.png"; fi ;;
  esac
  # What the expectations do not say: crossings, cloth in the body, strain.
  checks=""
  if [ "$picture" = yes ] && [ -f "$tmp/$name.json" ]; then
    crossings=$(sed -n 's/^ *"self_intersections": \([0-9]*\).*/\1/p' "$tmp/$name.json")
    inside=$(awk '/"penetration": \{/ {p = 1} p && /"count":/ {gsub(/[^0-9]/, ""); print; exit}' "$tmp/$name.json")
    strain=$(awk '/"strain": \{/ {s = 1} s && /"max":/ {gsub(/[^0-9.eE+-]/, ""); print; exit}' "$tmp/$name.json")
    strain_limit=$(awk '/"strain": \{/ {s = 1} s && /"limit":/ {gsub(/[^0-9.eE+-]/, ""); print; exit}' "$tmp/$name.json")
    if [ -n "$crossings" ] && [ -n "$strain" ] && [ -n "$strain_limit" ]; then
      checks=$(awk -v c="$crossings" -v i="${inside:-?}" -v s="$strain" -v l="$strain_limit" 'BEGIN {
        printf "; %s crossing triangle pairs, %s cloth vertices in the body, edge strain up to %.0f%% (limit %.0f%%)",
               c, i, 100 * s, 100 * l }')
    fi
  fi
  title=$(sed -n 's/^style [a-z_]* "\(.*\)"$/\1/p' "$f")
  {
    echo "## $title (\`$name\`)"
    echo
    if [ "$picture" = yes ]; then echo "![$name](gallery/$name.png)"; echo; fi
    echo "$secs s wall, $status$checks."
    echo
  } >> "$tmp/gallery.md"
done
mv "$tmp/gallery.md" docs/gallery.md
echo "wrote docs/gallery.md" >&2
