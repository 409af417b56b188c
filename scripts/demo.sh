#!/usr/bin/env bash
# The demo: simulate a short vineyard run (OS1-64 at 10 Hz, about 90 s and 60 m, with revisits),
# run SLAM on it in the paper's three modes, print its Table 1 against the exact poses and write the
# HTML report (trajectories, errors, timing, a 3D map viewer).
# Usage: scripts/demo.sh ARBOR_BINARY DATA_DIR OUT_DIR
set -euo pipefail
arbor=$1 out=$3
mkdir -p "$out"

echo "== Simulated vineyard, short route (OS1-64, 90 s)"
"$arbor" simulate --scene vineyard --route short --sensor os1-64 --out "$out/vineyard-short" --force
echo
echo "== SLAM in three modes (loam, lego, sc-ndt-icp) against the ground truth: the paper's Table 1"
"$arbor" compare "$out/vineyard-short" --gt "$out/vineyard-short/poses.txt" --scene vineyard-short \
  --out "$out/compare" --report
echo
echo "map, trajectories, pose graphs, loops and summaries per mode in $(cd "$out/compare" && pwd)/<mode>/;"
echo "the report (open it in a browser, it works offline): $(cd "$out/compare" && pwd)/report.html"
echo "demo outputs: $(cd "$out" && pwd)"
