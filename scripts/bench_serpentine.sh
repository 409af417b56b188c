#!/usr/bin/env bash
# Issue 7's benchmark: the full simulated vineyard serpentine (about 1.7 km, 23,800 OS1-64 scans at
# 10 Hz, 20 GB of scans), the paper's three modes on it, and the Table 1 they give. About 10 min to
# simulate and 25 min to run on 2 cores.
# Usage: scripts/bench_serpentine.sh ARBOR_BINARY OUT_DIR [extra arbor simulate flags]
set -euo pipefail
arbor=$1 out=$2
shift 2
mkdir -p "$out"
if [ ! -f "$out/seq/simulation.json" ]; then
  "$arbor" simulate --scene vineyard --route serpentine --sensor os1-64 --out "$out/seq" --force "$@"
fi
"$arbor" compare "$out/seq" --gt "$out/seq/poses.txt" --scene vineyard-serpentine --out "$out/compare"
