#!/usr/bin/env bash
# NDT-ICP's two start searches side by side on one recording (issue 16's verification target): the
# correlative search (the default) and the fixed 15 starts before it, each through `arbor loops`
# in this one command, then one table: registrations, accepted true / false, events found, and
# the time per registration (median, mean, longest) with the ratio of the medians.
# Usage: scripts/bench_loops.sh ARBOR_BINARY OUT_DIR [RECORDING ...]
#   RECORDING: vineyard or orchard (simulated: the serpentine route, one scan a second, as the
#   docs/results.md's loops table) or a recording directory with poses.txt (e.g. one of `arbor simulate
#   --route-file`); default: vineyard orchard. The odometry is the ground truth with the table's
#   strong drift (scripts/drifted_odometry.py).
set -euo pipefail
arbor=$1 root=$2
shift 2
[ $# -gt 0 ] || set -- vineyard orchard
here=$(cd "$(dirname "$0")" && pwd)
for recording in "$@"; do
if [ -d "$recording" ]; then
  seq=$recording name=$(basename "$recording")
else
  name=$recording seq="$root/seq-$recording"
  [ -f "$seq/simulation.json" ] ||
    "$arbor" simulate --scene "$recording" --route serpentine --every 10 --no-world --out "$seq" --force
fi
out="$root/$name" est="$root/$name-est.txt"
mkdir -p "$out"
python3 "$here/drifted_odometry.py" "$seq/poses.txt" "$est"
for starts in correlative every; do
  "$arbor" loops --gt "$seq/poses.txt" --scans "$seq" --est "$est" --starts "$starts" --out "$out/$starts" \
    > "$out/$starts.log"
done
python3 - "$out" "$seq" <<'PY'
import json, sys
out, seq = sys.argv[1], sys.argv[2]
rows = {}
for starts in ("correlative", "every"):
    s = json.load(open(f"{out}/{starts}/summary.json"))
    r3 = next(r for r in s["radii"] if r["radius_m"] == 3.0)["after_verification"]
    v = s["timings"]
    rows[starts] = (s, r3, v)
print(f"\n{seq}: NDT-ICP's start searches in one command (revisit radius 3 m)\n")
print("| starts | registered | accepted true / false | events | ms median | mean | max |")
print("|---|---|---|---|---|---|---|")
for starts, (s, r3, v) in rows.items():
    print(f"| {starts} | {v['verification_calls']} | {r3['tp']} / {r3['fp']} | "
          f"{r3['events_detected']} / {s['radii'][0]['revisit_events']} | {v['verification_ms_median']:.0f} | "
          f"{v['verification_ms_per_call']:.0f} | {v['verification_ms_max']:.0f} |")
c, e = rows["correlative"][2], rows["every"][2]
if c["verification_ms_median"] > 0:
    print(f"\nmedian every / correlative: {e['verification_ms_median'] / c['verification_ms_median']:.1f}x")
PY
done
