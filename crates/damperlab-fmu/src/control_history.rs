//! The valve command's recent past, for models with a control dead time `T0`
//! (they see `u(t - T0)`).
//!
//! Each communication step contributes one linear segment
//! `u(t) = u_k + u'_k (t - t_k)` for `t_k <= t < t_{k+1}`. Segments live in a ring
//! buffer allocated once; a segment is dropped as soon as the next one starts at or
//! before `t_now - T0`, so the buffer holds `T0 / H + 2` segments for a
//! communication step `H`. Before the first segment the first value holds, as in the
//! core engine.

/// One linear piece of the command.
#[derive(Debug, Clone, Copy, Default)]
struct Segment {
    t: f64,
    u: f64,
    du: f64,
}

/// Ring buffer of command segments.
pub struct ControlHistory {
    buf: Vec<Segment>,
    head: usize,
    len: usize,
    /// Whether a still-needed segment had to be overwritten (steps much shorter
    /// than the buffer was sized for).
    pub overflowed: bool,
}

impl ControlHistory {
    /// A history holding at most `capacity` segments (at least 2).
    pub fn new(capacity: usize) -> Self {
        Self {
            buf: vec![Segment::default(); capacity.max(2)],
            head: 0,
            len: 0,
            overflowed: false,
        }
    }

    /// Forgets everything.
    pub fn clear(&mut self) {
        self.head = 0;
        self.len = 0;
        self.overflowed = false;
    }

    fn get(&self, i: usize) -> Segment {
        self.buf[(self.head + i) % self.buf.len()]
    }

    /// Appends the segment starting at `t` (non-decreasing), dropping segments
    /// that end before `oldest_needed`.
    pub fn push(&mut self, t: f64, u: f64, du: f64, oldest_needed: f64) {
        while self.len >= 2 && self.get(1).t <= oldest_needed {
            self.head = (self.head + 1) % self.buf.len();
            self.len -= 1;
        }
        if self.len > 0 && self.get(self.len - 1).t >= t {
            // A repeated step start replaces the last segment.
            self.len -= 1;
        }
        if self.len == self.buf.len() {
            self.head = (self.head + 1) % self.buf.len();
            self.len -= 1;
            self.overflowed = true;
        }
        let cap = self.buf.len();
        self.buf[(self.head + self.len) % cap] = Segment { t, u, du };
        self.len += 1;
    }

    /// The command at time `tq`, or `current` when nothing was recorded yet.
    pub fn at(&self, tq: f64, current: f64) -> f64 {
        if self.len == 0 {
            return current;
        }
        let first = self.get(0);
        if tq <= first.t {
            return first.u;
        }
        // A query within a millionth of a segment before the next segment's start
        // belongs to that segment: the solver's stage times `t_k + c h - T0` round
        // to either side of a start when `T0` is a whole number of steps, and a
        // held command would otherwise be read from the step before.
        let mut s = first;
        for i in 1..self.len {
            let next = self.get(i);
            if next.t > tq + 1e-6 * (next.t - s.t) {
                break;
            }
            s = next;
        }
        s.u + s.du * (tq - s.t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delayed_ramp_is_exact_and_bounded() {
        let mut h = ControlHistory::new(8);
        let delay = 0.0045;
        for k in 0..1000 {
            let t = k as f64 * 1e-3;
            h.push(t, 2.0 * t, 2.0, t - delay);
            let tq = t + 0.5e-3 - delay;
            let expect = if tq <= 0.0 { 0.0 } else { 2.0 * tq };
            assert!((h.at(tq, 0.0) - expect).abs() < 1e-12);
        }
        assert!(!h.overflowed);
    }

    #[test]
    fn a_query_rounded_below_a_segment_start_reads_that_segment() {
        // Held commands (no derivative) over 1 ms steps, dead time 3 steps.
        let mut h = ControlHistory::new(16);
        let delay = 3e-3;
        let mut t = 0.0_f64;
        for k in 0..10 {
            h.push(t, k as f64, 0.0, t - delay);
            t += 1e-3;
        }
        // t accumulated in steps: t - delay lands just beside the start of step 6.
        let tq = (t - 1e-3) - delay;
        assert_eq!(h.at(tq, 0.0), 6.0);
        assert_eq!(h.at(tq - 1e-12, 0.0), 6.0);
        // The next start: the same, and well before it the segment before.
        assert_eq!(h.at(tq + 1e-3 - 1e-12, 0.0), 7.0);
        assert_eq!(h.at(tq + 1e-3 - 1e-5, 0.0), 6.0);
    }
}
