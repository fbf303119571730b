#!/usr/bin/env python3
"""Writes scenarios/data/teleop-track.csv: a master (stylus) motion for the teleop-track scenarios.

A hand motion synthesised to look like a recorded one, deterministic (seeded): minimum-jerk
reaches with small rotations, a physiological tremor (9 Hz, 20 um), a clutch episode in which the
stylus is brought back while the slave holds (re-registration), and a rest at the end (from 7 s, tremor faded out by 8 s) so
the final errors are measured at rest. Sampled at the master rate, 125 Hz.
Columns t,x,y,z,qx,qy,qz,qw,clutch (SI; clutch 1 = pressed, the slave does not follow).
"""
import math
import random
import sys

RATE = 125.0
DURATION = 10.0
rng = random.Random(6)
tremor_phase = [rng.uniform(0, 2 * math.pi) for _ in range(3)]

# (start, end, displacement [m], rotation vector [rad], clutch pressed)
MOVES = [
    (0.5, 3.0, (0.005, -0.003, -0.002), (0.10, 0.0, 0.0), False),
    (3.5, 4.5, (-0.005, 0.003, 0.0), (0.0, 0.0, 0.0), True),
    (4.5, 7.0, (-0.002, 0.004, 0.001), (0.0, -0.06, 0.03), False),
]


def min_jerk(u):
    u = min(max(u, 0.0), 1.0)
    return 10 * u**3 - 15 * u**4 + 6 * u**5


def quat_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def quat_exp(w):
    a = math.sqrt(sum(x * x for x in w))
    if a < 1e-15:
        return (0.0, 0.0, 0.0, 1.0)
    s = math.sin(a / 2) / a
    return (w[0] * s, w[1] * s, w[2] * s, math.cos(a / 2))


def sample(t):
    p = [0.0, 0.0, 0.0]
    q = (0.0, 0.0, 0.0, 1.0)
    clutch = 0
    for (t0, t1, dp, dw, pressed) in MOVES:
        s = min_jerk((t - t0) / (t1 - t0))
        for i in range(3):
            p[i] += s * dp[i]
        q = quat_mul(q, quat_exp([s * x for x in dw]))  # stylus-frame (body) rotations
        if pressed and t0 <= t < t1:
            clutch = 1
    # Tremor while the hand holds the stylus; it fades out over 7.5-8 s as the hand lets go
    # and the stylus rests in its gimbal (the clutch stays engaged).
    fade = min(max((8.0 - t) / 0.5, 0.0), 1.0)
    for i in range(3):
        p[i] += fade * 20e-6 * math.sin(2 * math.pi * 9.0 * t + tremor_phase[i])
    n = math.sqrt(sum(x * x for x in q))
    return p, tuple(x / n for x in q), clutch


def main(path):
    with open(path, "w") as f:
        f.write("# Master motion for the teleop-track scenarios, written by scripts/make_master_track.py\n")
        f.write("t,x,y,z,qx,qy,qz,qw,clutch\n")
        for k in range(int(round(DURATION * RATE)) + 1):
            t = k / RATE
            p, q, c = sample(t)
            f.write("%.3f,%.9f,%.9f,%.9f,%.12f,%.12f,%.12f,%.12f,%d\n" % ((t,) + tuple(p) + q + (c,)))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "scenarios/data/teleop-track.csv")
