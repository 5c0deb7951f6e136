#!/usr/bin/env python3
"""NumPy peer of upright: classic fixed-step RK4 over all cases at once.

Same model as scipy_peer.py (see its docstring). Every quantity is an array of
shape (n_active,), one entry per case still running; the cases step in lockstep,
step n taking each case from n·dt to (n+1)·dt with its own dt (from its file).

* RK4 on (θ, ω)' = (ω, θ̈), with the input a(t) and the delayed state evaluated
  at the stage times: t + h/2 (stages 2 and 3) and t + h (stage 4). θ̈ at the step
  end is needed anyway for the history and the criteria; it is the next step's
  first stage. The profile is continuous, so no step needs to end on its corners.
* The delayed state comes from a ring buffer of the last nodes (θ, ω, θ̈ at
  t_j = j·dt), long enough to reach back d + 2·dt. Between nodes θ is the cubic
  Hermite interpolant of (θ, ω) and ω that of (ω, θ̈): O(dt⁴), the order of RK4.
  ``--interp linear`` interpolates both linearly instead, to measure its error.
  Before t = 0 the history is at rest. With dt ≤ d, t − d never passes the last
  stored node.
* The four criterion signals are evaluated at each step end. Where one has become
  ≥ 0, its crossing is located inside the step by the Illinois method (regula falsi)
  on the true signal, with the state on the step's Hermite dense output and the
  delayed state from the history, to 1e-12 s; the earliest signal is foot-off.
* Cases that fired or reached their duration are masked out, and the arrays are
  compacted once an eighth of the cases they hold are finished.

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


def hermite(s, h, y0, m0, y1, m1):
    """Cubic Hermite interpolant at s ∈ [0, 1] on an interval of length h, with
    values y0, y1 and slopes m0, m1 at its ends."""
    s2 = s * s
    s3 = s2 * s
    return ((2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * h * m0
            + (3 * s2 - 2 * s3) * y1 + (s3 - s2) * h * m1)


class Params:
    """Per-case constants, each an array over the cases; ``sub`` selects cases."""

    def __init__(self, **arrays):
        self.__dict__.update(arrays)

    def sub(self, idx):
        return Params(**{k: v[idx] for k, v in self.__dict__.items()})

    @staticmethod
    def from_cases(cases):
        c = {key: np.array([x[key] for x in cases], dtype=float) for key in cases[0]}
        m, l = c["mass_kg"], c["com_height_m"]
        ramp = np.abs(c["peak_mps2"]) / c["jerk_mps3"]
        return Params(
            case=np.arange(len(cases)),
            m=m,
            l=l,
            inertia=m * l * l + c["inertia_com_kgm2"],  # about the ankle
            mgl=m * GRAVITY_MPS2 * l,
            ml=m * l,
            facing=c["facing"],
            k=c["passive_stiffness_nm_per_rad"],
            b=c["passive_damping_nms_per_rad"],
            tmax=c["max_torque_nm"],
            toe=c["toe_m"],
            heel=c["heel_m"],
            ka=c["gain_nm_per_rad"],
            da=c["damping_nms_per_rad"],
            dt=c["time_step_s"],
            q=c["delay_s"] / c["time_step_s"],  # the delay, in steps
            duration=c["duration_s"],
            lim_f=np.radians(c["forward_limit_deg"]),
            lim_b=np.radians(c["backward_limit_deg"]),
            # Trapezoid: a(t) = s·J·(clip(t − t0, 0, r) − clip(t − t2, 0, r)).
            t0=c["onset_s"],
            t2=c["onset_s"] + ramp + c["hold_s"],
            ramp=ramp,
            jerk_signed=np.copysign(c["jerk_mps3"], c["peak_mps2"]),
        )


def accel(p, t):
    """Vehicle acceleration a(t) [m/s²]."""
    up = np.clip(t - p.t0, 0.0, p.ramp)
    down = np.clip(t - p.t2, 0.0, p.ramp)
    return p.jerk_signed * (up - down)


def observe(p, t, theta, omega, th_d, om_d):
    """(τ, θ̈, F_z) at time t in state (θ, ω), with delayed state (th_d, om_d)."""
    tau = np.clip(p.k * theta + p.b * omega + p.ka * th_d + p.da * om_d, -p.tmax, p.tmax)
    s, c = np.sin(theta), np.cos(theta)
    a_b = p.facing * accel(p, t)
    alpha = (p.mgl * s - p.ml * a_b * c - tau) / p.inertia
    fz = p.m * (GRAVITY_MPS2 - p.l * (alpha * s + omega * omega * c))
    return tau, alpha, fz


def signals(p, theta, tau, fz):
    """The four criterion signals, shape (4, n): negative while balanced."""
    return np.stack([
        theta - p.lim_f,
        -theta - p.lim_b,
        tau - fz * p.toe,
        -tau - fz * p.heel,
    ])


class History:
    """Ring buffer of the last R nodes: ring[j % R, i] = (θ, ω, θ̈) of case i at j·dt_i."""

    def __init__(self, n_cases, max_q, interp):
        self.R = int(math.ceil(max_q)) + 3
        self.ring = np.zeros((self.R, n_cases, 3))
        self.interp = interp

    def store(self, j, theta, omega, alpha):
        row = self.ring[j % self.R]
        row[:, 0], row[:, 1], row[:, 2] = theta, omega, alpha

    def keep(self, idx):
        self.ring = self.ring[:, idx, :]

    def at(self, pos, last, dt, cols=None):
        """(θ, ω) at the fractional node position pos = t/dt, nodes up to ``last``
        being stored (pos ≤ last); the rest state for pos ≤ 0. ``cols`` selects
        the cases (all if None; then pos, dt cover all)."""
        j = np.minimum(np.floor(pos), last - 1)  # pos = last: end of [last − 1, last]
        s = pos - j
        j = j.astype(np.int64)
        if cols is None:
            cols = np.arange(self.ring.shape[1])
        a = self.ring[j % self.R, cols]        # (n, 3) at node j
        b = self.ring[(j + 1) % self.R, cols]  # at node j + 1
        if self.interp == "hermite":
            th = hermite(s, dt, a[:, 0], a[:, 1], b[:, 0], b[:, 1])
            om = hermite(s, dt, a[:, 1], a[:, 2], b[:, 1], b[:, 2])
        else:
            th = a[:, 0] + s * (b[:, 0] - a[:, 0])
            om = a[:, 1] + s * (b[:, 1] - a[:, 1])
        rest = pos <= 0.0
        return np.where(rest, 0.0, th), np.where(rest, 0.0, om)


def locate(p, hist, cols, n, h, start, end, k, g0, g1):
    """Crossing times inside step n of signal k for the cases ``cols`` (p is their
    sub-Params), given g0 < 0 ≤ g1 at the step's ends: Illinois regula falsi with a
    bisection every fourth iteration, on the true signal, the state on the step's
    Hermite dense output. start/end are (θ, ω, θ̈) at the step's ends."""
    a, b = np.zeros_like(g0), np.ones_like(g0)  # bracket, as fractions of the step
    ga, gb = g0.copy(), g1.copy()
    last = np.zeros(len(g0), dtype=np.int8)     # which end moved last: -1 b, +1 a
    rows = np.arange(len(g0))
    for it in range(200):
        open_ = (b - a) * h > CROSSING_TOL_S
        if not open_.any():
            break
        falsi = (a * gb - b * ga) / (gb - ga)
        bisect = (it % 4 == 3) | ~((falsi > a) & (falsi < b))
        x = np.where(bisect, 0.5 * (a + b), falsi)
        th = hermite(x, h, start[0], start[1], end[0], end[1])
        om = hermite(x, h, start[1], start[2], end[1], end[2])
        th_d, om_d = hist.at(n + x * h / p.dt - p.q, n + 1, p.dt, cols)
        tau, _, fz = observe(p, n * p.dt + x * h, th, om, th_d, om_d)
        g = signals(p, th, tau, fz)[k, rows]
        hi = open_ & (g >= 0.0)
        lo = open_ & (g < 0.0)
        ga = np.where(hi & (last == -1), 0.5 * ga, ga)  # Illinois: halve the stale end
        gb = np.where(lo & (last == 1), 0.5 * gb, gb)
        b, gb = np.where(hi, x, b), np.where(hi, g, gb)
        a, ga = np.where(lo, x, a), np.where(lo, g, ga)
        last = np.where(hi, -1, np.where(lo, 1, last)).astype(np.int8)
    return n * p.dt + b * h  # the bracket's upper end: at or just past the crossing


def run(cases, interp):
    """Foot-off per case: a list of (time or None, criterion, direction)."""
    out = [(None, "", "")] * len(cases)
    p = Params.from_cases(cases)
    nc = len(cases)
    hist = History(nc, p.q.max(), interp)
    zeros = np.zeros(nc)
    theta, omega = zeros.copy(), zeros.copy()
    tau, alpha, fz = observe(p, zeros, theta, omega, zeros, zeros)
    hist.store(0, theta, omega, alpha)
    sig = signals(p, theta, tau, fz)       # signals at the current step start
    alive = ~(sig >= 0.0).any(axis=0)
    for i in np.flatnonzero(~alive):       # already past a limit at t = 0
        out[p.case[i]] = (0.0,) + SIGNALS[int(np.argmax(sig[:, i] >= 0.0))]
    nsteps = np.ceil(p.duration / p.dt - 1e-9)  # the last step ends on duration_s

    n = 0
    while alive.any():
        if (~alive).sum() * 8 >= len(alive):  # compact: drop the finished cases
            idx = np.flatnonzero(alive)
            p, hist.ring = p.sub(idx), hist.ring[:, idx, :]
            theta, omega, alpha, sig = theta[idx], omega[idx], alpha[idx], sig[:, idx]
            nsteps, alive = nsteps[idx], alive[idx]
        t = n * p.dt
        h = np.where(alive, np.minimum(p.dt, p.duration - t), 0.0)
        half = 0.5 * h
        # Delayed state at the stage times t + h/2 and t + h.
        thd_m, omd_m = hist.at(n + half / p.dt - p.q, n, p.dt)
        thd_e, omd_e = hist.at(n + h / p.dt - p.q, n, p.dt)
        tm, te = t + half, t + h
        # RK4; stage 1 is the previous step end's θ̈.
        om2 = omega + half * alpha
        al2 = observe(p, tm, theta + half * omega, om2, thd_m, omd_m)[1]
        om3 = omega + half * al2
        al3 = observe(p, tm, theta + half * om2, om3, thd_m, omd_m)[1]
        om4 = omega + h * al3
        al4 = observe(p, te, theta + h * om3, om4, thd_e, omd_e)[1]
        th1 = theta + h / 6 * (omega + 2 * om2 + 2 * om3 + om4)
        om1 = omega + h / 6 * (alpha + 2 * al2 + 2 * al3 + al4)
        tau1, al1, fz1 = observe(p, te, th1, om1, thd_e, omd_e)
        hist.store(n + 1, th1, om1, al1)

        # Criteria over (t, t + h].
        sig1 = signals(p, th1, tau1, fz1)
        crossed = (sig1 >= 0.0) & alive
        fired = crossed.any(axis=0)
        if fired.any():
            cols = np.flatnonzero(fired)
            best = np.full(len(cols), np.inf)
            which = np.zeros(len(cols), dtype=int)
            for k in range(len(SIGNALS)):
                sel = np.flatnonzero(crossed[k, cols])
                if len(sel) == 0:
                    continue
                sub = cols[sel]
                ps = p.sub(sub)
                start = (theta[sub], omega[sub], alpha[sub])
                end = (th1[sub], om1[sub], al1[sub])
                g0, g1 = sig[k, sub], sig1[k, sub]
                # g0 < 0: a signal ≥ 0 at the step start would have fired already.
                tc = locate(ps, hist, sub, n, h[sub], start, end, k, g0, g1)
                better = tc < best[sel]
                best[sel] = np.where(better, tc, best[sel])
                which[sel] = np.where(better, k, which[sel])
            for j, i in enumerate(cols):
                out[p.case[i]] = (float(best[j]),) + SIGNALS[which[j]]
        theta, omega, alpha, sig = th1, om1, al1, sig1
        n += 1
        alive &= ~fired & (n < nsteps)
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
