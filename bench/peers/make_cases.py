#!/usr/bin/env python3
"""Draws varied delayed-PD standing-passenger cases into a case file (casefile.py).

Base case: the 50th-percentile male (M = 77.3 kg, L = 1.0079 m, I_c = M·L²/12),
passive ankle K = 0.10·MgL, B = 0.064·MgL [N·m·s/rad], strength 200 N·m, toe
0.2132 m and heel 0.0533 m from the ankle, delayed PD Ka = 1.44·MgL, Da = 0.69·MgL,
a trapezoid from 0.5 s held 2 s, 5 s runs at a 1 ms step, angle limits 10°/8°.

Varied per case: M ±20 %, L ±10 % (the inertia and all gains follow M·g·L),
delay in [0.08, 0.15] s, facing ±1, jerk in [1, 12] m/s³ and peak in
[-3, -0.5] ∪ [0.5, 3] m/s² (uniform magnitude, either sign with equal odds).

    python3 make_cases.py --n 1000 --seed 1 --out cases.csv
"""

import argparse
import csv
import random

from casefile import COLUMNS, GRAVITY_MPS2

BASE_MASS_KG = 77.3
BASE_COM_HEIGHT_M = 1.0079


def draw_case(rng):
    m = BASE_MASS_KG * rng.uniform(0.8, 1.2)
    l = BASE_COM_HEIGHT_M * rng.uniform(0.9, 1.1)
    mgl = m * GRAVITY_MPS2 * l
    peak = rng.uniform(0.5, 3.0) * rng.choice((-1.0, 1.0))
    return {
        "mass_kg": m,
        "com_height_m": l,
        "inertia_com_kgm2": m * l * l / 12.0,
        "facing": rng.choice((1, -1)),
        "passive_stiffness_nm_per_rad": 0.10 * mgl,
        "passive_damping_nms_per_rad": 0.064 * mgl,
        "max_torque_nm": 200.0,
        "toe_m": 0.2132,
        "heel_m": 0.0533,
        "gain_nm_per_rad": 1.44 * mgl,
        "damping_nms_per_rad": 0.69 * mgl,
        "delay_s": rng.uniform(0.08, 0.15),
        "onset_s": 0.5,
        "jerk_mps3": rng.uniform(1.0, 12.0),
        "peak_mps2": peak,
        "hold_s": 2.0,
        "duration_s": 5.0,
        "time_step_s": 0.001,
        "forward_limit_deg": 10.0,
        "backward_limit_deg": 8.0,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, required=True, help="number of cases")
    ap.add_argument("--seed", type=int, default=0, help="random seed")
    ap.add_argument("--out", required=True, help="case file to write")
    args = ap.parse_args()
    rng = random.Random(args.seed)
    with open(args.out, "w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(COLUMNS)
        for _ in range(args.n):
            c = draw_case(rng)
            # repr keeps every bit of a float, so all readers see the same case.
            w.writerow([repr(c[k]) if isinstance(c[k], float) else c[k] for k in COLUMNS])


if __name__ == "__main__":
    main()
