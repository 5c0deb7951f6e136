//! Each lane's window on its delay line: [`WINDOW_NODES`] consecutive nodes,
//! copied into the lanes when a reading last missed it, so that most readings (the
//! query moves half a step at a time, a segment is a step long) find their segment
//! lane-wise, without the scalar search
//! ([`crate::sim::history::History::reading`]) or the gather of its nodes.
//!
//! Exact: `History::reading` returns `Between(a, b)` for the unique consecutive
//! nodes with `a.t ≤ t < b.t` (t after the first node), and the window holds
//! consecutive nodes; what a reading uses of them (`t`, θ, ω, `a`'s right θ̈ and
//! `1/h`, `b`'s left θ̈) never changes once the next node exists (only the last
//! node's right θ̈ is rewritten, at a breakpoint, and a node's `1/h` is set when
//! the next one is pushed; forgetting drops nodes without changing the others).
//! So a query strictly inside the window's first segment (strictly after its
//! start: at the delay line's first node a reading holds instead) or in any later
//! one gets the same nodes the search would. A window is emptied when its lane takes
//! a new run.

use crate::sim::history::Node;
use crate::sim::lanes::mask::{mask, select};

/// The nodes in a window. The readings move one node a step, so a window of W
/// nodes serves about W − 2 steps between refills (our choice: with 5 the
/// gentle-braking benchmark ran in 0.53 s against 0.60 s with 3, minimum of four
/// rounds each, for 0.7 % fewer instructions; 8 was no faster than 5;
/// docs/performance.md, "Session 8").
pub const WINDOW_NODES: usize = 5;
const W: usize = WINDOW_NODES;

/// The nodes of every lane's window, one array per field and node (a NaN time: no
/// node there, every query that would need it misses).
#[derive(Debug, Clone)]
pub struct Window<const N: usize> {
    t: [[f64; N]; W],
    theta: [[f64; N]; W],
    omega: [[f64; N]; W],
    alpha_left: [[f64; N]; W],
    alpha_right: [[f64; N]; W],
    inv_h: [[f64; N]; W],
}

impl<const N: usize> Default for Window<N> {
    fn default() -> Self {
        Window {
            t: [[f64::NAN; N]; W],
            theta: [[0.0; N]; W],
            omega: [[0.0; N]; W],
            alpha_left: [[0.0; N]; W],
            alpha_right: [[0.0; N]; W],
            inv_h: [[0.0; N]; W],
        }
    }
}

/// A segment's two nodes in every lane, one array per field a reading uses: `a_*`
/// its start (t, θ, ω, the right θ̈, `1/h`), `b_*` its end (t, θ, ω, the left θ̈).
#[derive(Debug, Clone, Copy)]
pub struct Segments<const N: usize> {
    pub a_t: [f64; N],
    pub a_theta: [f64; N],
    pub a_omega: [f64; N],
    pub a_alpha: [f64; N],
    pub a_inv_h: [f64; N],
    pub b_t: [f64; N],
    pub b_theta: [f64; N],
    pub b_omega: [f64; N],
    pub b_alpha: [f64; N],
}

impl<const N: usize> Window<N> {
    /// Lane `l` has no window (its delay line was cleared).
    #[inline(always)]
    pub fn clear(&mut self, l: usize) {
        for i in 0..W {
            self.t[i][l] = f64::NAN;
        }
    }

    /// Lane `l`'s window becomes the first [`WINDOW_NODES`] of the consecutive
    /// nodes `nodes` (at least two; fewer than that many leave the rest empty).
    #[inline(always)]
    pub fn fill(&mut self, l: usize, nodes: &[Node]) {
        debug_assert!(nodes.len() >= 2);
        for i in 0..W {
            let n = nodes.get(i).copied().unwrap_or(Node {
                t: f64::NAN,
                theta: 0.0,
                omega: 0.0,
                alpha_left: 0.0,
                alpha_right: 0.0,
                inv_h: 0.0,
            });
            self.t[i][l] = n.t;
            self.theta[i][l] = n.theta;
            self.omega[i][l] = n.omega;
            self.alpha_left[i][l] = n.alpha_left;
            self.alpha_right[i][l] = n.alpha_right;
            self.inv_h[i][l] = n.inv_h;
        }
    }

    /// Which lanes' queries `tq` fall in their windows (see the module's
    /// documentation), and the segment each of those falls in.
    #[inline(always)]
    pub fn find(&self, tq: &[f64; N]) -> ([u64; N], Segments<N>) {
        let w = self;
        // Segment 0 in every lane, replaced by the later one a query falls in.
        let mut s = Segments {
            a_t: w.t[0],
            a_theta: w.theta[0],
            a_omega: w.omega[0],
            a_alpha: w.alpha_right[0],
            a_inv_h: w.inv_h[0],
            b_t: w.t[1],
            b_theta: w.theta[1],
            b_omega: w.omega[1],
            b_alpha: w.alpha_left[1],
        };
        let mut hit = [0u64; N];
        for l in 0..N {
            let q = tq[l];
            // Segment 0 strictly after its start, the others from theirs; they
            // are disjoint, so at most one takes the lane (selects).
            let mut any = mask((w.t[0][l] < q) & (q < w.t[1][l]));
            for i in 1..W - 1 {
                let (ta, tb) = (w.t[i][l], w.t[i + 1][l]);
                let m = mask((ta <= q) & (q < tb));
                any |= m;
                s.a_t[l] = select(m, ta, s.a_t[l]);
                s.a_theta[l] = select(m, w.theta[i][l], s.a_theta[l]);
                s.a_omega[l] = select(m, w.omega[i][l], s.a_omega[l]);
                s.a_alpha[l] = select(m, w.alpha_right[i][l], s.a_alpha[l]);
                s.a_inv_h[l] = select(m, w.inv_h[i][l], s.a_inv_h[l]);
                s.b_t[l] = select(m, tb, s.b_t[l]);
                s.b_theta[l] = select(m, w.theta[i + 1][l], s.b_theta[l]);
                s.b_omega[l] = select(m, w.omega[i + 1][l], s.b_omega[l]);
                s.b_alpha[l] = select(m, w.alpha_left[i + 1][l], s.b_alpha[l]);
            }
            hit[l] = any;
        }
        (hit, s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::history::{History, Reading};

    /// A delay line of `n` nodes at the times `times` (increasing), each field a
    /// different value, `1/h` set by the pushes.
    fn line(times: &[f64]) -> History {
        let mut h = History::default();
        for (i, &t) in times.iter().enumerate() {
            let v = i as f64;
            h.push(Node {
                t,
                theta: 0.1 * v,
                omega: 0.2 * v,
                alpha_left: 0.3 * v,
                alpha_right: 0.4 * v,
                inv_h: 0.0,
            });
        }
        h
    }

    /// Wherever a query lands (on a node's time, between, before the first node,
    /// at or past the last), a window filled from any segment finds either nothing
    /// or exactly the segment `History::reading` gives: never one of a held
    /// reading (at or before the first node, at or past the last).
    #[test]
    fn a_window_finds_the_searched_segment_or_nothing() {
        // A uniform grid with a shortened step (a breakpoint) in it.
        let times = [0.0, 0.005, 0.01, 0.0123, 0.015, 0.02, 0.025];
        let mut h = line(&times);
        let mut queries = vec![-0.001, 0.03];
        for w in times.windows(2) {
            queries.extend([
                w[0],
                0.5 * (w[0] + w[1]),
                w[1],
                f64::from_bits(w[1].to_bits() - 1),
            ]);
        }
        let nodes = h.nodes().to_vec();
        let mut hits = 0;
        for start in 0..nodes.len() - 1 {
            let mut window = Window::<4>::default();
            window.fill(1, &nodes[start..]);
            for &q in &queries {
                let (hit, s) = window.find(&[f64::NAN, q, f64::NAN, f64::NAN]);
                assert!(
                    hit[0] == 0 && hit[2] == 0 && hit[3] == 0,
                    "an empty window hit"
                );
                if hit[1] == 0 {
                    continue;
                }
                hits += 1;
                let Reading::Between(a, b) = h.reading(q) else {
                    panic!("query {q}: the window hit where the reading holds");
                };
                let found = (
                    s.a_t[1],
                    s.a_theta[1],
                    s.a_omega[1],
                    s.a_alpha[1],
                    s.a_inv_h[1],
                );
                let want = (a.t, a.theta, a.omega, a.alpha_right, a.inv_h);
                assert_eq!(found, want, "query {q}, window from {start}");
                let found = (s.b_t[1], s.b_theta[1], s.b_omega[1], s.b_alpha[1]);
                assert_eq!(found, (b.t, b.theta, b.omega, b.alpha_left), "query {q}");
            }
        }
        assert!(hits > 30, "{hits} hits");
        // A query on the first node's time holds it: no window hits there.
        let mut window = Window::<4>::default();
        window.fill(0, &nodes);
        assert_eq!(window.find(&[0.0; 4]).0[0], 0);
        assert!(matches!(h.reading(0.0), Reading::Held(..)));
    }
}
