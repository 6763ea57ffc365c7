//! A tabulated flow characteristic `Q(Δp)`, for valve networks whose exact
//! evaluation is iterative.
//!
//! A valve network with parts in series and in parallel finds its flow at a
//! pressure drop by nested root finding ([`super::valve_network`]), about a
//! microsecond per call; a stiff solver calls it a few hundred thousand times in
//! a standard VDA. The characteristic depends on the pressure drop alone (the
//! fluid properties are fixed for a model), so it is computed once per build
//! and tabulated, as the shim-stack lift of the force method is.
//!
//! # Interpolant
//!
//! Piecewise cubic Hermite on nodes `Δp_k` with the exact values `Q_k` and the
//! exact slopes `Q'_k` at each node: on `[Δp_k, Δp_{k+1}]`, with
//! `h = Δp_{k+1} − Δp_k` and `s = (Δp − Δp_k)/h`,
//!
//! `Q = h00(s) Q_k + h10(s) h Q'_k + h01(s) Q_{k+1} + h11(s) h Q'_{k+1}`,
//!
//! whose error is `h⁴ max|Q''''|/384` where `Q` is smooth. The slope returned
//! is the interpolant's own derivative, so a solver's Jacobian is consistent
//! with the right-hand side it differentiates.
//!
//! # Nodes
//!
//! Adaptive: the start grid is `Δp = 0`, `±2^k Pa` up to the range and the
//! network's opening pressures; an interval is split at its midpoint until the
//! interpolant agrees with the exact characteristic at `s = 1/4, 1/2, 3/4` to
//! `atol + rtol·|Q|`. Turbulent flow `Q ∝ √Δp` then needs nodes at a constant
//! ratio (about 2 % apart for `rtol = 1e-9`); a kink (a shim stack lifting off
//! its preload, a valve reaching its stop) is enclosed by ever shorter intervals
//! until the error bound holds there too (or the interval is `1e-12` relative
//! short). Beyond the tabulated range the caller evaluates the exact
//! characteristic, and everywhere when the tolerance would take more than
//! 200 000 nodes (the table is then not complete and covers nothing).

use crate::node_index::NodeIndex;
use crate::table::hermite_basis;

/// The tabulated characteristic.
#[derive(Debug, Clone, PartialEq)]
pub struct FlowTable {
    dp: Vec<f64>,
    q: Vec<f64>,
    dq: Vec<f64>,
    /// Bucket index of the nodes.
    index: NodeIndex,
    /// Whether the table met its tolerance everywhere (false when it would need
    /// more than [`MAX_NODES`] nodes: then [`FlowTable::eval`] covers nothing and
    /// the caller evaluates the exact characteristic).
    complete: bool,
}

/// Largest number of nodes (a guard; real networks need a few thousand).
const MAX_NODES: usize = 200_000;

impl FlowTable {
    /// Tabulates `f(Δp) -> (Q, dQ/dΔp)` on `[−dp_max, dp_max]` (Pa) to
    /// `atol + rtol·|Q|`; `extra_nodes` (e.g. opening pressures) join the start
    /// grid when inside the range.
    pub fn new(
        f: impl Fn(f64) -> (f64, f64),
        dp_max: f64,
        rtol: f64,
        atol: f64,
        extra_nodes: &[f64],
    ) -> Self {
        let dp_max = if dp_max.is_finite() && dp_max > 1.0 {
            dp_max
        } else {
            1.0
        };
        let mut start = vec![0.0, dp_max, -dp_max];
        let mut p = 1.0;
        while p < dp_max {
            start.push(p);
            start.push(-p);
            p *= 2.0;
        }
        start.extend(
            extra_nodes
                .iter()
                .copied()
                .filter(|x| x.is_finite() && x.abs() < dp_max),
        );
        start.sort_by(f64::total_cmp);
        start.dedup();

        let node = |x: f64| {
            let (q, d) = f(x);
            (x, q, d)
        };
        // Accepted nodes, built left to right; a stack of pending right ends.
        let mut out: Vec<(f64, f64, f64)> = Vec::with_capacity(4 * start.len());
        let mut pending: Vec<(f64, f64, f64)> = start.iter().rev().map(|&x| node(x)).collect();
        let mut left = pending.pop().expect("the start grid is never empty");
        out.push(left);
        let mut complete = true;
        while let Some(right) = pending.pop() {
            if Self::interval_ok(&f, left, right, rtol, atol) {
                out.push(right);
                left = right;
            } else if out.len() + pending.len() >= MAX_NODES {
                complete = false;
                break;
            } else {
                pending.push(right);
                pending.push(node(0.5 * (left.0 + right.0)));
            }
        }
        let dp: Vec<f64> = out.iter().map(|n| n.0).collect();
        Self {
            index: NodeIndex::new(&dp),
            dp,
            q: out.iter().map(|n| n.1).collect(),
            dq: out.iter().map(|n| n.2).collect(),
            complete,
        }
    }

    fn interval_ok(
        f: &impl Fn(f64) -> (f64, f64),
        a: (f64, f64, f64),
        b: (f64, f64, f64),
        rtol: f64,
        atol: f64,
    ) -> bool {
        let h = b.0 - a.0;
        let scale = a.0.abs().max(b.0.abs()).max(1e-3);
        if h <= 1e-12 * scale {
            return true;
        }
        [0.25, 0.5, 0.75].iter().all(|&s| {
            let x = a.0 + s * h;
            let exact = f(x).0;
            let (approx, _) = hermite(a, b, s);
            (approx - exact).abs() <= atol + rtol * exact.abs()
        })
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.dp.len()
    }

    /// Whether the table has no nodes (never, once built).
    pub fn is_empty(&self) -> bool {
        self.dp.is_empty()
    }

    /// The nodes `Δp_k`, Pa, increasing.
    pub fn nodes(&self) -> &[f64] {
        &self.dp
    }

    /// The tabulated range `(Δp_min, Δp_max)`, Pa.
    pub fn range(&self) -> (f64, f64) {
        (self.dp[0], self.dp[self.dp.len() - 1])
    }

    /// Whether the table meets its tolerance over its whole range.
    pub fn is_complete(&self) -> bool {
        self.complete
    }

    /// `(Q, dQ/dΔp)` at `dp`, or `None` outside the tabulated range (everywhere
    /// when the table is not complete).
    #[inline]
    pub fn eval(&self, dp: f64) -> Option<(f64, f64)> {
        let n = self.dp.len();
        if !(self.complete && dp >= self.dp[0] && dp <= self.dp[n - 1]) {
            return None;
        }
        let k = self.index.interval(&self.dp, dp);
        let a = (self.dp[k], self.q[k], self.dq[k]);
        let b = (self.dp[k + 1], self.q[k + 1], self.dq[k + 1]);
        Some(hermite(a, b, (dp - a.0) / (b.0 - a.0)))
    }
}

/// The cubic Hermite interpolant between nodes `a`, `b` (`(x, y, y')`) at
/// `s ∈ [0, 1]`: `(y, dy/dx)`.
#[inline]
fn hermite(a: (f64, f64, f64), b: (f64, f64, f64), s: f64) -> (f64, f64) {
    let h = b.0 - a.0;
    let [h00, h10, h01, h11] = hermite_basis(s);
    let y = h00 * a.1 + h10 * h * a.2 + h01 * b.1 + h11 * h * b.2;
    // d/dx of the basis: (6s² − 6s)/h, 3s² − 4s + 1, (−6s² + 6s)/h, 3s² − 2s.
    let s2 = s * s;
    let dy = (6.0 * s2 - 6.0 * s) / h * (a.1 - b.1)
        + (3.0 * s2 - 4.0 * s + 1.0) * a.2
        + (3.0 * s2 - 2.0 * s) * b.2;
    (y, dy)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A turbulent orifice with a laminar core and a preloaded one-way branch:
    /// smooth parts, a kink, a square root.
    fn valve(dp: f64) -> (f64, f64) {
        let k = 2e-7;
        let p_t = 2e3;
        let (mut q, mut d) = if dp.abs() < p_t {
            let c = k / p_t.sqrt();
            (c * dp, c)
        } else {
            let r = dp.abs().sqrt();
            (k * (2.0 * r - p_t.sqrt()).copysign(dp), k / r)
        };
        let p_open = 3e5;
        if dp > p_open {
            q += 1e-10 * (dp - p_open);
            d += 1e-10;
        }
        (q, d)
    }

    #[test]
    fn matches_the_exact_characteristic_to_its_tolerance() {
        let t = FlowTable::new(valve, 1e8, 1e-9, 1e-15, &[3e5]);
        assert!(t.len() < 20_000, "{} nodes", t.len());
        assert!(t.is_complete());
        let mut worst = 0.0_f64;
        for i in 0..20_001 {
            // Log-spaced in both directions, plus the kink's neighbourhood.
            let s = i as f64 / 20_000.0;
            for dp in [
                1e-2 * 1e10_f64.powf(s),
                -1e-2 * 1e10_f64.powf(s),
                3e5 * (0.99 + 0.02 * s),
            ] {
                let (q, _) = t.eval(dp).unwrap();
                let exact = valve(dp).0;
                worst = worst.max((q - exact).abs() / (1e-15 + 1e-9 * exact.abs()));
            }
        }
        assert!(worst <= 1.0, "error {worst} times the tolerance");
    }

    #[test]
    fn slope_is_the_interpolants_derivative() {
        let t = FlowTable::new(valve, 1e8, 1e-9, 1e-15, &[]);
        for dp in [-5e6_f64, -1e3, 0.5, 7e2, 1e4, 2.9e5, 4e5, 3e7] {
            let h = 1e-6 * dp.abs().max(1.0);
            let fd = (t.eval(dp + h).unwrap().0 - t.eval(dp - h).unwrap().0) / (2.0 * h);
            let (_, d) = t.eval(dp).unwrap();
            assert!((fd - d).abs() <= 1e-5 * d.abs(), "{dp}: {fd} vs {d}");
            // And close to the exact slope away from the kink.
            assert!((d - valve(dp).1).abs() <= 1e-4 * d.abs(), "{dp}");
        }
    }

    #[test]
    fn a_table_that_cannot_meet_its_tolerance_covers_nothing() {
        // Oscillating far faster than any affordable node spacing resolves.
        let wild = |dp: f64| ((1e4 * dp).sin(), 1e4 * (1e4 * dp).cos());
        let t = FlowTable::new(wild, 1e6, 1e-9, 0.0, &[]);
        assert!(!t.is_complete());
        assert!(t.eval(0.0).is_none() && t.eval(2e3).is_none());
    }

    #[test]
    fn outside_the_range_gives_none() {
        let t = FlowTable::new(valve, 1e6, 1e-9, 1e-15, &[]);
        assert_eq!(t.range(), (-1e6, 1e6));
        assert!(t.eval(1.0000001e6).is_none());
        assert!(t.eval(-2e6).is_none());
        assert!(t.eval(f64::NAN).is_none());
        assert!(t.eval(1e6).is_some());
        assert!(t.eval(-1e6).is_some());
    }
}
