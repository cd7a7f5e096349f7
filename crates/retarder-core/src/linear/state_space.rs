//! A named linear state-space model `δẋ = A·δx + B·δu + E·δd`, `δy = C·δx + D·δu`.

use nalgebra::DMatrix;
use serde::Serialize;

/// A dense matrix as rows.
pub type Matrix = Vec<Vec<f64>>;

/// A signal of the model: name and unit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Named {
    /// Name, e.g. `propshaft_speed`.
    pub name: String,
    /// Unit, e.g. `rad/s`.
    pub unit: String,
}

impl Named {
    /// A named signal.
    pub fn new(name: &str, unit: &str) -> Self {
        Self { name: name.into(), unit: unit.into() }
    }
}

/// One eigenvalue with its time constant and damping.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Mode {
    /// Real part [1/s].
    pub re: f64,
    /// Imaginary part [rad/s].
    pub im: f64,
    /// Time constant −1/re [s] (None for re ≥ 0).
    pub time_constant_s: Option<f64>,
    /// Damping ratio −re/|λ| (1 for real negative eigenvalues).
    pub damping: f64,
    /// Natural frequency |λ| [rad/s].
    pub natural_frequency_rad_s: f64,
}

/// A linear model with its operating point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StateSpace {
    /// States.
    pub states: Vec<Named>,
    /// Inputs.
    pub inputs: Vec<Named>,
    /// Disturbances.
    pub disturbances: Vec<Named>,
    /// Outputs.
    pub outputs: Vec<Named>,
    /// A (states × states), row-major.
    pub a: Vec<Vec<f64>>,
    /// B (states × inputs).
    pub b: Vec<Vec<f64>>,
    /// E (states × disturbances).
    pub e: Vec<Vec<f64>>,
    /// C (outputs × states).
    pub c: Vec<Vec<f64>>,
    /// D (outputs × inputs).
    pub d: Vec<Vec<f64>>,
    /// The operating point: state, input and disturbance values.
    pub operating_point: Vec<(String, f64)>,
}

fn mat(rows: &[Vec<f64>]) -> DMatrix<f64> {
    let (n, m) = (rows.len(), rows.first().map_or(0, |r| r.len()));
    DMatrix::from_fn(n, m, |i, j| rows[i][j])
}

impl StateSpace {
    /// Eigenvalues of A with time constants and damping.
    pub fn modes(&self) -> Vec<Mode> {
        let a = mat(&self.a);
        if a.nrows() == 0 {
            return vec![];
        }
        let mut ev: Vec<Mode> = a
            .complex_eigenvalues()
            .iter()
            .map(|z| {
                let w = z.norm();
                Mode {
                    re: z.re,
                    im: z.im,
                    time_constant_s: (z.re < 0.0).then(|| -1.0 / z.re),
                    damping: if w > 1e-12 { -z.re / w } else { 1.0 },
                    natural_frequency_rad_s: w,
                }
            })
            .collect();
        ev.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
        ev
    }

    /// DC gains `−C·A⁻¹·B + D` (outputs × inputs) and `−C·A⁻¹·E` (outputs × disturbances);
    /// None when A is singular.
    pub fn dc_gains(&self) -> Option<(Matrix, Matrix)> {
        let a = mat(&self.a);
        let inv = a.try_inverse()?;
        let c = mat(&self.c);
        let gu = -(&c * &inv * mat(&self.b)) + mat(&self.d);
        let gd = -(&c * &inv * mat(&self.e));
        let rows = |m: DMatrix<f64>| (0..m.nrows()).map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect()).collect();
        Some((rows(gu), rows(gd)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn oscillator_modes_and_gain() {
        // ẍ + 2ζω x' + ω² x = ω² u with ω = 2, ζ = 0.25: λ = −0.5 ± j·1.936, DC gain 1.
        let ss = StateSpace {
            states: vec![Named::new("x", "m"), Named::new("v", "m/s")],
            inputs: vec![Named::new("u", "m")],
            disturbances: vec![],
            outputs: vec![Named::new("x", "m")],
            a: vec![vec![0.0, 1.0], vec![-4.0, -1.0]],
            b: vec![vec![0.0], vec![4.0]],
            e: vec![vec![], vec![]],
            c: vec![vec![1.0, 0.0]],
            d: vec![vec![0.0]],
            operating_point: vec![],
        };
        let m = ss.modes();
        assert!((m[0].re + 0.5).abs() < 1e-12 && (m[0].damping - 0.25).abs() < 1e-12);
        assert!((m[0].natural_frequency_rad_s - 2.0).abs() < 1e-12);
        let (gu, _) = ss.dc_gains().unwrap();
        assert!((gu[0][0] - 1.0).abs() < 1e-12);
    }
}
