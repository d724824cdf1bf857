#!/usr/bin/env bash
# texgraph against FastNoise2, side by side in one benchmark binary: BM_Graph_* against
# BM_FastNoise2_* (fastnoise2_bench.cpp) for Perlin, its 6-octave fBm, simplex (against
# FastNoise2's Simplex and its SuperSimplex), value, cellular F1 and domain warp, 2D and 3D, both
# forced to the same instruction set (TEXGRAPH_SIMD_TARGET), one thread, in interleaved
# rounds (every round runs each target once, the benchmarks of a run in random order);
# prints the medians over the rounds as a markdown table.
#
#   python-free-tests/bench/fastnoise2_compare.sh FASTNOISE2_DIR [FASTSIMD_DIR]
#
# FASTNOISE2_DIR: a FastNoise2 checkout (github.com/Auburn/FastNoise2, 1.1.1 measured);
# FASTSIMD_DIR: a FastSIMD checkout for its CPM dependency, so that nothing is downloaded.
# Environment: TARGETS (default "AVX2 best": Highway target names, "best" for each
# library's own choice), CASES (default all: "perlin simplex value cellular warp"), ROUNDS (5), MIN_TIME (seconds per benchmark and run, 0.5),
# BUILD_DIR (build-fastnoise2 in the repository), JOBS (2). Raw CSV files are kept in
# BUILD_DIR/fastnoise2-compare.
set -euo pipefail

if [ $# -lt 1 ] || [ $# -gt 2 ] || [ ! -f "$1/include/FastNoise/FastNoise.h" ]; then
    echo "usage: $0 FASTNOISE2_DIR [FASTSIMD_DIR]  (FASTNOISE2_DIR: a FastNoise2 checkout)" >&2
    exit 2
fi
fn2=$(cd "$1" && pwd)
fastsimd_args=()
if [ $# -eq 2 ]; then
    fastsimd_args=(-DCPM_FastSIMD_SOURCE="$(cd "$2" && pwd)" -DFETCHCONTENT_FULLY_DISCONNECTED=ON)
fi
src=$(cd "$(dirname "$0")/../.." && pwd)
build=${BUILD_DIR:-$src/build-fastnoise2}
targets=${TARGETS:-AVX2 best}
rounds=${ROUNDS:-5}
min_time=${MIN_TIME:-0.5}

# The rows: group, title, texgraph case (BM_Graph_*), FastNoise2 case (BM_FastNoise2_*).
pairs='perlin|2D Perlin|Perlin2D|Perlin2D
perlin|2D fBm, 6 octaves|Fbm2D_6|Fbm2D_6
perlin|3D Perlin|Perlin3D|Perlin3D
perlin|3D fBm, 6 octaves|Fbm3D_6|Fbm3D_6
simplex|2D simplex ("2d") / Simplex|Simplex2D_2d|Simplex2D
simplex|2D simplex ("2d") / SuperSimplex|Simplex2D_2d|SuperSimplex2D
simplex|3D simplex / Simplex|Simplex3D|Simplex3D
simplex|3D simplex / SuperSimplex|Simplex3D|SuperSimplex3D
value|2D value|Value2D|Value2D
value|3D value|Value3D|Value3D
cellular|2D cellular F1 ("2d") / CellularDistance|Cellular2D_2d|Cellular2D
cellular|3D cellular F1 / CellularDistance|Cellular3D|Cellular3D
warp|2D domain warp of Perlin / DomainWarpGradient|DomainWarp2D|DomainWarp2D
warp|3D domain warp of Perlin / DomainWarpGradient|DomainWarp3D|DomainWarp3D'
cases=${CASES:-perlin simplex value cellular warp}
rows=$(echo "$pairs" | awk -F'|' -v want=" $cases " 'index(want, " " $1 " ")')
if [ -z "$rows" ]; then
    echo "CASES=\"$cases\" names no rows (groups: perlin simplex value cellular warp)" >&2
    exit 2
fi
graph_names=$(echo "$rows" | cut -d'|' -f3 | sort -u | paste -sd'|')
fn2_names=$(echo "$rows" | cut -d'|' -f4 | sort -u | paste -sd'|')
filter="^BM_(Graph_($graph_names)|FastNoise2_($fn2_names))\$"

cmake -S "$src" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DTEXGRAPH_FASTNOISE2_DIR="$fn2" \
    "${fastsimd_args[@]}" >/dev/null
cmake --build "$build" --parallel "${JOBS:-2}" --target texgraph_bench
bench=$build/python-free-tests/bench/texgraph_bench
out=$build/fastnoise2-compare
rm -rf "$out"
mkdir -p "$out"

echo "# $(date -u '+%Y-%m-%d %H:%M UTC'), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')," \
    "load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
for r in $(seq "$rounds"); do
    for t in $targets; do
        want=$t
        [ "$t" = best ] && want=
        TEXGRAPH_SIMD_TARGET=$want "$bench" --benchmark_filter="$filter" --benchmark_min_time="$min_time" \
            --benchmark_enable_random_interleaving=true --benchmark_format=csv \
            >"$out/$t-$r.csv" 2>"$out/$t-$r.log"
    done
done
echo "# load average at the end: $(cut -d' ' -f1-3 /proc/loadavg); $rounds rounds, medians"

# One line per run and benchmark: target, case, library, ns per sample (from CPU time), label.
for t in $targets; do
    for r in $(seq "$rounds"); do
        awk -F, -v t="$t" '$1 ~ /^"?BM_/ {
            name = $1; gsub(/"/, "", name); label = $8; gsub(/"/, "", label)
            lib = (name ~ /^BM_FastNoise2_/) ? "fastnoise2" : "texgraph"
            sub(/^BM_(Graph|FastNoise2)_/, "", name)
            if ($7 > 0) printf "%s %s %s %.6f %s\n", t, name, lib, 1e9 / $7, label
        }' "$out/$t-$r.csv"
    done
done | sort -k1,1 -k2,2 -k3,3 -k4,4g >"$out/all.txt"

# Medians per (target, case, library), then the table.
ROWS=$rows awk -v targets_list="$targets" '
function flush() { if (n) { med[key] = (n % 2) ? v[(n + 1) / 2] : (v[n / 2] + v[n / 2 + 1]) / 2; lab[key] = l } }
{ k = $1 " " $2 " " $3; if (k != key) { flush(); key = k; n = 0 } v[++n] = $4; l = $5 }
END {
    flush()
    nr = split(ENVIRON["ROWS"], row, "\n")
    print "| target | ns per sample | FastNoise2 | texgraph | texgraph / FastNoise2 |"
    print "|---|---|---|---|---|"
    nt = split(targets_list, ts, " ")
    for (i = 1; i <= nt; ++i)
        for (c = 1; c <= nr; ++c) {
            split(row[c], part, "|")
            f = ts[i] " " part[4] " fastnoise2"; g = ts[i] " " part[3] " texgraph"
            if (!(f in med) || !(g in med)) continue
            printf "| %s (texgraph %s, FastNoise2 %s) | %s | %.2f | %.2f | %.2f |\n", ts[i], lab[g], lab[f],
                   part[2], med[f], med[g], med[g] / med[f]
        }
}' "$out/all.txt"
