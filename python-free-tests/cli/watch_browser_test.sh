#!/bin/bash
# The page of `texgraph watch` in a real browser (Debian's chromium, headless): the test edits
# the graph file (a field change, then a syntax error, then the fix) and checks through the
# page's DOM that the edited node's thumbnail changed and no other did, that the error is shown
# at its line, that the last good thumbnails stayed while the file had it, and that the fix
# clears it. Screenshots of the page go to SHOTS (docs/watch.md shows them).
#
# usage: watch_browser_test.sh TEXGRAPH SOURCE_DIR [SHOTS]   exit 77 (ctest: skipped) without chromium
set -u
texgraph=$1
source_dir=$2
shots=${3:-}
browser=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$browser" ]; then
    echo "chromium is not installed: skipped"
    exit 77
fi
work=$(mktemp -d)
server=
cleanup() {
    [ -n "$server" ] && kill "$server" 2>/dev/null && wait "$server" 2>/dev/null
    rm -rf "$work"
}
trap cleanup EXIT
fail() {
    echo "FAIL: $*"
    exit 1
}

graph=$work/marble.json
cp "$source_dir/samples/marble.json" "$graph"
"$texgraph" watch "$graph" --port 0 --size 128 --threads 2 > "$work/watch.log" 2>&1 &
server=$!
port=
for _ in $(seq 1 300); do
    port=$(grep -o '127\.0\.0\.1:[0-9]*' "$work/watch.log" | head -1 | cut -d: -f2)
    [ -n "$port" ] && break
    sleep 0.1
done
[ -n "$port" ] || fail "texgraph watch did not start: $(cat "$work/watch.log")"

# One page load, drawn once the state newer than version $1 is complete; $2: --dump-dom or
# --screenshot=FILE. At most a minute each.
browse() {
    timeout 60 "$browser" --headless --no-sandbox --disable-gpu --no-first-run --user-data-dir="$work/profile" \
        --window-size=1400,1200 --virtual-time-budget=30000 "$2" "http://127.0.0.1:$port/?once&after=$1" \
        2>/dev/null
}
# The attribute $2 of the element with id $1 in the dumped DOM in $3.
attr() { grep -o "id=\"$1\"[^>]*" "$3" | grep -o "$2=\"[^\"]*\"" | head -1 | cut -d'"' -f2; }
# The data-sum of node $1's thumbnail in DOM $2.
thumb() { grep -o "id=\"node-$1\".*" "$2" | grep -o 'data-sum="[^"]*"' | head -1 | cut -d'"' -f2; }
version() { grep -o '<body[^>]*' "$1" | grep -o 'data-version="[0-9]*"' | cut -d'"' -f2; }

browse 0 --dump-dom > "$work/dom1.html" || fail "chromium failed"
[ "$(grep -o '<body[^>]*' "$work/dom1.html" | grep -o 'data-ok="true"')" ] || fail "page not ok: $(head -c 2000 "$work/dom1.html")"
v1=$(version "$work/dom1.html")
for n in base turb veins sharp albedo; do
    [ -n "$(thumb $n "$work/dom1.html")" ] || fail "node $n has no thumbnail"
done
[ -n "$shots" ] && { mkdir -p "$shots"; browse 0 --screenshot="$shots/watch.png" > /dev/null; }

# A field change in 'sharp': its thumbnail and its consumer's change, the others' do not.
sed -i 's/"exponent": 6/"exponent": 2/' "$graph"
browse "$v1" --dump-dom > "$work/dom2.html"
v2=$(version "$work/dom2.html")
[ -n "$v2" ] && [ "$v2" -gt "$v1" ] || fail "no new version after the edit ($v1 -> $v2)"
for n in sharp albedo; do
    [ "$(thumb $n "$work/dom1.html")" != "$(thumb $n "$work/dom2.html")" ] || fail "thumbnail of $n did not change"
done
for n in base turb veins; do
    [ "$(thumb $n "$work/dom1.html")" = "$(thumb $n "$work/dom2.html")" ] || fail "thumbnail of $n changed"
done

# A syntax error on line 10: shown at its line as the CLI prints it; the thumbnails stay.
sed -i 's/"exponent": 2}/"exponent": 2,,}/' "$graph"
expected=$("$texgraph" validate "$graph" 2>&1 | grep ': error: ' | head -1)
case "$expected" in "$graph:10:"*) ;; *) fail "validate says '$expected', expected line 10" ;; esac
browse "$v2" --dump-dom > "$work/dom3.html"
grep -F -q "$expected" "$work/dom3.html" || fail "the page does not show '$expected'"
grep -o '<body[^>]*' "$work/dom3.html" | grep -q 'data-ok="false"' || fail "page not marked with errors"
for n in base turb veins sharp albedo; do
    [ "$(thumb $n "$work/dom2.html")" = "$(thumb $n "$work/dom3.html")" ] || fail "the last good thumbnail of $n went"
done
v3=$(version "$work/dom3.html")
[ -n "$shots" ] && browse "$v2" --screenshot="$shots/watch_error.png" > /dev/null

# The fix.
sed -i 's/"exponent": 2,,}/"exponent": 2}/' "$graph"
browse "$v3" --dump-dom > "$work/dom4.html"
grep -o '<body[^>]*' "$work/dom4.html" | grep -q 'data-ok="true"' || fail "the fix was not taken"
grep -q 'id="diagnostics" class="empty"' "$work/dom4.html" || fail "the error is still shown"

kill "$server"
wait "$server"
status=$?
server=
[ "$status" -eq 0 ] || fail "texgraph watch exited $status on SIGTERM"
[ "$(ls "$work" | grep -v -e '^dom' -e '^watch.log$' -e '^profile$' -e '^marble.json$')" = "" ] ||
    fail "files left: $(ls "$work")"

# For the docs only: the page of a graph with parameters (sliders, colour pickers, a menu).
if [ -n "$shots" ]; then
    cp "$source_dir/samples/parameters.json" "$work/parameters.json"
    "$texgraph" watch "$work/parameters.json" --port 0 --size 256 --threads 2 > "$work/watch.log" 2>&1 &
    server=$!
    port=
    for _ in $(seq 1 300); do
        port=$(grep -o '127\.0\.0\.1:[0-9]*' "$work/watch.log" | head -1 | cut -d: -f2)
        [ -n "$port" ] && break
        sleep 0.1
    done
    browse 0 --screenshot="$shots/watch_parameters.png" > /dev/null
fi
echo "ok"
