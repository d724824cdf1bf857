#!/bin/bash
# Latency of `texgraph watch`: from a graph file's save to the updated 512^2 output fetched from
# the server, for each sample (docs/performance.md, "Live authoring").
#
# For each sample: start `texgraph watch --size 512`, wait for its first full bake, then N
# times: write the file with a new graph "seed" (every node's key changes: the whole graph is
# baked again, thumbnails, 128^2 pass and 512^2 pass) under a temporary name renamed over it
# (as editors save), long-poll /api/state until the full pass of the new version, fetch the
# first output's pixels. The time includes inotify, the 15 ms debounce, the compile, the
# bakes and curl's own start-up (about 5-10 ms a call here). Also, for marble, an edit of one
# node near the output ("sharp"'s exponent): only it and the node after it are baked again.
#
# usage: watch_latency.sh [TEXGRAPH] [N]     (default build/texgraph, 10)
set -eu
cd "$(dirname "$0")/../.."
texgraph=${1:-build/texgraph}
n=${2:-10}
work=$(mktemp -d)
server=
trap '[ -n "$server" ] && kill $server 2>/dev/null; rm -rf "$work"' EXIT

# Milliseconds, from bash's own clock (no process started).
now_ms() { local t=${EPOCHREALTIME/./}; echo $((t / 1000)); }
field() { grep -o "\"$1\":[^,}]*" | head -1 | cut -d: -f2 | tr -d '"'; }
median() { sort -n | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : int((a[NR/2]+a[NR/2+1])/2)}'; }

# measure SAMPLE EDIT: EDIT is "seed" or "sharp" (marble only).
measure() {
    local sample=$1 edit=$2
    local graph=$work/$(basename "$sample")
    cp "$sample" "$graph"
    "$texgraph" watch "$graph" --port 0 --size 512 > "$work/log" 2>&1 &
    server=$!
    port=
    for _ in $(seq 1 300); do
        port=$(grep -o '127\.0\.0\.1:[0-9]*' "$work/log" | head -1 | cut -d: -f2 || true)
        [ -n "$port" ] && break
        sleep 0.1
    done
    local v=$(curl -s "http://127.0.0.1:$port/api/state?after=0&full=1" | field version)
    local state=$(curl -s "http://127.0.0.1:$port/api/state")
    local nodes=$(echo "$state" | grep -o '"key":' | wc -l)
    local output=$(echo "$state" | grep -o '"outputs":\[[^]]*' | grep -o '"name":"[^"]*"' | head -1 | cut -d'"' -f4)
    local times=() firsts=() server_ms=() baked=
    for i in $(seq 1 "$n"); do
        if [ "$edit" = seed ]; then
            if grep -q '^  "seed"' "$sample"; then
                sed "s/^  \"seed\": [0-9]*/  \"seed\": $((100 + i))/" "$sample" > "$graph.tmp"
            else
                sed "0,/\"texgraph\": 1,/s//\"texgraph\": 1, \"seed\": $((100 + i)),/" "$sample" > "$graph.tmp"
            fi
        else
            sed "s/\"exponent\": 6/\"exponent\": $((2 + i % 7))/" "$sample" > "$graph.tmp"
        fi
        # One curl for both requests: the state once the new version's full pass is done, then
        # the output's pixels.
        # Also the first pass: the state of the new version (thumbnails, 128^2 outputs), its
        # time from curl's own clock (-w, per transfer) added to when curl started.
        local t0 tc t1 per
        t0=$(now_ms)
        mv "$graph.tmp" "$graph"
        tc=$(now_ms)
        per=$(curl -s -w '%{time_total} ' -o /dev/null "http://127.0.0.1:$port/api/state?after=$v" \
            -o /dev/null "http://127.0.0.1:$port/api/state?after=$v&full=1" \
            -o /dev/null "http://127.0.0.1:$port/api/output/$output")
        t1=$(now_ms)
        times+=($((t1 - t0)))
        firsts+=($(awk -v base=$((tc - t0)) '{print int(base + $1 * 1000 + 0.5)}' <<< "$per"))
        state=$(curl -s "http://127.0.0.1:$port/api/state")
        grep -q '"ok":true' <<< "$state" || { echo "ERROR: $(head -c 300 <<< "$state")" >&2; exit 1; }
        [ "$(field version <<< "$state")" -gt "$v" ] || { echo "ERROR: no new version" >&2; exit 1; }
        v=$(field version <<< "$state")
        server_ms+=($(field latency_seconds <<< "$state" | awk '{print int($1 * 1000 + 0.5)}'))
        baked=$(field nodes_baked <<< "$state")
    done
    kill "$server"
    wait "$server" 2>/dev/null || true
    server=
    printf "| %s | %s | %s | %s/%s | %s | %s | %s | %s |\n" "$(basename "$sample" .json)" "$edit" "$output" "$baked" \
        "$nodes" "$(printf '%s\n' "${firsts[@]}" | median)" "$(printf '%s\n' "${times[@]}" | median)" "$(printf '%s\n' "${times[@]}" | sort -n | tail -1)" \
        "$(printf '%s\n' "${server_ms[@]}" | median)"
}

echo "| sample | edit | output | nodes baked | save to first pass, median ms | save to 512² output fetched, median ms | max ms | server: change seen to full pass, median ms |"
echo "|---|---|---|---|---|---|---|---|"
for s in samples/*.json; do
    case $s in *cloud_volume*) continue ;; esac  # a 3D material: its 2D outputs are a slice
    measure "$s" seed
done
measure samples/marble.json sharp
