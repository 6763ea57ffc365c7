//! Each part's flow, pressure drop and lift against the pressure drop over its valve network,
//! tabulated: the per-sample outputs of a damper model without the nested
//! root finding of [`super::valve_network::ValveNetwork::report`].
//!
//! On the nodes of the network's [`super::flow_table::FlowTable`] (dense where
//! the characteristic bends, about 2 % apart in turbulent flow) the exact
//! reports are stored; between nodes each quantity is interpolated by the
//! shape-preserving piecewise cubic Hermite (PCHIP) of [`crate::table`]
//! (slopes the weighted harmonic mean of the neighbouring secants, zero at a
//! local extremum or a flat stretch), so a closed valve reports exactly zero
//! lift and no quantity overshoots its node values. The error is third order
//! in the node spacing. Beyond the tabulated range the caller reports exactly.

use super::oil::FluidProperties;
use super::valve_network::{PartReport, ValveNetwork};
use crate::table::{hermite_basis, pchip_derivatives};

/// The tabulated part reports of one network.
#[derive(Debug, Clone, PartialEq)]
pub struct ValveReportTable {
    dp: Vec<f64>,
    n_parts: usize,
    /// Per node, per part: `[flow, pressure drop, lift]`, node-major.
    values: Vec<[f64; 3]>,
    /// PCHIP slopes of `values`, same layout.
    slopes: Vec<[f64; 3]>,
}

impl ValveReportTable {
    /// Tabulates `net`'s part reports at the pressure drops `nodes` (Pa,
    /// strictly increasing); with fewer than two nodes the table covers nothing.
    pub fn new(net: &ValveNetwork, fluid: &FluidProperties, nodes: &[f64]) -> Self {
        let n_parts = net.n_parts();
        let nodes = if nodes.len() < 2 { &[][..] } else { nodes };
        let mut buf = vec![PartReport::default(); n_parts];
        let mut values = Vec::with_capacity(nodes.len() * n_parts);
        for &dp in nodes {
            net.report(dp, fluid, &mut buf);
            values.extend(buf.iter().map(|r| [r.flow, r.pressure_drop, r.lift]));
        }
        let mut slopes = vec![[0.0; 3]; values.len()];
        let mut column = vec![0.0; nodes.len()];
        for p in (0..n_parts).filter(|_| !nodes.is_empty()) {
            for c in 0..3 {
                for (k, y) in column.iter_mut().enumerate() {
                    *y = values[k * n_parts + p][c];
                }
                for (k, d) in pchip_derivatives(nodes, &column).into_iter().enumerate() {
                    slopes[k * n_parts + p][c] = d;
                }
            }
        }
        Self {
            dp: nodes.to_vec(),
            n_parts,
            values,
            slopes,
        }
    }

    /// Fills `reports` (as [`ValveNetwork::report`] does) at the network drop
    /// `dp` and returns `true`, or returns `false` outside the tabulated range.
    #[inline]
    pub fn eval(&self, dp: f64, reports: &mut [PartReport]) -> bool {
        let n = self.dp.len();
        if n < 2 || !(dp >= self.dp[0] && dp <= self.dp[n - 1]) {
            return false;
        }
        let k = (self.dp.partition_point(|&x| x <= dp).max(1) - 1).min(n - 2);
        let h = self.dp[k + 1] - self.dp[k];
        let [h00, h10, h01, h11] = hermite_basis((dp - self.dp[k]) / h);
        let (a, b) = (k * self.n_parts, (k + 1) * self.n_parts);
        for (p, r) in reports.iter_mut().take(self.n_parts).enumerate() {
            let v = |c: usize| {
                h00 * self.values[a + p][c]
                    + h10 * h * self.slopes[a + p][c]
                    + h01 * self.values[b + p][c]
                    + h11 * h * self.slopes[b + p][c]
            };
            *r = PartReport {
                flow: v(0),
                pressure_drop: v(1),
                lift: v(2),
            };
        }
        true
    }
}
