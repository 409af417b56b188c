#!/usr/bin/env python3
"""A drifting odometry from a ground truth, for `arbor loops --est`: every step between consecutive
poses is lengthened by SCALE (0.01 = 1 %) and turned by YAW_DEG per metre of the step, so the error
grows with the distance travelled, as a LiDAR odometry's does. KITTI pose files in and out.

Usage: scripts/drifted_odometry.py GT_POSES OUT_POSES [--scale 0.01] [--yaw-deg-per-m 0.02]
(the README's "strong" drift is the default; "mild" is --scale 0.005 --yaw-deg-per-m 0.005)
"""
import argparse
import math
import sys



def read_kitti(path):
    poses = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            if not line.strip():
                continue
            v = [float(x) for x in line.split()]
            if len(v) != 12:
                sys.exit(f"{path}:{n}: expected 12 numbers, got {len(v)}")
            poses.append([v[0:4], v[4:8], v[8:12], [0.0, 0.0, 0.0, 1.0]])
    return poses


def mul(A, B):
    return [[sum(A[i][k] * B[k][j] for k in range(4)) for j in range(4)] for i in range(4)]


def inv(T):
    R = [[T[j][i] for j in range(3)] for i in range(3)]  # transpose of the rotation
    t = [-sum(R[i][k] * T[k][3] for k in range(3)) for i in range(3)]
    return [R[0] + [t[0]], R[1] + [t[1]], R[2] + [t[2]], [0.0, 0.0, 0.0, 1.0]]


def yaw(rad):
    c, s = math.cos(rad), math.sin(rad)
    return [[c, -s, 0.0, 0.0], [s, c, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]]


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("gt")
    p.add_argument("out")
    p.add_argument("--scale", type=float, default=0.01)
    p.add_argument("--yaw-deg-per-m", type=float, default=0.02)
    a = p.parse_args()
    gt = read_kitti(a.gt)
    if not gt:
        sys.exit(f"{a.gt}: no poses")
    est = [gt[0]]
    for prev, cur in zip(gt, gt[1:]):
        step = mul(inv(prev), cur)
        metres = math.sqrt(sum(step[i][3] ** 2 for i in range(3)))
        for i in range(3):
            step[i][3] *= 1.0 + a.scale
        est.append(mul(mul(est[-1], step), yaw(math.radians(a.yaw_deg_per_m) * metres)))
    with open(a.out, "w") as f:
        for T in est:
            f.write(" ".join(f"{x:.9g}" for row in T[:3] for x in row) + "\n")


if __name__ == "__main__":
    main()
