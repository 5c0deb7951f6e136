#!/usr/bin/env python3
"""SciPy peer of upright: one case at a time with ``solve_ivp`` (DOP853, tight
tolerances), the delay by the method of steps, the balance criteria as events.

Model (SI units), θ forward tilt about the ankle, ω = dθ/dt:

    a(t)   trapezoid: ramps at the jerk from onset to the signed peak, holds, ramps back
    a_b  = f·a(t)                                  (f = facing, ±1)
    τ    = clamp(K·θ + B·ω + Ka·θ(t−d) + Da·ω(t−d), −Tmax, Tmax)
    I·θ̈  = M·g·L·sin θ − M·L·a_b·cos θ − τ,        I = M·L² + Ic
    F_z  = M·(g − L·(θ̈·sin θ + ω²·cos θ))

with the past (t < 0) at rest. Foot-off is the first time one of the four signals
θ − lim_f, −θ − lim_b, τ − F_z·toe, −τ − F_z·heel reaches 0.

The delay (method of steps)
---------------------------
``solve_ivp`` integrates ODEs, not delay equations, so the run is cut into
segments no longer than the delay d: the multiples of d, plus the profile's
corners and their copies delayed by d and 2d (where the right-hand side loses
smoothness; ending a segment there spares the step-size control a kink). For t in
a segment [a, b], t − d ≤ b − d ≤ a, so the delayed state is always in segments
already finished. Each segment is solved with ``dense_output=True`` and its
``OdeSolution`` is kept; the delayed state θ(t−d), ω(t−d) is read from the
continuous extension of the segment that holds t − d (DOP853's 7th-order
interpolant), and is (0, 0) for t − d ≤ 0. The end state of one segment starts the
next. The four signals are terminal ``events`` (direction +1), so solve_ivp
locates the crossing by root finding on its dense output.

    python3 scipy_peer.py cases.csv --out results.csv [--limit N] [--method DOP853]
"""

import argparse
import bisect
import math
import sys
import time

from scipy.integrate import solve_ivp

from casefile import GRAVITY_MPS2, read_cases, write_results

# Names of the four event signals, in the order of CasePeer.signals().
SIGNALS = [
    ("angle", "forward"),
    ("angle", "backward"),
    ("cop", "forward"),
    ("cop", "backward"),
]


class CasePeer:
    """One case: its constants, its delayed history and its right-hand side."""

    def __init__(self, c):
        self.m = c["mass_kg"]
        self.l = c["com_height_m"]
        self.inertia = self.m * self.l**2 + c["inertia_com_kgm2"]  # about the ankle
        self.mgl = self.m * GRAVITY_MPS2 * self.l
        self.ml = self.m * self.l
        self.facing = c["facing"]
        self.k = c["passive_stiffness_nm_per_rad"]
        self.b = c["passive_damping_nms_per_rad"]
        self.tmax = c["max_torque_nm"]
        self.toe = c["toe_m"]
        self.heel = c["heel_m"]
        self.ka = c["gain_nm_per_rad"]
        self.da = c["damping_nms_per_rad"]
        self.delay = c["delay_s"]
        self.duration = c["duration_s"]
        self.lim_f = math.radians(c["forward_limit_deg"])
        self.lim_b = math.radians(c["backward_limit_deg"])
        # Trapezoid: a(t) = s·J·(clip(t − t0, 0, r) − clip(t − t2, 0, r)).
        self.t0 = c["onset_s"]
        self.jerk_signed = math.copysign(c["jerk_mps3"], c["peak_mps2"])
        self.ramp = abs(c["peak_mps2"]) / c["jerk_mps3"]
        self.t2 = self.t0 + self.ramp + c["hold_s"]  # start of the ramp back
        self.corners = [self.t0, self.t0 + self.ramp, self.t2, self.t2 + self.ramp]
        # Finished segments: start times and their dense outputs.
        self.seg_start = []
        self.seg_sol = []
        # One-entry cache: the events ask for the same (t, y) four times in a row.
        self._key = None
        self._obs = None

    def accel(self, t):
        """Vehicle acceleration a(t) [m/s²]."""
        r = self.ramp
        up = min(max(t - self.t0, 0.0), r)
        down = min(max(t - self.t2, 0.0), r)
        return self.jerk_signed * (up - down)

    def delayed(self, t):
        """(θ, ω) at an earlier time t, from the finished segments; rest before 0."""
        if t <= 0.0:
            return 0.0, 0.0
        i = bisect.bisect_right(self.seg_start, t) - 1
        y = self.seg_sol[i](t)
        return y[0], y[1]

    def observe(self, t, theta, omega):
        """(τ, θ̈, F_z) at time t in state (θ, ω)."""
        key = (t, theta, omega)
        if key == self._key:
            return self._obs
        th_d, om_d = self.delayed(t - self.delay)
        tau = self.k * theta + self.b * omega + self.ka * th_d + self.da * om_d
        tau = min(max(tau, -self.tmax), self.tmax)
        s, c = math.sin(theta), math.cos(theta)
        a_b = self.facing * self.accel(t)
        alpha = (self.mgl * s - self.ml * a_b * c - tau) / self.inertia
        fz = self.m * (GRAVITY_MPS2 - self.l * (alpha * s + omega * omega * c))
        self._key, self._obs = key, (tau, alpha, fz)
        return self._obs

    def rhs(self, t, y):
        return [y[1], self.observe(t, y[0], y[1])[1]]

    def signals(self, t, y):
        """The four criterion signals (negative while balanced)."""
        tau, _, fz = self.observe(t, y[0], y[1])
        return (
            y[0] - self.lim_f,
            -y[0] - self.lim_b,
            tau - fz * self.toe,
            -tau - fz * self.heel,
        )

    def events(self):
        """One terminal event function per signal, each firing on a rise through 0."""
        funcs = []
        for k in range(len(SIGNALS)):
            def g(t, y, k=k):
                return self.signals(t, y)[k]
            g.terminal = True
            g.direction = 1.0
            funcs.append(g)
        return funcs

    def segment_ends(self):
        """Segment boundaries in (0, duration]: the delay grid, corners, delayed corners."""
        d, T = self.delay, self.duration
        pts = [k * d for k in range(1, int(T / d) + 1)]
        for c in self.corners:
            pts += [c, c + d, c + 2 * d]
        pts = sorted(p for p in pts if 0.0 < p < T)
        ends = []
        for p in pts:
            if not ends or p - ends[-1] > 1e-9:
                ends.append(p)
        if ends and T - ends[-1] <= 1e-9:
            ends.pop()
        ends.append(T)
        return ends

    def run(self, method, rtol, atol):
        """Foot-off (time, criterion, direction), or (None, '', '') if balanced."""
        y = [0.0, 0.0]
        s0 = self.signals(0.0, y)
        for k, g in enumerate(s0):
            if g >= 0.0:
                return (0.0,) + SIGNALS[k]
        events = self.events()
        t = 0.0
        for end in self.segment_ends():
            sol = solve_ivp(
                self.rhs,
                (t, end),
                y,
                method=method,
                rtol=rtol,
                atol=atol,
                dense_output=True,
                events=events,
            )
            if sol.status < 0:
                raise RuntimeError(f"solve_ivp failed at t = {t}: {sol.message}")
            if sol.status == 1:  # a terminal event: the earliest one is foot-off
                fired = [(te[0], k) for k, te in enumerate(sol.t_events) if len(te)]
                tc, k = min(fired)
                return (tc,) + SIGNALS[k]
            self.seg_start.append(t)
            self.seg_sol.append(sol.sol)
            t, y = end, sol.y[:, -1]
        return (None, "", "")


def main():
    ap = argparse.ArgumentParser(description="SciPy solve_ivp peer of upright")
    ap.add_argument("cases", help="case file (see casefile.py)")
    ap.add_argument("--out", required=True, help="result file to write")
    ap.add_argument("--limit", type=int, default=None, help="run only the first N cases")
    ap.add_argument("--method", default="DOP853", choices=["DOP853", "RK45", "Radau", "LSODA"])
    ap.add_argument("--rtol", type=float, default=1e-10)
    ap.add_argument("--atol", type=float, default=1e-12)
    args = ap.parse_args()

    cases = read_cases(args.cases, args.limit)
    start = time.perf_counter()
    rows = []
    for i, c in enumerate(cases):
        rows.append((i,) + CasePeer(c).run(args.method, args.rtol, args.atol))
    wall = time.perf_counter() - start
    write_results(args.out, rows)
    n = max(len(cases), 1)
    print(
        f"scipy_peer ({args.method}, rtol {args.rtol:g}, atol {args.atol:g}): "
        f"{len(cases)} cases in {wall:.3f} s wall, {1e3 * wall / n:.3f} ms per case",
        file=sys.stderr,
    )


if __name__ == "__main__":
    main()
