//! One-dimensional tables `y(x)` with linear or monotone-cubic interpolation.
//!
//! Monotone cubic interpolation is the piecewise cubic Hermite interpolant with
//! the Fritsch-Carlson derivative choice in the form of Fritsch & Butland (1984),
//! the same as SciPy's `PchipInterpolator`: the interior derivative at a point is
//! the weighted harmonic mean of the neighbouring secant slopes
//! `(w1 + w2) / (w1/d_{k-1} + w2/d_k)` with `w1 = 2h_k + h_{k-1}`,
//! `w2 = h_k + 2h_{k-1}`, zero where the secants change sign or one is zero, and
//! the end derivatives from the one-sided three-point formula, limited so that
//! monotonic data give a monotonic interpolant. It passes through every point.
//!
//! Outside the table, [`Extrapolation::Linear`] continues the straight line
//! through the two end points of that side and [`Extrapolation::Constant`] holds
//! the end value.

use crate::param::ParamError;

/// How a table interpolates between its points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interpolation {
    /// Straight lines between points.
    Linear,
    /// Monotone piecewise cubic Hermite (PCHIP).
    MonotoneCubic,
}

/// How a table continues beyond its first and last points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Extrapolation {
    /// The line through the two end points of that side.
    Linear,
    /// The end value.
    Constant,
}

/// A validated 1D table.
#[derive(Debug, Clone, PartialEq)]
pub struct Table1D {
    x: Vec<f64>,
    y: Vec<f64>,
    /// Derivatives at the points (used by the cubic interpolant).
    d: Vec<f64>,
    interpolation: Interpolation,
    extrapolation: Extrapolation,
}

impl Table1D {
    /// Builds a table. `x` must be finite and strictly increasing with at least two
    /// points, `y` finite and of the same length. `path` and the units name the
    /// table in errors.
    pub fn new(
        path: &str,
        x: Vec<f64>,
        y: Vec<f64>,
        x_unit: &str,
        y_unit: &str,
        interpolation: Interpolation,
        extrapolation: Extrapolation,
    ) -> Result<Self, ParamError> {
        if x.len() != y.len() {
            return Err(ParamError::other(
                path,
                format!("{} x values and {} y values", x.len(), y.len()),
                "",
                "must have as many values in each column",
            ));
        }
        if x.len() < 2 {
            return Err(ParamError::other(
                path,
                format!("{} point(s)", x.len()),
                "",
                "must have at least 2 points",
            ));
        }
        for (i, &v) in x.iter().enumerate() {
            if !v.is_finite() {
                return Err(ParamError::new(
                    format!("{path}.x[{i}]"),
                    v,
                    x_unit,
                    "must be a finite number",
                ));
            }
        }
        for (i, &v) in y.iter().enumerate() {
            if !v.is_finite() {
                return Err(ParamError::new(
                    format!("{path}.y[{i}]"),
                    v,
                    y_unit,
                    "must be a finite number",
                ));
            }
        }
        for i in 1..x.len() {
            if x[i] <= x[i - 1] {
                return Err(ParamError::new(
                    format!("{path}.x[{i}]"),
                    x[i],
                    x_unit,
                    &format!("must be greater than the previous value {}", x[i - 1]),
                ));
            }
        }
        let d = match interpolation {
            Interpolation::Linear => vec![0.0; x.len()],
            Interpolation::MonotoneCubic => pchip_derivatives(&x, &y),
        };
        Ok(Self {
            x,
            y,
            d,
            interpolation,
            extrapolation,
        })
    }

    /// The table's abscissae.
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// The table's ordinates.
    pub fn y(&self) -> &[f64] {
        &self.y
    }

    /// Evaluates the table at `xq`.
    #[inline]
    pub fn eval(&self, xq: f64) -> f64 {
        let n = self.x.len();
        if xq <= self.x[0] {
            return match self.extrapolation {
                Extrapolation::Constant => self.y[0],
                Extrapolation::Linear => {
                    let s = (self.y[1] - self.y[0]) / (self.x[1] - self.x[0]);
                    self.y[0] + s * (xq - self.x[0])
                }
            };
        }
        if xq >= self.x[n - 1] {
            return match self.extrapolation {
                Extrapolation::Constant => self.y[n - 1],
                Extrapolation::Linear => {
                    let s = (self.y[n - 1] - self.y[n - 2]) / (self.x[n - 1] - self.x[n - 2]);
                    self.y[n - 1] + s * (xq - self.x[n - 1])
                }
            };
        }
        // Interval k with x[k] <= xq < x[k+1].
        let k = self.x.partition_point(|&v| v <= xq) - 1;
        let (x0, x1, y0, y1) = (self.x[k], self.x[k + 1], self.y[k], self.y[k + 1]);
        let h = x1 - x0;
        let s = (xq - x0) / h;
        match self.interpolation {
            Interpolation::Linear => y0 + s * (y1 - y0),
            Interpolation::MonotoneCubic => {
                let [h00, h10, h01, h11] = hermite_basis(s);
                h00 * y0 + h10 * h * self.d[k] + h01 * y1 + h11 * h * self.d[k + 1]
            }
        }
    }
}

/// The cubic Hermite basis `[h00, h10, h01, h11]` at `s ∈ [0, 1]`: on an
/// interval of width `h`, `y = h00 y0 + h10 h y0' + h01 y1 + h11 h y1'`.
#[inline]
pub(crate) fn hermite_basis(s: f64) -> [f64; 4] {
    let s2 = s * s;
    let s3 = s2 * s;
    [
        2.0 * s3 - 3.0 * s2 + 1.0,
        s3 - 2.0 * s2 + s,
        -2.0 * s3 + 3.0 * s2,
        s3 - s2,
    ]
}

/// PCHIP derivatives (Fritsch & Butland 1984, as in SciPy's `PchipInterpolator`).
pub(crate) fn pchip_derivatives(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    let h: Vec<f64> = (0..n - 1).map(|k| x[k + 1] - x[k]).collect();
    let delta: Vec<f64> = (0..n - 1).map(|k| (y[k + 1] - y[k]) / h[k]).collect();
    let mut d = vec![0.0; n];
    if n == 2 {
        d[0] = delta[0];
        d[1] = delta[0];
        return d;
    }
    for k in 1..n - 1 {
        let (dl, dr) = (delta[k - 1], delta[k]);
        if dl == 0.0 || dr == 0.0 || dl.signum() != dr.signum() {
            d[k] = 0.0;
        } else {
            let w1 = 2.0 * h[k] + h[k - 1];
            let w2 = h[k] + 2.0 * h[k - 1];
            d[k] = (w1 + w2) / (w1 / dl + w2 / dr);
        }
    }
    d[0] = pchip_end(h[0], h[1], delta[0], delta[1]);
    d[n - 1] = pchip_end(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
    d
}

/// One-sided three-point end derivative, shape-preserving.
fn pchip_end(h0: f64, h1: f64, m0: f64, m1: f64) -> f64 {
    let d = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1);
    if d.signum() != m0.signum() || m0 == 0.0 {
        0.0
    } else if m0.signum() != m1.signum() && d.abs() > 3.0 * m0.abs() {
        3.0 * m0
    } else {
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(interp: Interpolation, extrap: Extrapolation) -> Table1D {
        Table1D::new(
            "t",
            vec![-1.0, 0.0, 0.5, 2.0],
            vec![-3.0, 0.0, 2.0, 2.5],
            "m/s",
            "N",
            interp,
            extrap,
        )
        .unwrap()
    }

    #[test]
    fn passes_through_points() {
        for interp in [Interpolation::Linear, Interpolation::MonotoneCubic] {
            let t = table(interp, Extrapolation::Linear);
            for (x, y) in t.x().iter().zip(t.y()) {
                assert_eq!(t.eval(*x), *y);
            }
        }
    }

    #[test]
    fn monotone_between_points() {
        let t = table(Interpolation::MonotoneCubic, Extrapolation::Linear);
        let mut prev = f64::NEG_INFINITY;
        for i in 0..=3000 {
            let x = -1.0 + 3.0 * i as f64 / 3000.0;
            let y = t.eval(x);
            assert!(y >= prev, "not monotone at {x}");
            prev = y;
        }
    }

    #[test]
    fn extrapolation_rules() {
        let t = table(Interpolation::Linear, Extrapolation::Linear);
        assert!((t.eval(3.0) - (2.5 + 0.5 / 1.5)).abs() < 1e-12);
        assert!((t.eval(-2.0) - (-6.0)).abs() < 1e-12);
        let c = table(Interpolation::Linear, Extrapolation::Constant);
        assert_eq!(c.eval(10.0), 2.5);
        assert_eq!(c.eval(-10.0), -3.0);
    }

    #[test]
    fn rejects_bad_tables() {
        let e = Table1D::new(
            "f",
            vec![0.0, 0.0],
            vec![0.0, 1.0],
            "m/s",
            "N",
            Interpolation::Linear,
            Extrapolation::Linear,
        )
        .unwrap_err();
        assert_eq!(e.path, "f.x[1]");
        let e = Table1D::new(
            "f",
            vec![0.0],
            vec![0.0],
            "m/s",
            "N",
            Interpolation::Linear,
            Extrapolation::Linear,
        )
        .unwrap_err();
        assert!(e.rule.contains("at least 2"));
        let e = Table1D::new(
            "f",
            vec![0.0, f64::NAN],
            vec![0.0, 1.0],
            "m/s",
            "N",
            Interpolation::Linear,
            Extrapolation::Linear,
        )
        .unwrap_err();
        assert!(e.rule.contains("finite"));
    }
}
