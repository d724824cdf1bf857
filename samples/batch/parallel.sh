#!/bin/sh
# Bakes a manifest with GNU parallel: N shard processes at once on this machine, each with
# its share of the cores. Usage: parallel.sh MANIFEST.json [N]
# (docs/scale-out.md; python-free-tests/cli/batch_test.cpp runs the same loop.)
set -eu
manifest=${1:?usage: parallel.sh MANIFEST.json [N]}
n=${2:-4}
TEXGRAPH=${TEXGRAPH:-texgraph}
threads=$(( $(nproc) / n )); [ "$threads" -ge 1 ] || threads=1
seq 0 $((n - 1)) | parallel --halt never -j "$n" \
  "$TEXGRAPH" batch "$manifest" --shard {}/"$n" --threads "$threads" --quiet --skip-existing \
  --report "report.{}.json"
