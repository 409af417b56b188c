#!/usr/bin/env bash
# Issue 16's benchmark: what loop closure costs the scan thread. One simulated recording, the three
# modes on it in one `arbor compare` (loop closure on its own thread, the default), then sc-ndt-icp
# again with loop closure inline on the scan thread (the design before the loop thread), and one
# table with each run's figures and its ratios to loam's in the same command: wall time, time per
# scan (median, p95, max, as the scan thread saw it), the real-time factor, the loop-closure work
# per scan (on the loop thread), the longest wait for a late loop outcome, peak memory and RMSE.
# Usage: scripts/bench_realtime.sh ARBOR_BINARY OUT_DIR [ROUTE [SENSOR [extra simulate flags]]]
#   ROUTE: short (default, 907 scans, ~2 min in all), serpentine (23,796 scans, ~40 min), or a
#   KITTI / TUM pose file driven through config/scenes/orchard-block.yaml (`arbor simulate
#   --route-file`): ../shared/data/kitti/poses/00_full.txt is the loop-rich 3.7 km of KITTI 00,
#   4,540 scans (with SENSOR=hdl-64e, KITTI's sensor).
set -euo pipefail
arbor=$1 out=$2
route=${3:-short} sensor=${4:-os1-64}
shift $(($# < 4 ? $# : 4))
mkdir -p "$out"
here=$(cd "$(dirname "$0")/.." && pwd)
if [ -f "$route" ]; then
  label=$(basename "$route" .txt)
  seq="$out/seq-$label-$sensor"
  if [ ! -f "$seq/simulation.json" ]; then
    "$arbor" simulate --scene "$here/config/scenes/orchard-block.yaml" --route-file "$route" --sensor "$sensor" \
      --no-world --out "$seq" --force "$@"
  fi
  route=$label
else
  seq="$out/seq-$route-$sensor"
  if [ ! -f "$seq/simulation.json" ]; then
    "$arbor" simulate --scene vineyard --route "$route" --sensor "$sensor" --no-world --out "$seq" --force "$@"
  fi
fi
"$arbor" compare "$seq" --gt "$seq/poses.txt" --sensor "$sensor" --scene "$route" --out "$out/background"
"$arbor" compare "$seq" --gt "$seq/poses.txt" --sensor "$sensor" --scene "$route" --modes sc-ndt-icp \
  --loop-closure inline --out "$out/inline"
python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
rows = []
for run, label in (("background", ""), ("inline", " (inline)")):
    for r in json.load(open(f"{out}/{run}/table1.json"))["rows"]:
        rows.append((r["algorithm"] + label, r))
base = next(r for name, r in rows if name == "loam")
def s(r, *keys):
    v = r["summary"]
    for k in keys:
        v = v[k]
    return v
print(f"\nscene {rows[0][1]['scene']}, {s(base, 'frames')} scans; ratios against loam in the same command\n")
print("| run | wall s | x loam | real time x | ms/scan median | p95 | p95 x loam | max | loop ms/scan "
      "(loop thread) | longest wait ms | peak MiB | loops | RMSE m |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for name, r in rows:
    f = s(r, "ms_per_frame")
    stage = s(r, "stage_ms_mean")
    loop_ms = stage.get("loop_closure", 0.0) + stage.get("optimization", 0.0)
    print(f"| {name} | {s(r, 'wall_time_s'):.1f} | {s(r, 'wall_time_s') / s(base, 'wall_time_s'):.2f} | "
          f"{s(r, 'real_time_factor'):.1f} | {f['median']:.1f} | {f['p95']:.1f} | "
          f"{f['p95'] / s(base, 'ms_per_frame', 'p95'):.2f} | {f['max']:.0f} | {loop_ms:.1f} | "
          f"{s(r, 'loops').get('longest_wait_ms', 0.0):.0f} | {s(r, 'peak_memory_mib'):.0f} | "
          f"{r['loops_accepted']} | {r['rmse_m']:.3f} |")
PY
