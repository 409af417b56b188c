#!/usr/bin/env bash
# Issue 17's benchmark: the two front ends side by side on the same scans, in one command, with the
# dense/lego ratio of every figure. Mode loam throughout (no loop closure), so what differs is the
# front end alone.
#   - vineyard, the serpentine's first alley (120 s, 89.5 m, OS1-64): the error at the alley's end
#     along the row, across it and in height, in the first pose's frame (the canopy bias);
#   - vineyard and orchard, the short route (OS1-64): RMSE and STD (the paper's eq. 7-8, SE(3)-aligned);
#   - the real KITTI clips 00 (against SemanticKITTI's poses), 05 and 07 (HDL-64E, 10 scans each,
#     config/frontend/kitti.yaml: already motion-compensated): the median per-frame translation
#     error and the end-point drift;
#   - with HDL=1 also the first 600 scans of KITTI 00's drive through the orchard block (HDL-64E,
#     128 k points a scan): KITTI drift and time per scan on 64-beam scans.
# Time per scan is the median and p95 of summary.json (the front end and everything else `arbor
# run` does per scan). Usage: scripts/bench_frontends.sh ARBOR_BINARY OUT_DIR
set -euo pipefail
arbor=$1 out=$2
here=$(cd "$(dirname "$0")/.." && pwd)
data="$here/../shared/data"
mkdir -p "$out"

simulate() {  # simulate NAME ARGS...: once; later runs reuse the recording
  local name=$1
  shift
  [ -f "$out/$name/simulation.json" ] || "$arbor" simulate --no-world --out "$out/$name" --force "$@" > /dev/null
}
simulate alley --scene vineyard --route serpentine --duration 120
simulate vineyard-short --scene vineyard --route short
simulate orchard-short --scene orchard --route short
runs=(alley vineyard-short orchard-short)
if [ "${HDL:-0}" = 1 ]; then
  simulate kitti00-orchard --scene "$here/config/scenes/orchard-block.yaml" \
    --route-file "$data/kitti/poses/00_full.txt" --sensor hdl-64e --duration 60
  runs+=(kitti00-orchard)
fi

for seq in "${runs[@]}"; do
  sensor=os1-64
  [ "$seq" = kitti00-orchard ] && sensor=hdl-64e
  for fe in lego dense; do
    rm -rf "$out/run-$seq-$fe"
    "$arbor" run "$out/$seq" --mode loam --frontend "$fe" --sensor "$sensor" --out "$out/run-$seq-$fe" > /dev/null
    "$arbor" eval --gt "$out/$seq/poses_tum.txt" --est "$out/run-$seq-$fe/trajectory_tum.txt" \
      > "$out/run-$seq-$fe/eval.txt"
  done
done
for clip in 00 05 07; do
  for fe in lego dense; do
    rm -rf "$out/run-kitti$clip-$fe"
    "$arbor" run "$data/kitti/sequences/$clip" --mode loam --frontend "$fe" --config "$here/config/frontend/kitti.yaml" \
      --out "$out/run-kitti$clip-$fe" > /dev/null
  done
done

python3 - "$out" "$data" "${runs[@]}" <<'PY'
import json, math, re, sys
out, data, runs = sys.argv[1], sys.argv[2], sys.argv[3:]

def poses(path):  # KITTI 12-column rows as 4x4 lists
    rows = []
    for line in open(path):
        v = [float(x) for x in line.split()]
        if len(v) == 12:
            rows.append([v[0:4], v[4:8], v[8:12], [0.0, 0.0, 0.0, 1.0]])
    return rows

def mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(4)) for j in range(4)] for i in range(4)]

def inv(a):
    r = [[a[j][i] for j in range(3)] for i in range(3)]
    t = [-sum(r[i][k] * a[k][3] for k in range(3)) for i in range(3)]
    return [r[0] + [t[0]], r[1] + [t[1]], r[2] + [t[2]], [0.0, 0.0, 0.0, 1.0]]

def pos(a):
    return [a[0][3], a[1][3], a[2][3]]

def alley_errors(gt, est):
    """Error at the end of the first alley (where the path first turns > 20 deg from its first 20 m)."""
    g0 = inv(gt[0])
    g = [pos(mul(g0, p)) for p in gt]
    e = [pos(mul(inv(est[0]), p)) for p in est]
    n = min(len(g), len(e))
    d = [0.0]
    for k in range(1, n):
        d.append(d[-1] + math.dist(g[k], g[k - 1]))
    k20 = next(k for k in range(n) if d[k] >= 20.0)
    ux, uy = g[k20][0] - g[0][0], g[k20][1] - g[0][1]
    norm = math.hypot(ux, uy)
    ux, uy = ux / norm, uy / norm
    end = n - 1
    for k in range(k20, n - 1):
        sx, sy = g[k + 1][0] - g[k][0], g[k + 1][1] - g[k][1]
        step = math.hypot(sx, sy)
        if step > 1e-6 and (sx * ux + sy * uy) / step < math.cos(math.radians(20)):
            end = k
            break
    dx = [e[end][i] - g[end][i] for i in range(3)]
    return d[end], dx[0] * ux + dx[1] * uy, -dx[0] * uy + dx[1] * ux, dx[2]

def summary(run):
    return json.load(open(f"{out}/{run}/summary.json"))

def rmse(run):
    text = open(f"{out}/{run}/eval.txt").read()
    m = re.search(r"RMSE ([0-9.]+) m\s+STD ([0-9.]+) m", text)
    return float(m.group(1)), float(m.group(2))

def ratio(a, b):
    return f"{abs(a) / abs(b):.2f}" if abs(b) > 1e-12 else "-"

print("\nmode loam (no loop closure); dense/lego = the ratio of the magnitudes, same scans, same command\n")
print("| recording | figure | lego | dense | dense/lego |")
print("|---|---|---|---|---|")
def row(rec, name, a, b, fmt):
    print(f"| {rec} | {name} | {fmt.format(a)} | {fmt.format(b)} | {ratio(b, a)} |")

def timing(rec, lego, dense):
    for key in ("median", "p95"):
        row(rec, f"ms/scan {key}", summary(lego)["ms_per_frame"][key], summary(dense)["ms_per_frame"][key], "{:.1f}")

for seq in runs:
    lego, dense = f"run-{seq}-lego", f"run-{seq}-dense"
    gt = poses(f"{out}/{seq}/poses.txt")
    if seq == "alley":
        L = alley_errors(gt, poses(f"{out}/{lego}/trajectory.txt"))
        D = alley_errors(gt, poses(f"{out}/{dense}/trajectory.txt"))
        rec = f"vineyard first alley ({L[0]:.1f} m)"
        row(rec, "along-row error m", L[1], D[1], "{:+.3f}")
        row(rec, "along-row error %", 100 * L[1] / L[0], 100 * D[1] / D[0], "{:+.2f}")
        row(rec, "across-row error m", L[2], D[2], "{:+.3f}")
        row(rec, "height error m", L[3], D[3], "{:+.3f}")
    else:
        rec = {"vineyard-short": "vineyard short route", "orchard-short": "orchard short route",
               "kitti00-orchard": "KITTI 00 drive, orchard block, HDL-64E"}[seq]
        (lr, ls), (dr, ds) = rmse(lego), rmse(dense)
        row(rec, "RMSE m", lr, dr, "{:.3f}")
        row(rec, "STD m", ls, ds, "{:.3f}")
    timing(rec, lego, dense)

for clip, gt_file in (("00", "00_semantickitti.txt"), ("05", "05.txt"), ("07", "07.txt")):
    calib = next(l for l in open(f"{data}/kitti/sequences/{clip}/calib.txt") if l.startswith("Tr:"))
    v = [float(x) for x in calib.split()[1:]]
    tr = [v[0:4], v[4:8], v[8:12], [0.0, 0.0, 0.0, 1.0]]
    gt = [mul(mul(inv(tr), p), tr) for p in poses(f"{data}/kitti/poses/{gt_file}")]
    figures = {}
    for fe in ("lego", "dense"):
        est = poses(f"{out}/run-kitti{clip}-{fe}/trajectory.txt")
        n = min(len(gt), len(est))
        errs, dist = [], 0.0
        for k in range(1, n):
            rg, re_ = mul(inv(gt[k - 1]), gt[k]), mul(inv(est[k - 1]), est[k])
            errs.append(math.dist(pos(mul(inv(rg), re_)), [0.0, 0.0, 0.0]))
            dist += math.dist(pos(rg), [0.0, 0.0, 0.0])
        end = math.dist(pos(mul(inv(gt[0]), gt[n - 1])), pos(mul(inv(est[0]), est[n - 1])))
        errs.sort()
        figures[fe] = (1e3 * errs[len(errs) // 2], 1e3 * end, 100 * end / dist)
    rec = f"KITTI {clip} (real, 10 scans)"
    row(rec, "median per-frame error mm", figures["lego"][0], figures["dense"][0], "{:.1f}")
    row(rec, "end-point error mm", figures["lego"][1], figures["dense"][1], "{:.1f}")
    row(rec, "end drift %", figures["lego"][2], figures["dense"][2], "{:.2f}")
    timing(rec, f"run-kitti{clip}-lego", f"run-kitti{clip}-dense")
PY
