#!/usr/bin/env bash
# Sets up (packages + build, as scripts/setup.sh) and runs the whole test suite.
# In CI (CI=true) warnings are errors. Works alone on a fresh Debian 12 machine.
#   scripts/test.sh                 Release build, all tests
#   DRAPE_SANITIZE=1 scripts/test.sh  the ASan+UBSan configuration in build/sanitize
set -euo pipefail
cd "$(dirname "$0")/.."

args="-DDRAPE_WERROR=ON"
build_dir=build/release
if [ "${DRAPE_SANITIZE:-0}" = 1 ]; then
  args="$args -DDRAPE_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo"
  build_dir=build/sanitize
fi
DRAPE_BUILD_DIR=$build_dir DRAPE_CMAKE_ARGS="$args" scripts/setup.sh

# The checks CI makes on the repository's own scripts.
# Every well-formed script is in canonical form (fail_* cases hold errors; the
# lang fmt_* cases exist to be reformatted).
"$build_dir/drape" fmt --check $(ls stdlib/*.drape examples/*.drape tests/lang/cases/*.drape tests/compiler/cases/*.drape \
  | grep -v -e '/fail_' -e '/fmt_')
"$build_dir/drape" check $(git ls-files 'stdlib/*.drape' 'examples/*.drape' 2>/dev/null || true)

ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)"

# The written glTF, still and animated, through the Khronos glTF Validator.
mkdir -p "$build_dir/ci"
# (Its expectations are the CLI tests' business; exit 1 only says one failed.)
rc=0
"$build_dir/drape" run examples/scarf.drape -q --animate --fps 4 \
  -o "$build_dir/ci/scarf.glb" --png "$build_dir/ci/scarf.png" > /dev/null || rc=$?
[ "$rc" -le 1 ] || { echo "test: drape run failed (exit $rc)" >&2; exit 1; }
if command -v npm > /dev/null && npm install --silent --no-audit --no-fund --prefix "$build_dir/node" gltf-validator > /dev/null 2>&1; then
  NODE_PATH="$build_dir/node/node_modules" node scripts/validate_gltf.js "$build_dir/ci/scarf.glb"
else
  echo "test: warning: npm or the gltf-validator package is not available; glTF validation skipped" >&2
fi

# The sketch page in headless Chromium: load a picture, draw the five strokes,
# save, and the saved strokes through `drape sketch` and `drape check`.
chromium=${CHROMIUM:-/usr/bin/chromium}
if [ ! -x "$chromium" ] && [ "${DRAPE_SKIP_INSTALL:-0}" != 1 ]; then
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  { $sudo apt-get update -qq && DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends chromium; } > /dev/null 2>&1 || true
fi
if [ -x "$chromium" ] && command -v npm > /dev/null \
   && npm install --silent --no-audit --no-fund --prefix "$build_dir/node" playwright-core > /dev/null 2>&1; then
  CHROMIUM="$chromium" NODE_PATH="$build_dir/node/node_modules" \
    node scripts/sketch_browser_test.js "$build_dir/drape" "$build_dir/ci/sketch"
else
  echo "test: warning: chromium or the playwright-core package is not available; the sketch page's browser test skipped" >&2
fi
