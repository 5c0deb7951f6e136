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

/// θ and ω between two nodes, by cubic Hermite interpolation.
#[inline]
pub fn interpolate(a: &Node, b: &Node, t: f64) -> (f64, f64) {
    (
        hermite(a.t, b.t, a.theta, a.omega, b.theta, b.omega, t),
        hermite(a.t, b.t, a.omega, a.alpha_right, b.omega, b.alpha_left, t),
    )
}

/// The stored past.
#[derive(Debug, Clone, Default)]
pub struct History {
    nodes: Vec<Node>,
    /// Index of the node at or before the last query: queries move forward in time,
    /// so the search starts here.
    hint: usize,
}

impl History {
    /// Empties the history, keeping its memory.
    pub fn clear(&mut self) {
        self.nodes.clear();
        self.hint = 0;
    }

    /// Appends a node; times must increase.
    pub fn push(&mut self, node: Node) {
        debug_assert!(self.nodes.last().is_none_or(|n| n.t < node.t));
        self.nodes.push(node);
    }

    /// The last node.
    pub fn last_mut(&mut self) -> &mut Node {
        self.nodes
            .last_mut()
            .expect("history starts with the initial state")
    }

    /// The stored nodes.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// θ and ω at time `t`. Before the first node the first node's state is held
    /// (the passenger was at rest in that state); at or after the last node, the
    /// last node's state.
    #[inline]
    pub fn at(&mut self, t: f64) -> (f64, f64) {
        let nodes = &self.nodes;
        let first = &nodes[0];
        if t <= first.t {
            return (first.theta, first.omega);
        }
        let last = nodes.len() - 1;
        let mut i = self.hint.min(last);
        while i > 0 && nodes[i].t > t {
            i -= 1;
        }
        while i < last && nodes[i + 1].t <= t {
            i += 1;
        }
        self.hint = i;
        if i == last {
            let n = &nodes[last];
            return (n.theta, n.omega);
        }
        interpolate(&nodes[i], &nodes[i + 1], t)
    }
}
