#!/bin/bash
# The page of `texgraph watch` in a real browser: Debian's chromium, headless, driven by
# playwright-core from the npm registry (.ci/run installs it into BUILD_DIR/npm). What it
# checks is in watch_page_test.js; screenshots of the page go to SHOTS (docs/watch.md shows
# them: python-free-tests/cli/watch_browser_test.sh build/texgraph . build docs/watch).
#
# usage: watch_browser_test.sh TEXGRAPH SOURCE_DIR BUILD_DIR [SHOTS]
# Exit 77 (ctest: skipped) only where chromium, node or playwright-core is not installed.
set -u
texgraph=$1 source_dir=$2 build=$3 shots=${4:-}
browser=$(command -v chromium || command -v chromium-browser || true)
modules=$build/npm/node_modules
if [ -z "$browser" ] || ! command -v node >/dev/null || [ ! -d "$modules/playwright-core" ]; then
    echo "SKIPPED: chromium, node or $modules/playwright-core is not installed" \
        "(npm install --prefix $build/npm playwright-core)"
    exit 77
fi
[ -n "$shots" ] && shots=$(realpath -m "$shots")
exec timeout 150 node "$source_dir/python-free-tests/cli/watch_page_test.js" "$(realpath "$texgraph")" \
    "$(realpath "$source_dir")" "$(realpath "$modules")" "$browser" $shots
