#!/usr/bin/env python3
"""NumPy peer of upright: classic fixed-step RK4 over all cases at once.

Same model as scipy_peer.py (see its docstring). Every quantity is an array of
shape (n_active,), one entry per case still running; cases step in lockstep, each
with its own time step dt (from its file). Per step:

* RK4 with the input a(t) and the delayed state evaluated at the stage times
  t, t + h/2 (stages 2 and 3) and t + h (stage 4). θ̈ at the step end is computed
  anyway for the history and the criteria, and is the next step's first stage.
* The delayed state comes from a ring buffer of the last nodes (θ, ω, θ̈ at
  t_j = j·dt), long enough to reach back d + 2·dt. Between nodes, θ is the cubic
  Hermite interpolant of (θ, ω) and ω that of (ω, θ̈): O(dt⁴), the order of RK4.
  (``--interp linear`` uses linear interpolation instead, to measure its error.)
  Before t = 0 the history is at rest. Since dt ≤ d, t − d never passes the last node.
* The four criterion signals are evaluated at the step end. Where one has become
  ≥ 0, the crossing is located inside the step by the Illinois method on the true
  signal, with the state on the step's Hermite dense output and the delayed state
  from the history, to 1e-12 s.
* Cases that fired or reached their duration drop out of the active arrays (the
  arrays are compacted once an eighth of them are done).

    python3 numpy_peer.py cases.csv --out results.csv [--limit N] [--interp hermite|linear]
"""

import argparse
import math
import sys
import time

import numpy as np

from casefile import GRAVITY_MPS2, read_cases, write_results

SIGNALS = [
    ("angle", "forward"),
    ("angle", "backward"),
    ("cop", "forward"),
    ("cop", "backward"),
]

# Crossing times are located to a bracket narrower than this [s].
CROSSING_TOL_S = 1e-12

# Per-case constants, each an array over the active cases.
PARAMS = [
    "m", "l", "inertia", "mgl", "ml", "facing", "k", "b", "tmax", "toe", "heel",
    "ka", "da", "delay", "q", "dt", "nsteps", "lim_f", "lim_b",
    "t0", "t2", "ramp", "jerk_signed", "case",
]


def hermite(s, h, y0, m0, y1, m1):
    """Cubic Hermite interpolant at s ∈ [0, 1] of an interval of length h."""
    s2 = s * s
    s3 = s2 * s
    return ((2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * h * m0
            + (3 * s2 - 2 * s3) * y1 + (s3 - s2) * h * m1)


class Batch:
    """The active cases: constants, state and the ring buffer of past nodes."""

    def __init__(self, cases, interp):
        c = {key: np.array([x[key] for x in cases], dtype=float) for key in cases[0]}
        p = {}
        p["m"], p["l"] = c["mass_kg"], c["com_height_m"]
        p["inertia"] = p["m"] * p["l"] ** 2 + c["inertia_com_kgm2"]
        p["mgl"] = p["m"] * GRAVITY_MPS2 * p["l"]
        p["ml"] = p["m"] * p["l"]
        p["facing"] = c["facing"]
        p["k"], p["b"] = c["passive_stiffness_nm_per_rad"], c["passive_damping_nms_per_rad"]
        p["tmax"], p["toe"], p["heel"] = c["max_torque_nm"], c["toe_m"], c["heel_m"]
        p["ka"], p["da"] = c["gain_nm_per_rad"], c["damping_nms_per_rad"]
        p["delay"], p["dt"] = c["delay_s"], c["time_step_s"]
        p["q"] = p["delay"] / p["dt"]  # the delay in steps
        # Steps per case; the last one is shortened to end on duration_s.
        p["nsteps"] = np.ceil(c["duration_s"] / p["dt"] - 1e-9)
        self.duration = c["duration_s"].copy()
        p["lim_f"] = np.radians(c["forward_limit_deg"])
        p["lim_b"] = np.radians(c["backward_limit_deg"])
        p["ramp"] = np.abs(c["peak_mps2"]) / c["jerk_mps3"]
        p["t0"] = c["onset_s"]
        p["t2"] = p["t0"] + p["ramp"] + c["hold_s"]
        p["jerk_signed"] = np.copysign(c["jerk_mps3"], c["peak_mps2"])
        p["case"] = np.arange(len(cases), dtype=float)
        self.p = p
        self.interp = interp
        n = len(cases)
        self.theta = np.zeros(n)
        self.omega = np.zeros(n)
        # Ring buffer of nodes: ring[j % R, i] = (θ, ω, θ̈) of case i at t = j·dt_i.
        self.R = int(math.ceil(p["q"].max())) + 3
        self.ring = np.zeros((self.R, n, 3))
        self.cols = np.arange(n)
        self.alpha = self.observe(np.zeros(n), self.theta, self.omega,
                                  *self.delayed(np.zeros(n), 0))[1]
        self.ring[0, :, 2] = self.alpha

    def __len__(self):
        return len(self.theta)

    def keep(self, mask):
        """Drops the cases where mask is False."""
        for key in self.p:
            self.p[key] = self.p[key][mask]
        self.duration = self.duration[mask]
        self.theta, self.omega, self.alpha = self.theta[mask], self.omega[mask], self.alpha[mask]
        self.ring = self.ring[:, mask, :]
        self.cols = np.arange(len(self.theta))

    def accel(self, t):
        """Vehicle acceleration a(t): s·J·(clip(t − t0, 0, r) − clip(t − t2, 0, r))."""
        p = self.p
        up = np.clip(t - p["t0"], 0.0, p["ramp"])
        down = np.clip(t - p["t2"], 0.0, p["ramp"])
        return p["jerk_signed"] * (up - down)

    def delayed(self, pos, n, cols=None):
        """(θ, ω) at fractional node position pos = (t − d)/dt, given that nodes up
        to n are stored; the rest state for pos ≤ 0. ``cols`` picks a subset."""
        if cols is None:
            cols = self.cols
        j = np.floor(pos)
        j = np.minimum(j, n - 1)  # pos = n exactly: the end of interval [n−1, n]
        s = pos - j
        j0 = j.astype(np.int64)
        a = self.ring[j0 % self.R, cols]        # (m, 3): θ, ω, θ̈ at node j
        b = self.ring[(j0 + 1) % self.R, cols]  # at node j + 1
        if self.interp == "hermite":
            h = self.p["dt"] if cols is self.cols else self.p["dt"][cols]
            th = hermite(s, h, a[:, 0], a[:, 1], b[:, 0], b[:, 1])
            om = hermite(s, h, a[:, 1], a[:, 2], b[:, 1], b[:, 2])
        else:
            th = a[:, 0] + s * (b[:, 0] - a[:, 0])
            om = a[:, 1] + s * (b[:, 1] - a[:, 1])
        rest = pos <= 0.0
        return np.where(rest, 0.0, th), np.where(rest, 0.0, om)

    def observe(self, t, theta, omega, th_d, om_d, cols=None):
        """(τ, θ̈, F_z, sin θ, cos θ) at time t, state (θ, ω), delayed state (th_d, om_d)."""
        p = self.p if cols is None else {k: v[cols] for k, v in self.p.items()}
        tau = np.clip(p["k"] * theta + p["b"] * omega + p["ka"] * th_d + p["da"] * om_d,
                      -p["tmax"], p["tmax"])
        s, c = np.sin(theta), np.cos(theta)
        a_b = p["facing"] * self.accel_p(p, t)
        alpha = (p["mgl"] * s - p["ml"] * a_b * c - tau) / p["inertia"]
        fz = p["m"] * (GRAVITY_MPS2 - p["l"] * (alpha * s + omega * omega * c))
        return tau, alpha, fz

    @staticmethod
    def accel_p(p, t):
        up = np.clip(t - p["t0"], 0.0, p["ramp"])
        down = np.clip(t - p["t2"], 0.0, p["ramp"])
        return p["jerk_signed"] * (up - down)

    def signals(self, theta, tau, fz, cols=None):
        """The four criterion signals, shape (4, m): negative while balanced."""
        p = self.p if cols is None else {k: self.p[k][cols] for k in ("lim_f", "lim_b", "toe", "heel")}
        return np.stack([
            theta - p["lim_f"],
            -theta - p["lim_b"],
            tau - fz * p["toe"],
            -tau - fz * p["heel"],
        ])


def locate(batch, cols, n, h, start, end, sig_k, g0, g1):
    """Crossing times in step n of the cases ``cols`` for signal index ``sig_k``,
    given g0 < 0 ≤ g1 at the step's ends: Illinois on the true signal, the state on
    the step's Hermite dense output. start/end are (θ, ω, θ̈) at the step ends."""
    p = batch.p
    dt, q = p["dt"][cols], p["q"][cols]
    t_n = n * dt
    a, b = np.zeros_like(g0), np.ones_like(g0)  # bracket, in units of the step
    ga, gb = g0.copy(), g1.copy()
    side = np.zeros(len(cols), dtype=np.int8)
    for it in range(100):
        open_ = (b - a) * h > CROSSING_TOL_S
        if not open_.any():
            break
        falsi = (a * gb - b * ga) / (gb - ga)
        bad = ~((falsi > a) & (falsi < b)) | (it % 4 == 3)
        x = np.where(bad, 0.5 * (a + b), falsi)
        th = hermite(x, h, start[0], start[1], end[0], end[1])
        om = hermite(x, h, start[1], start[2], end[1], end[2])
        t = t_n + x * h
        th_d, om_d = batch.delayed(n + (x * h - q * dt) / dt, n + 1, cols)
        tau, _, fz = batch.observe(t, th, om, th_d, om_d, cols)
        g = batch.signals(th, tau, fz, cols)[sig_k, np.arange(len(cols))]
        hi = (g >= 0.0) & open_
        lo = (g < 0.0) & open_
        # Illinois: halve the stale end's value when the same end moves twice.
        ga = np.where(hi & (side == -1), 0.5 * ga, ga)
        gb = np.where(lo & (side == 1), 0.5 * gb, gb)
        b, gb = np.where(hi, x, b), np.where(hi, g, gb)
        a, ga = np.where(lo, x, a), np.where(lo, g, ga)
        side = np.where(hi, -1, np.where(lo, 1, side)).astype(np.int8)
    return t_n + b * h


def run(cases, interp):
    """Foot-off per case: list of (time or None, criterion, direction)."""
    out = [(None, "", "")] * len(cases)
    batch = Batch(cases, interp)
    p = batch.p
    # A criterion already past its limit at t = 0 fires at 0.
    tau0, _, fz0 = batch.observe(np.zeros(len(batch)), batch.theta, batch.omega,
                                 np.zeros(len(batch)), np.zeros(len(batch)))
    sig = batch.signals(batch.theta, tau0, fz0)
    fired0 = (sig >= 0).any(axis=0)
    for i in np.flatnonzero(fired0):
        out[int(p["case"][i])] = (0.0,) + SIGNALS[int(np.argmax(sig[:, i] >= 0))]
    batch.keep(~fired0)

    n = 0
    while len(batch):
        p = batch.p
        dt, q = p["dt"], p["q"]
        t = n * dt
        h = np.minimum(dt, batch.duration - t)  # the last step ends on duration_s
        th, om, al = batch.theta, batch.omega, batch.alpha
        half = 0.5 * h
        # Delayed state at the stage times t + h/2 and t + h (positions in steps).
        thd_m, omd_m = batch.delayed(n + (half - q * dt) / dt, n)
        thd_e, omd_e = batch.delayed(n + (h - q * dt) / dt, n)
        tm, te = t + half, t + h
        # RK4 on (θ, ω)' = (ω, θ̈); stage 1 is the previous end's θ̈.
        om2 = om + half * al
        al2 = batch.observe(tm, th + half * om, om2, thd_m, omd_m)[1]
        om3 = om + half * al2
        al3 = batch.observe(tm, th + half * om2, om3, thd_m, omd_m)[1]
        om4 = om + h * al3
        al4 = batch.observe(te, th + h * om3, om4, thd_e, omd_e)[1]
        th1 = th + h / 6 * (om + 2 * om2 + 2 * om3 + om4)
        om1 = om + h / 6 * (al + 2 * al2 + 2 * al3 + al4)
        tau1, al1, fz1 = batch.observe(te, th1, om1, thd_e, omd_e)
        batch.ring[(n + 1) % batch.R, :, 0] = th1
        batch.ring[(n + 1) % batch.R, :, 1] = om1
        batch.ring[(n + 1) % batch.R, :, 2] = al1

        # Criteria over (t, t + h].
        sig1 = batch.signals(th1, tau1, fz1)
        crossed = (sig1 >= 0.0)
        done = crossed.any(axis=0)
        if done.any():
            cols = np.flatnonzero(done)
            start = (th[cols], om[cols], al[cols])
            end = (th1[cols], om1[cols], al1[cols])
            best = np.full(len(cols), np.inf)
            which = np.zeros(len(cols), dtype=int)
            # Signals at the step start: recompute (cheap, only the crossing cases).
            thd0, omd0 = batch.delayed(n - q[cols], n, cols)
            tau0, _, fz0 = batch.observe(t[cols], start[0], start[1], thd0, omd0, cols)
            sig0 = batch.signals(start[0], tau0, fz0, cols)
            for k in range(len(SIGNALS)):
                sel = np.flatnonzero(crossed[k, cols])
                if len(sel) == 0:
                    continue
                sub = cols[sel]
                tc = locate(batch, sub, n, h[sub], tuple(x[sel] for x in start),
                            tuple(x[sel] for x in end), k, sig0[k, sel], sig1[k, sub])
                tc = np.where(sig0[k, sel] >= 0.0, t[sub], tc)
                better = tc < best[sel]
                best[sel] = np.where(better, tc, best[sel])
                which[sel] = np.where(better, k, which[sel])
            for j, i in enumerate(cols):
                out[int(p["case"][i])] = (float(best[j]),) + SIGNALS[which[j]]
        batch.theta, batch.omega, batch.alpha = th1, om1, al1
        n += 1
        done |= n >= p["nsteps"]
        if done.sum() * 8 >= len(batch) or done.all():
            batch.keep(~done)
        elif done.any():
            # Keep stepping the finished ones until the next compaction, but never
            # report them again: push their limits out of reach.
            for key in ("lim_f", "lim_b"):
                p[key][done] = np.inf
            p["toe"][done] = np.inf
            p["heel"][done] = np.inf
            p["nsteps"][done] = np.inf
    return out


def main():
    ap = argparse.ArgumentParser(description="NumPy vectorised RK4 peer of upright")
    ap.add_argument("cases", help="case file (see casefile.py)")
    ap.add_argument("--out", required=True, help="result file to write")
    ap.add_argument("--limit", type=int, default=None, help="run only the first N cases")
    ap.add_argument("--interp", default="hermite", choices=["hermite", "linear"],
                    help="interpolation of the delayed state between history nodes")
    args = ap.parse_args()

    cases = read_cases(args.cases, args.limit)
    start = time.perf_counter()
    results = run(cases, args.interp) if cases else []
    wall = time.perf_counter() - start
    write_results(args.out, [(i,) + r for i, r in enumerate(results)])
    n = max(len(cases), 1)
    print(
        f"numpy_peer (RK4, {args.interp} delay interpolation): {len(cases)} cases in "
        f"{wall:.3f} s wall, {1e3 * wall / n:.3f} ms per case",
        file=sys.stderr,
    )


if __name__ == "__main__":
    main()
