//! The delay line: the past trajectory, kept so delayed feedback can be read at
//! any earlier time with fourth-order accuracy.
//!
//! Every integration node stores θ, ω and the one-sided limits of θ̈ on each side.
//! Between nodes θ and ω are cubic Hermite interpolants (θ from θ and ω at both
//! ends, ω from ω and θ̈): the error is O(h⁴), the same order as RK4, so reading the
//! delayed state at RK4 stage times keeps the method fourth order.

/// One integration node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Node {
    /// Time \[s\].
    pub t: f64,
    /// θ \[rad\].
    pub theta: f64,
    /// ω \[rad/s\].
    pub omega: f64,
    /// θ̈ just before `t` \[rad/s²\].
    pub alpha_left: f64,
    /// θ̈ just after `t` \[rad/s²\].
    pub alpha_right: f64,
    /// 1/(t_next − t) \[1/s\], set when the next node is pushed (0 until then).
    pub inv_h: f64,
}

/// Cubic Hermite interpolation on \[t0, t1\] of y with slopes m.
#[inline]
pub fn hermite(t0: f64, t1: f64, y0: f64, m0: f64, y1: f64, m1: f64, t: f64) -> f64 {
    let h = t1 - t0;
    let s = (t - t0) / h;
    let s2 = s * s;
    let s3 = s2 * s;
    (2.0 * s3 - 3.0 * s2 + 1.0) * y0
        + (s3 - 2.0 * s2 + s) * h * m0
        + (-2.0 * s3 + 3.0 * s2) * y1
        + (s3 - s2) * h * m1
}

/// Each of `N` values between `t0` and `t1` by [`hermite`], from its values `y0`,
/// `y1` and rates `m0`, `m1` at the ends (a step's dense output of its internal
/// state).
#[inline]
pub fn hermite_all<const N: usize>(
    (t0, t1): (f64, f64),
    (y0, m0): (&[f64; N], &[f64; N]),
    (y1, m1): (&[f64; N], &[f64; N]),
    t: f64,
) -> [f64; N] {
    std::array::from_fn(|i| hermite(t0, t1, y0[i], m0[i], y1[i], m1[i], t))
}

/// θ and ω between two nodes, by cubic Hermite interpolation (the same as
/// [`hermite`] on each, with the basis computed once).
#[inline(always)]
pub fn interpolate(a: &Node, b: &Node, t: f64) -> (f64, f64) {
    let h = b.t - a.t;
    let s = (t - a.t) * if a.inv_h > 0.0 { a.inv_h } else { 1.0 / h };
    let s2 = s * s;
    let s3 = s2 * s;
    let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
    let h10 = (s3 - 2.0 * s2 + s) * h;
    let h01 = -2.0 * s3 + 3.0 * s2;
    let h11 = (s3 - s2) * h;
    (
        h00 * a.theta + h10 * a.omega + h01 * b.theta + h11 * b.omega,
        h00 * a.omega + h10 * a.alpha_right + h01 * b.omega + h11 * b.alpha_left,
    )
}

/// Nodes the delay line drops at a time, at least (`History::forget_before`: it
/// forgets only once this many can go, so memory is bounded by the delay, not the
/// run, at a constant cost per step).
pub const FORGET_BATCH: usize = 4096;

/// The stored past.
#[derive(Debug, Clone, Default)]
pub struct History {
    nodes: Vec<Node>,
    /// Index of the node at or before the last query: queries move forward in time,
    /// so the search starts here.
    hint: usize,
    /// Keep every node (for tests that compare with forgetting).
    pub(crate) keep_all: bool,
    /// The last [`History::at`] query's time (its bits) and reading, until the nodes
    /// change. An RK4 step reads the delay line at its midpoint twice (stages 2
    /// and 3) and at its end twice (stage 4 and the end's model): the repeats are
    /// read here, the same bits without the search and the interpolation.
    last_read: Option<(u64, (f64, f64))>,
}

impl History {
    /// Empties the history, keeping its memory.
    pub fn clear(&mut self) {
        self.nodes.clear();
        self.hint = 0;
        self.last_read = None;
    }

    /// Appends a node; times must increase.
    pub fn push(&mut self, node: Node) {
        self.push_with(node, true);
    }

    /// [`History::push`], with `cache_inv_h` whether the previous node keeps 1/h
    /// of the segment the new one closes, which [`interpolate`] otherwise
    /// computes from the same two times (the same bits either way): a scalar
    /// reading saves a division, a lane reading, which computes both, nothing, so
    /// the lane engine does not pay for it.
    #[inline(always)]
    pub(crate) fn push_with(&mut self, node: Node, cache_inv_h: bool) {
        self.last_read = None;
        if let Some(prev) = self.nodes.last_mut() {
            debug_assert!(prev.t < node.t);
            if cache_inv_h {
                prev.inv_h = 1.0 / (node.t - prev.t);
            }
        }
        self.nodes.push(node);
    }

    /// Forgets the nodes no query can reach any more: every node before the one at or
    /// before `t`, which stays, so a query at `t` or later reads the same values. Done
    /// only once at least [`FORGET_BATCH`] nodes can go, so the cost per step is
    /// constant and memory is bounded by the delay, not the run length.
    pub fn forget_before(&mut self, t: f64) {
        if self.may_forget() {
            self.forget_before_now(t);
        }
    }

    /// Whether [`History::forget_before`] may forget anything now: only once the
    /// line holds 2 × [`FORGET_BATCH`] nodes (a caller skips working out the time
    /// otherwise).
    #[inline(always)]
    pub fn may_forget(&self) -> bool {
        !self.keep_all && self.nodes.len() >= 2 * FORGET_BATCH
    }

    /// [`History::forget_before`] past its first test.
    #[cold]
    fn forget_before_now(&mut self, t: f64) {
        // The first node that must stay: the last one at or before t.
        let keep = self.nodes.partition_point(|n| n.t <= t).saturating_sub(1);
        if keep >= FORGET_BATCH {
            self.last_read = None;
            self.nodes.drain(..keep);
            self.hint = self.hint.saturating_sub(keep);
        }
    }

    /// The last node.
    pub fn last_mut(&mut self) -> &mut Node {
        self.last_read = None;
        self.nodes
            .last_mut()
            .expect("history starts with the initial state")
    }

    /// The stored nodes.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// θ̈ at time `t` \[rad/s²\]: linear between the one-sided values at the nodes
    /// (second-order accurate; used only by the acceleration feedback). Before the
    /// first node 0 (at rest), at or after the last node its left value.
    #[inline]
    pub fn alpha_at(&mut self, t: f64) -> f64 {
        if t <= self.nodes[0].t {
            return 0.0;
        }
        let i = self.segment(t);
        let nodes = &self.nodes;
        if i == nodes.len() - 1 {
            return nodes[i].alpha_left;
        }
        let (a, b) = (&nodes[i], &nodes[i + 1]);
        let s = (t - a.t) / (b.t - a.t);
        a.alpha_right + s * (b.alpha_left - a.alpha_right)
    }

    /// The index of the node at or before `t` (> the first node's time), searched from
    /// the last query's: queries move forward in time, a step at a time.
    #[inline]
    fn segment(&mut self, t: f64) -> usize {
        let nodes = &self.nodes;
        let last = nodes.len() - 1;
        let mut i = self.hint.min(last);
        while i < last && nodes[i + 1].t <= t {
            i += 1;
        }
        // t > nodes[0].t, so this stops at 0 at the latest.
        while nodes[i].t > t {
            i -= 1;
        }
        self.hint = i;
        i
    }

    /// θ and ω at time `t`. Before the first node the first node's state is held
    /// (the passenger was at rest in that state); at or after the last node, the
    /// last node's state.
    #[inline]
    pub fn at(&mut self, t: f64) -> (f64, f64) {
        let bits = t.to_bits();
        if let Some((b, read)) = self.last_read {
            if b == bits {
                return read;
            }
        }
        let read = match self.reading(t) {
            Reading::Held(theta, omega) => (theta, omega),
            Reading::Between(a, b) => interpolate(a, b, t),
        };
        self.last_read = Some((bits, read));
        read
    }

    /// What [`History::at`] reads at `t`: a node's state as it is, or the two
    /// nodes it interpolates between (the lane engine interpolates lane-wise).
    #[inline(always)]
    pub(crate) fn reading(&mut self, t: f64) -> Reading<'_> {
        let first = &self.nodes[0];
        if t <= first.t {
            return Reading::Held(first.theta, first.omega);
        }
        let i = self.segment(t);
        let nodes = &self.nodes;
        let last = nodes.len() - 1;
        if i == last {
            let n = &nodes[last];
            return Reading::Held(n.theta, n.omega);
        }
        Reading::Between(&nodes[i], &nodes[i + 1])
    }
}

impl History {
    /// [`History::reading`], and with `Between(a, b)` the nodes from `a` on (the
    /// lane engine's window on the delay line takes the first few).
    #[inline(always)]
    pub(crate) fn reading_ahead(&mut self, t: f64) -> (Reading<'_>, &[Node]) {
        let first = &self.nodes[0];
        if t <= first.t {
            return (Reading::Held(first.theta, first.omega), &[]);
        }
        let i = self.segment(t);
        let nodes = &self.nodes;
        let last = nodes.len() - 1;
        if i == last {
            let n = &nodes[last];
            return (Reading::Held(n.theta, n.omega), &[]);
        }
        (Reading::Between(&nodes[i], &nodes[i + 1]), &nodes[i..])
    }
}

/// What the delay line reads at an instant ([`History::reading`]).
pub(crate) enum Reading<'h> {
    /// (θ, ω) of a node, held.
    Held(f64, f64),
    /// Interpolated between these nodes.
    Between(&'h Node, &'h Node),
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node(t: f64, theta: f64) -> Node {
        Node {
            t,
            theta,
            omega: 1.0,
            alpha_left: 0.5,
            alpha_right: 0.5,
            inv_h: 0.0,
        }
    }

    /// The remembered last reading is only a shortcut: after every change of the
    /// nodes (a push, the last node's limits set, a clear) a query at the same time
    /// reads what a fresh delay line with those nodes reads.
    #[test]
    fn a_repeated_reading_follows_every_change_of_the_nodes() {
        let fresh = |nodes: &[Node], t: f64| {
            let mut h = History::default();
            for &n in nodes {
                h.push(n);
            }
            h.at(t)
        };
        let mut h = History::default();
        let mut nodes = vec![node(0.0, 0.0), node(0.1, 0.2)];
        for &n in &nodes {
            h.push(n);
        }
        // Past the last node: held, then interpolated once a node follows.
        let t = 0.15;
        assert_eq!(h.at(t), fresh(&nodes, t));
        assert_eq!(h.at(t), (0.2, 1.0));
        nodes.push(node(0.2, 0.3));
        h.push(nodes[2]);
        assert_eq!(h.at(t), fresh(&nodes, t));
        assert_ne!(h.at(t), (0.2, 1.0));
        // The last node's right limit changes the segment after it (none yet) and
        // its own held value stays; a reading inside the last segment uses its left
        // limit.
        let t = 0.19;
        let before = h.at(t);
        h.last_mut().alpha_left = -40.0;
        nodes[2].alpha_left = -40.0;
        assert_eq!(h.at(t), fresh(&nodes, t));
        assert_ne!(h.at(t), before);
        // Forgetting old nodes (in batches of FORGET_BATCH) keeps every reading
        // at or after the time forgotten before.
        let mut long: Vec<Node> = (0..2 * FORGET_BATCH + 10)
            .map(|i| node(i as f64 * 1e-3, (i as f64).sin()))
            .collect();
        h.clear();
        for &n in &long {
            h.push(n);
        }
        let t = (2 * FORGET_BATCH) as f64 * 1e-3 + 2.5e-4;
        let read = h.at(t);
        h.forget_before(t - 0.1);
        assert!(h.nodes().len() < long.len());
        assert_eq!(h.at(t), read);
        long.drain(..long.len() - h.nodes().len());
        assert_eq!(h.at(t), fresh(&long, t));
        h.clear();
        h.push(node(0.0, 7.0));
        assert_eq!(h.at(t), (7.0, 1.0));
    }
}
