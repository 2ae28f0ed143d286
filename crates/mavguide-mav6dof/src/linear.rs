//! Single-input single-output linear systems in state-space form, as classical loop analysis
//! needs them: poles, closed-loop poles at a gain, frequency response (Bode), gain and phase
//! margins, root locus. Eigenvalues by nalgebra's real Schur decomposition, frequency responses
//! by its complex LU solve.
//!
//! A [`Siso`] is a **loop transfer function** L(s) = c·(sI − A)⁻¹·b + d in the negative-feedback
//! convention: the loop closed at gain k is u = −k·y, so its poles are the roots of
//! 1 + k·L(s) = 0, the eigenvalues of A − k·b·c/(1 + k·d). The phase crossovers are where the
//! phase of L is −180° (mod 360°), the gain crossovers where |L| = 1 (0 dB).
//!
//! ```
//! use mavguide_mav6dof::linear::Siso;
//! // L(s) = 1/(s(s+1)(s+2)): gain margin 6 (15.56 dB) at √2 rad/s.
//! let l = Siso::new(
//!     &[vec![0.0, 1.0, 0.0], vec![0.0, 0.0, 1.0], vec![0.0, -2.0, -3.0]],
//!     &[0.0, 0.0, 1.0],
//!     &[1.0, 0.0, 0.0],
//!     0.0,
//! )
//! .unwrap();
//! let m = l.margins(&mavguide_mav6dof::linear::log_grid(1e-2, 1e2, 50));
//! assert!((m.gain_margin_db.unwrap() - 20.0 * 6f64.log10()).abs() < 1e-6);
//! assert!((m.phase_crossover_rps.unwrap() - 2f64.sqrt()).abs() < 1e-6);
//! ```

use nalgebra::{Complex, DMatrix, DVector};
use serde::Serialize;

use crate::aircraft::Mav6DofError;

/// One pole (or any point of the complex plane), with its natural frequency and damping.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Pole {
    /// Real part, 1/s.
    pub re: f64,
    /// Imaginary part, rad/s.
    pub im: f64,
    /// Natural frequency |λ|, rad/s.
    pub wn_rps: f64,
    /// Damping ratio −re/|λ|; `None` (JSON null) for a pole at the origin.
    pub zeta: Option<f64>,
}

impl Pole {
    /// The pole at `re + i·im`.
    pub fn new(re: f64, im: f64) -> Self {
        let wn = re.hypot(im);
        Pole {
            re,
            im,
            wn_rps: wn,
            zeta: (wn > 0.0).then(|| -re / wn),
        }
    }
}

/// One point of a frequency response.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FrequencyPoint {
    /// Frequency ω, rad/s.
    pub omega_rps: f64,
    /// 20·log10|L(iω)|, dB.
    pub magnitude_db: f64,
    /// Phase of L(iω), degrees, unwrapped along the grid from the principal value (−180°, 180°]
    /// at its first frequency.
    pub phase_deg: f64,
}

/// A frequency at which the loop crosses a stability boundary, and the margin there.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Crossover {
    /// The crossover frequency, rad/s.
    pub omega_rps: f64,
    /// At a phase crossover the gain margin −20·log10|L|, dB; at a gain crossover the phase
    /// margin, 180° + phase of L wrapped into (−180°, 180°], degrees.
    pub margin: f64,
}

/// Gain and phase margins of a loop over a frequency range.
///
/// Where there are several crossovers, the summary fields give the one with the smallest
/// absolute margin (as Matlab's `margin` does); all are listed. `None` (JSON null) when there
/// is no crossover in the range: an infinite margin.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Margins {
    /// Gain margin, dB (positive: the gain may grow this much before the loop goes unstable).
    pub gain_margin_db: Option<f64>,
    /// The frequency where the phase is −180°, rad/s.
    pub phase_crossover_rps: Option<f64>,
    /// Phase margin, degrees.
    pub phase_margin_deg: Option<f64>,
    /// The frequency where |L| = 1, rad/s.
    pub gain_crossover_rps: Option<f64>,
    /// Every phase crossover in the range, increasing frequency, with its gain margin (dB).
    pub phase_crossovers: Vec<Crossover>,
    /// Every gain crossover in the range, increasing frequency, with its phase margin (deg).
    pub gain_crossovers: Vec<Crossover>,
}

/// The closed-loop poles as the loop gain is scaled, joined into branches.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct RootLocus {
    /// The gains k, increasing (the loop closed is u = −k·y).
    pub gains: Vec<f64>,
    /// One branch per pole: its position (re, im) at each gain. Successive gains' poles are
    /// joined to the nearest of the previous ones.
    pub branches: Vec<Vec<(f64, f64)>>,
}

/// `n` points per decade from `lo` to `hi` (both included), geometrically spaced.
pub fn log_grid(lo: f64, hi: f64, per_decade: usize) -> Vec<f64> {
    let (a, b) = (lo.log10(), hi.log10());
    let n = (((b - a) * per_decade as f64).round() as usize).max(1);
    (0..=n)
        .map(|i| 10f64.powf(a + (b - a) * i as f64 / n as f64))
        .collect()
}

/// A SISO loop transfer function in state-space form (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Siso {
    a: DMatrix<f64>,
    b: DVector<f64>,
    c: DVector<f64>,
    d: f64,
}

fn argument(name: &'static str, value: f64, requirement: &'static str) -> Mav6DofError {
    Mav6DofError::Argument {
        name,
        value,
        requirement,
    }
}

/// Sorted by real part, then imaginary part; imaginary parts below rounding set to zero.
fn sorted(mut v: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
    let scale = v.iter().map(|z| z.norm()).fold(0.0, f64::max);
    for z in v.iter_mut() {
        if z.im.abs() <= 1e-12 * (1.0 + z.re.abs()) {
            z.im = 0.0;
        }
        if z.re.abs() <= 1e-12 * scale {
            z.re = 0.0;
        }
    }
    v.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
    v
}

/// Eigenvalues of a real square matrix, sorted; empty if the Schur iteration does not converge
/// (non-finite entries).
pub(crate) fn eigenvalues(a: &DMatrix<f64>) -> Vec<Complex<f64>> {
    if a.nrows() == 0 || a.iter().any(|v| !v.is_finite()) {
        return Vec::new();
    }
    match nalgebra::Schur::try_new(a.clone(), f64::EPSILON, 10_000) {
        Some(s) => sorted(s.complex_eigenvalues().iter().copied().collect()),
        None => Vec::new(),
    }
}

/// Wraps an angle in degrees into (−180°, 180°].
fn wrap_deg(x: f64) -> f64 {
    let y = (x + 180.0).rem_euclid(360.0) - 180.0;
    if y <= -180.0 {
        y + 360.0
    } else {
        y
    }
}

/// The response `f` at each of `omegas`, phase unwrapped along them.
fn bode_of(omegas: &[f64], f: impl Fn(f64) -> Option<Complex<f64>>) -> Vec<FrequencyPoint> {
    let mut out: Vec<FrequencyPoint> = Vec::with_capacity(omegas.len());
    for &w in omegas {
        let Some(l) = f(w) else { continue };
        let raw = l.im.atan2(l.re).to_degrees();
        let phase = match out.last() {
            None => wrap_deg(raw),
            Some(prev) => prev.phase_deg + wrap_deg(raw - prev.phase_deg),
        };
        out.push(FrequencyPoint {
            omega_rps: w,
            magnitude_db: 20.0 * l.norm().log10(),
            phase_deg: phase,
        });
    }
    out
}

impl Siso {
    /// L(s) = c·(sI − A)⁻¹·b + d, `a` given by rows. Refused unless the sizes agree and every
    /// number is finite.
    pub fn new(a: &[Vec<f64>], b: &[f64], c: &[f64], d: f64) -> Result<Self, Mav6DofError> {
        let n = a.len();
        if n == 0 || a.iter().any(|r| r.len() != n) || b.len() != n || c.len() != n {
            return Err(argument(
                "a, b, c",
                n as f64,
                "an n×n matrix and two vectors of n, n ≥ 1",
            ));
        }
        let flat = a.iter().flatten().chain(b).chain(c).chain([&d]);
        if let Some(bad) = flat.into_iter().find(|v| !v.is_finite()) {
            return Err(argument("a, b, c, d", *bad, "finite"));
        }
        Ok(Self::from_parts(
            DMatrix::from_fn(n, n, |i, j| a[i][j]),
            DVector::from_column_slice(b),
            DVector::from_column_slice(c),
            d,
        ))
    }

    pub(crate) fn from_parts(a: DMatrix<f64>, b: DVector<f64>, c: DVector<f64>, d: f64) -> Self {
        Siso { a, b, c, d }
    }

    /// The number of states.
    pub fn order(&self) -> usize {
        self.a.nrows()
    }

    /// L(iω); `None` where iω is a pole (the response is infinite).
    pub fn response(&self, omega_rps: f64) -> Option<Complex<f64>> {
        let n = self.order();
        let m = DMatrix::from_fn(n, n, |i, j| {
            let diag = if i == j {
                Complex::new(0.0, omega_rps)
            } else {
                Complex::new(0.0, 0.0)
            };
            diag - Complex::new(self.a[(i, j)], 0.0)
        });
        let b = self.b.map(|v| Complex::new(v, 0.0));
        let x = m.lu().solve(&b)?;
        let y = self
            .c
            .iter()
            .zip(x.iter())
            .fold(Complex::new(self.d, 0.0), |acc, (c, x)| acc + x * *c);
        (y.re.is_finite() && y.im.is_finite()).then_some(y)
    }

    /// The frequency response at each of `omegas` (increasing, rad/s), phase unwrapped along
    /// them. Frequencies at poles are left out.
    pub fn bode(&self, omegas: &[f64]) -> Vec<FrequencyPoint> {
        bode_of(omegas, |w| self.response(w))
    }

    /// The frequency response of the loop closed at gain `k`, k·L/(1 + k·L): for a loop whose
    /// controller acts on the error (command − output), the output's response to its command.
    pub fn closed_loop_bode(&self, omegas: &[f64], k: f64) -> Vec<FrequencyPoint> {
        bode_of(omegas, |w| {
            let l = self.response(w)? * k;
            let t = l / (l + 1.0);
            (t.re.is_finite() && t.im.is_finite()).then_some(t)
        })
    }
    /// (|L| in dB, phase in degrees on the branch nearest `near_deg`) at `w`.
    fn at(&self, w: f64, near_deg: f64) -> Option<(f64, f64)> {
        let l = self.response(w)?;
        let raw = l.im.atan2(l.re).to_degrees();
        Some((20.0 * l.norm().log10(), near_deg + wrap_deg(raw - near_deg)))
    }

    /// Bisection in log ω on [w0, w1] for the zero of `f` (which changes sign there).
    fn refine(&self, w0: f64, w1: f64, f: impl Fn(f64) -> Option<f64>) -> f64 {
        let (mut lo, mut hi) = (w0.ln(), w1.ln());
        let Some(mut f_lo) = f(w0) else {
            return w0;
        };
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            let Some(fm) = f(mid.exp()) else { break };
            if (fm < 0.0) == (f_lo < 0.0) {
                lo = mid;
                f_lo = fm;
            } else {
                hi = mid;
            }
        }
        (0.5 * (lo + hi)).exp()
    }

    /// Gain and phase margins over the frequencies `omegas` (increasing, rad/s): crossovers are
    /// found between successive grid points and refined by bisection.
    pub fn margins(&self, omegas: &[f64]) -> Margins {
        let pts = self.bode(omegas);
        let mut phase_x = Vec::new();
        let mut gain_x = Vec::new();
        for pair in pts.windows(2) {
            let (p0, p1) = (pair[0], pair[1]);
            // Gain crossover: |L| through 0 dB.
            if (p0.magnitude_db < 0.0) != (p1.magnitude_db < 0.0) {
                let w = self.refine(p0.omega_rps, p1.omega_rps, |w| {
                    self.at(w, p0.phase_deg).map(|(m, _)| m)
                });
                if let Some((_, ph)) = self.at(w, 0.5 * (p0.phase_deg + p1.phase_deg)) {
                    gain_x.push(Crossover {
                        omega_rps: w,
                        margin: wrap_deg(180.0 + ph),
                    });
                }
            }
            // Phase crossover: the phase through −180° + 360°·j.
            let j0 = ((p0.phase_deg + 180.0) / 360.0).floor();
            let j1 = ((p1.phase_deg + 180.0) / 360.0).floor();
            if j0 != j1 {
                let level = -180.0 + 360.0 * j0.max(j1);
                let mid = 0.5 * (p0.phase_deg + p1.phase_deg);
                let w = self.refine(p0.omega_rps, p1.omega_rps, |w| {
                    self.at(w, mid).map(|(_, ph)| ph - level)
                });
                if let Some((m, _)) = self.at(w, mid) {
                    phase_x.push(Crossover {
                        omega_rps: w,
                        margin: -m,
                    });
                }
            }
        }
        let smallest = |v: &[Crossover]| {
            v.iter()
                .copied()
                .min_by(|a, b| a.margin.abs().total_cmp(&b.margin.abs()))
        };
        let gm = smallest(&phase_x);
        let pm = smallest(&gain_x);
        Margins {
            gain_margin_db: gm.map(|c| c.margin),
            phase_crossover_rps: gm.map(|c| c.omega_rps),
            phase_margin_deg: pm.map(|c| c.margin),
            gain_crossover_rps: pm.map(|c| c.omega_rps),
            phase_crossovers: phase_x,
            gain_crossovers: gain_x,
        }
    }

    /// The open-loop poles: the eigenvalues of A, sorted by real then imaginary part.
    pub fn poles(&self) -> Vec<Pole> {
        eigenvalues(&self.a)
            .into_iter()
            .map(|z| Pole::new(z.re, z.im))
            .collect()
    }

    /// The state matrix of the loop closed at gain `k`: A − k·b·c/(1 + k·d).
    fn closed_matrix(&self, k: f64) -> DMatrix<f64> {
        let g = k / (1.0 + k * self.d);
        &self.a - (&self.b * self.c.transpose()) * g
    }

    /// The poles of the loop closed at gain `k` (u = −k·y), sorted.
    pub fn closed_loop_poles(&self, k: f64) -> Vec<Pole> {
        eigenvalues(&self.closed_matrix(k))
            .into_iter()
            .map(|z| Pole::new(z.re, z.im))
            .collect()
    }

    /// The closed-loop poles at each of `gains` (increasing), joined into branches: each pole
    /// at a gain continues the branch whose pole at the previous gain is nearest (pairs taken
    /// in order of distance).
    pub fn root_locus(&self, gains: &[f64]) -> RootLocus {
        let mut branches: Vec<Vec<(f64, f64)>> = Vec::new();
        let mut kept = Vec::with_capacity(gains.len());
        for &k in gains {
            let poles = eigenvalues(&self.closed_matrix(k));
            if poles.len() != self.order() {
                continue;
            }
            kept.push(k);
            if branches.is_empty() {
                branches = poles.iter().map(|z| vec![(z.re, z.im)]).collect();
                continue;
            }
            let mut pairs: Vec<(f64, usize, usize)> = Vec::with_capacity(poles.len().pow(2));
            for (bi, b) in branches.iter().enumerate() {
                let (x, y) = *b.last().expect("a branch has a point");
                for (pi, z) in poles.iter().enumerate() {
                    pairs.push(((z.re - x).hypot(z.im - y), bi, pi));
                }
            }
            pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
            let mut branch_done = vec![false; branches.len()];
            let mut pole_done = vec![false; poles.len()];
            for (_, bi, pi) in pairs {
                if !branch_done[bi] && !pole_done[pi] {
                    branch_done[bi] = true;
                    pole_done[pi] = true;
                    branches[bi].push((poles[pi].re, poles[pi].im));
                }
            }
        }
        RootLocus {
            gains: kept,
            branches,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_is_into_the_half_open_interval() {
        for (x, want) in [
            (180.0, 180.0),
            (-180.0, 180.0),
            (540.0, 180.0),
            (-190.0, 170.0),
            (10.0, 10.0),
        ] {
            assert!((wrap_deg(x) - want).abs() < 1e-12, "{x}: {}", wrap_deg(x));
        }
    }
}
