//! A bucket index over the sorted nodes of a table: the interval that holds a
//! value in a few operations instead of a binary search over all nodes.
//!
//! Tables of damper characteristics span many decades (a valve's flow from
//! 1 Pa to 100 MPa, the oil's density from vacuum to 100 MPa), with nodes about
//! a constant ratio apart and clustered at kinks, so the buckets are uniform in
//! a logarithmic coordinate that costs nothing to compute: the bit pattern of
//! `|x|`, which grows monotonically with `|x|` and by `2^52` per binade. Below
//! half the smallest non-zero node magnitude all values share the key of 0;
//! negative values mirror positive ones. Each bucket holds the index of its
//! first node, and the interval is found by a binary search among the few
//! nodes of one bucket.
//!
//! [`NodeIndex::interval`] returns exactly what the binary search over all
//! nodes returns (`k` with `x_k <= x < x_{k+1}`, clamped to the first and the
//! last interval), so a table that adopts the index gives the same numbers bit
//! for bit.

/// The index; it refers to the nodes it was built from, which the caller keeps.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeIndex {
    /// Magnitudes below this share the key of 0.
    floor: f64,
    /// Key of the first node.
    key0: u64,
    /// Keys per bucket, as a power of two.
    shift: u32,
    /// `first[b]`: index of the first node in bucket `b` or later
    /// (`first.len()` = buckets + 1).
    first: Vec<u32>,
}

/// Buckets per node, at most.
const BUCKETS_PER_NODE: usize = 4;

impl NodeIndex {
    /// Builds the index of `nodes` (finite, strictly increasing; with fewer
    /// than two there is no interval to find and the index is empty).
    pub fn new(nodes: &[f64]) -> Self {
        let n = nodes.len();
        if n < 2 {
            return Self {
                floor: f64::MIN_POSITIVE,
                key0: 0,
                shift: 0,
                first: vec![0, n as u32],
            };
        }
        let smallest = nodes
            .iter()
            .map(|x| x.abs())
            .filter(|&a| a > 0.0)
            .fold(f64::INFINITY, f64::min);
        let floor = if smallest.is_finite() {
            (0.5 * smallest).max(f64::MIN_POSITIVE)
        } else {
            f64::MIN_POSITIVE
        };
        let mut index = Self {
            floor,
            key0: 0,
            shift: 0,
            first: Vec::new(),
        };
        let key0 = index.key(nodes[0]);
        let span = index.key(nodes[n - 1]) - key0;
        let max_buckets = (BUCKETS_PER_NODE * n).max(16) as u64;
        let mut shift = 0;
        while (span >> shift) >= max_buckets {
            shift += 1;
        }
        let buckets = (span >> shift) as usize + 1;
        let mut first = Vec::with_capacity(buckets + 1);
        let mut k = 0;
        for b in 0..=buckets as u64 {
            while k < n && (index.key(nodes[k]) - key0) >> shift < b {
                k += 1;
            }
            first.push(k as u32);
        }
        index.key0 = key0;
        index.shift = shift;
        index.first = first;
        index
    }

    /// Monotone key of `x` (non-decreasing in `x`; NaN has the key of 0).
    #[inline]
    fn key(&self, x: f64) -> u64 {
        const ZERO: u64 = 1 << 63;
        let a = x.abs();
        if a < self.floor || a.is_nan() {
            return ZERO;
        }
        let k = a.to_bits() - self.floor.to_bits() + 1;
        if x > 0.0 {
            ZERO + k
        } else {
            ZERO - k
        }
    }

    /// The interval `k` of `nodes` (those the index was built from) with
    /// `nodes[k] <= x < nodes[k + 1]`, 0 below the first node and for NaN,
    /// `n − 2` at and above the last: `(partition_point(|v| v <= x).max(1) − 1)
    /// .min(n − 2)`. `nodes` must have at least two entries.
    #[inline]
    pub fn interval(&self, nodes: &[f64], x: f64) -> usize {
        let n = nodes.len();
        if x.is_nan() {
            return 0;
        }
        let buckets = self.first.len() - 1;
        let b = ((self.key(x).saturating_sub(self.key0)) >> self.shift).min(buckets as u64 - 1)
            as usize;
        let (lo, hi) = (self.first[b] as usize, self.first[b + 1] as usize);
        let count = lo + nodes[lo..hi].partition_point(|&v| v <= x);
        (count.max(1) - 1).min(n - 2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reference(nodes: &[f64], x: f64) -> usize {
        (nodes.partition_point(|&v| v <= x).max(1) - 1).min(nodes.len() - 2)
    }

    fn check(nodes: &[f64]) {
        let index = NodeIndex::new(nodes);
        let mut probes: Vec<f64> = Vec::new();
        for w in nodes.windows(2) {
            probes.extend([
                w[0],
                0.5 * (w[0] + w[1]),
                w[1],
                w[0].next_up(),
                w[1].next_down(),
            ]);
        }
        probes.extend([
            nodes[0] - 1.0,
            nodes[nodes.len() - 1] * 2.0 + 1.0,
            0.0,
            -0.0,
            1e-300,
            -1e-300,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ]);
        for x in probes {
            assert_eq!(index.interval(nodes, x), reference(nodes, x), "x = {x:e}");
        }
        assert!(index.first.len() <= BUCKETS_PER_NODE * nodes.len().max(4) + 2);
    }

    #[test]
    fn matches_the_binary_search_on_symmetric_geometric_nodes() {
        // As a flow table: 0, ±2^k Pa up to 1e8 Pa, with a cluster at a kink.
        let mut nodes = vec![0.0, 1e8, -1e8];
        let mut p = 1.0;
        while p < 1e8 {
            nodes.extend([p, -p, 1.02 * p, -1.02 * p]);
            p *= 2.0;
        }
        for k in 0..40 {
            nodes.push(2.5e5 + 1e-3 * 0.7f64.powi(k));
        }
        nodes.sort_by(f64::total_cmp);
        nodes.dedup();
        check(&nodes);
    }

    #[test]
    fn matches_the_binary_search_on_positive_and_tiny_nodes() {
        // As the oil's table: positive pressures over six decades.
        let nodes: Vec<f64> = (0..=360)
            .map(|k| 1e2 * 10f64.powf(k as f64 / 60.0))
            .collect();
        check(&nodes);
        check(&[1e-12, 0.5, 3.0]);
        check(&[-5.0, -1e-9, 0.0, 2e-7]);
        check(&[0.0, 1.0]);
    }

    #[test]
    fn nan_is_the_first_interval() {
        let nodes = [1.0, 2.0, 4.0];
        assert_eq!(NodeIndex::new(&nodes).interval(&nodes, f64::NAN), 0);
    }
}
