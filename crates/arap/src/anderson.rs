//! Anderson acceleration of a fixed-point map `x ↦ G(x)` (Walker & Ni 2011; applied to
//! local-global solvers by Peng, Deng, Zhang, Geng, Qin & Liu 2018, "Anderson
//! Acceleration for Geometry Optimization and Physics Simulation").
//!
//! # The method
//! With `f_k = G(x_k) − x_k` the residual of iterate `k`, keep the last `m` differences
//! `Δf_j = f_{j+1} − f_j` and `Δg_j = G(x_{j+1}) − G(x_j)` as the columns of `ΔF` and `ΔG`.
//! The mixed point is
//!
//! ```text
//! γ = argmin_γ ‖f_k − ΔF γ‖²,        x_{k+1} = G(x_k) − ΔG γ,
//! ```
//!
//! which for a linear map is GMRES on `(I − G) x = 0`: the history spans the slow
//! directions that plain iteration removes one factor `ρ < 1` at a time. The small
//! least-squares problem is solved through its normal equations `(ΔFᵀΔF + λ I) γ = ΔFᵀ f_k`
//! with a Tikhonov term `λ = 1e-10 · max diag` (the columns become nearly dependent near
//! convergence) by a Cholesky factorization of the `m × m` Gram matrix, which is kept up
//! to date one row per step (one new column per step). A Gram matrix that is not
//! positive definite even so (a singular history) clears the history, and the step is
//! the plain `G(x_k)`: the caller's energy safeguard handles every other bad step.
//!
//! # Cost
//! One step reads the history once for the new Gram row and `ΔFᵀ f_k` (fused) and once
//! for the mix: about `2m + 4` passes over vectors of length `dim`, with `2m + 2` such
//! vectors stored. Sums run in one fixed order with four partial sums and no FMA, so the
//! result is the same on every target (native and wasm32 bitwise).

/// Tikhonov regularisation of the normal equations, relative to the largest diagonal.
const REGULARISATION: f64 = 1e-10;

/// Anderson mixing state for vectors of length `dim` with at most `m` history columns.
#[derive(Clone, Debug)]
pub(crate) struct Anderson {
    m: usize,
    dim: usize,
    /// `m` columns of `Δf`, column `j` at `j·dim..(j+1)·dim`.
    df: Vec<f64>,
    /// `m` columns of `Δg`, laid out as `df`.
    dg: Vec<f64>,
    /// `f` and `G(x)` of the previous step.
    prev_f: Vec<f64>,
    prev_g: Vec<f64>,
    has_prev: bool,
    /// Valid columns (≤ m); the ring's next slot to overwrite.
    cols: usize,
    next: usize,
    /// `ΔFᵀΔF`, row-major `m × m`, over the slots.
    gram: Vec<f64>,
}

impl Anderson {
    /// An empty history for vectors of length `dim`, at most `m ≥ 1` columns.
    pub(crate) fn new(m: usize, dim: usize) -> Self {
        let m = m.max(1);
        Self {
            m,
            dim,
            df: vec![0.0; m * dim],
            dg: vec![0.0; m * dim],
            prev_f: vec![0.0; dim],
            prev_g: vec![0.0; dim],
            has_prev: false,
            cols: 0,
            next: 0,
            gram: vec![0.0; m * m],
        }
    }

    /// Forgets the history: the next step is the plain `G(x)`.
    pub(crate) fn reset(&mut self) {
        self.has_prev = false;
        self.cols = 0;
        self.next = 0;
    }

    /// Columns in the history (0 right after a reset and after the first step).
    #[cfg(test)]
    pub(crate) fn columns(&self) -> usize {
        self.cols
    }

    /// One step: records `x` (the current iterate) and `g = G(x)` and writes the mixed
    /// point into `out` (all of length `dim`). Returns `false` when there is no history
    /// to mix with (the first step after a reset, or a singular history, which is
    /// cleared): then `out` is `g`.
    pub(crate) fn step(&mut self, x: &[f64], g: &[f64], out: &mut [f64]) -> bool {
        let dim = self.dim;
        debug_assert!(x.len() == dim && g.len() == dim && out.len() == dim);
        if !self.has_prev {
            for i in 0..dim {
                self.prev_f[i] = g[i] - x[i];
            }
            self.prev_g.copy_from_slice(g);
            self.has_prev = true;
            out.copy_from_slice(g);
            return false;
        }
        // The new columns, and prev_* ← this step's f and g.
        let slot = self.next;
        {
            let df = &mut self.df[slot * dim..(slot + 1) * dim];
            let dg = &mut self.dg[slot * dim..(slot + 1) * dim];
            for i in 0..dim {
                let f = g[i] - x[i];
                df[i] = f - self.prev_f[i];
                dg[i] = g[i] - self.prev_g[i];
                self.prev_f[i] = f;
            }
            self.prev_g.copy_from_slice(g);
        }
        self.next = (slot + 1) % self.m;
        self.cols = (self.cols + 1).min(self.m);
        let cols = self.cols;
        // Gram row of the new column and ΔFᵀ f (f is in prev_f now).
        let mut rhs = [0.0; MAX_HISTORY];
        let mut row = [0.0; MAX_HISTORY];
        {
            let new = &self.df[slot * dim..(slot + 1) * dim];
            for j in 0..cols {
                let col = &self.df[j * dim..(j + 1) * dim];
                row[j] = dot(new, col);
                rhs[j] = dot(col, &self.prev_f);
            }
        }
        for j in 0..cols {
            self.gram[slot * self.m + j] = row[j];
            self.gram[j * self.m + slot] = row[j];
        }
        let gamma = match self.solve_gram(&rhs[..cols]) {
            Some(gamma) => gamma,
            None => {
                // A singular history: clear it, keep this step's f and g, step plainly.
                self.cols = 0;
                self.next = 0;
                out.copy_from_slice(g);
                return false;
            }
        };
        out.copy_from_slice(g);
        for (j, &gj) in gamma.iter().enumerate().take(cols) {
            let col = &self.dg[j * dim..(j + 1) * dim];
            for i in 0..dim {
                out[i] -= gj * col[i];
            }
        }
        true
    }

    /// Solves `(ΔFᵀΔF + λ I) γ = rhs` over the valid columns by Cholesky; `None` when the
    /// matrix is not positive definite or the result is not finite.
    fn solve_gram(&self, rhs: &[f64]) -> Option<[f64; MAX_HISTORY]> {
        let n = rhs.len();
        let m = self.m;
        let max_diag = (0..n).map(|j| self.gram[j * m + j]).fold(0.0f64, f64::max);
        if !(max_diag > 0.0 && max_diag.is_finite()) {
            return None;
        }
        let lambda = REGULARISATION * max_diag;
        let mut l = [[0.0; MAX_HISTORY]; MAX_HISTORY];
        for i in 0..n {
            for j in 0..=i {
                let mut s = self.gram[i * m + j];
                if i == j {
                    s += lambda;
                }
                for k in 0..j {
                    s -= l[i][k] * l[j][k];
                }
                if i == j {
                    // Not positive (or NaN): not positive definite.
                    if s.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                        return None;
                    }
                    l[i][i] = s.sqrt();
                } else {
                    l[i][j] = s / l[j][j];
                }
            }
        }
        let mut y = [0.0; MAX_HISTORY];
        for i in 0..n {
            let mut s = rhs[i];
            for k in 0..i {
                s -= l[i][k] * y[k];
            }
            y[i] = s / l[i][i];
        }
        for i in (0..n).rev() {
            let mut s = y[i];
            for k in i + 1..n {
                s -= l[k][i] * y[k];
            }
            y[i] = s / l[i][i];
        }
        y[..n].iter().all(|v| v.is_finite()).then_some(y)
    }
}

/// The largest history the solver accepts.
pub(crate) const MAX_HISTORY: usize = 16;

/// `aᵀb` with four partial sums in a fixed order (no FMA): the same bits everywhere.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut s = [0.0; 4];
    let (ca, ra) = a.as_chunks::<4>();
    let (cb, rb) = b.as_chunks::<4>();
    for (x, y) in ca.iter().zip(cb) {
        for k in 0..4 {
            s[k] += x[k] * y[k];
        }
    }
    let mut tail = 0.0;
    for (x, y) in ra.iter().zip(rb) {
        tail += x * y;
    }
    (s[0] + s[1]) + (s[2] + s[3]) + tail
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::uniform;

    /// A linear contraction `G(x) = A x + c` with `A` symmetric, eigenvalues in [0.9ρ, ρ].
    fn linear_map(dim: usize, rho: f64, seed: u64) -> (Vec<Vec<f64>>, Vec<f64>) {
        let mut r = uniform(seed);
        // A = Q diag(λ) Qᵀ from a random orthogonal Q (Gram–Schmidt).
        let mut q: Vec<Vec<f64>> = Vec::new();
        while q.len() < dim {
            let mut v: Vec<f64> = (0..dim).map(|_| r()).collect();
            for u in &q {
                let d: f64 = v.iter().zip(u).map(|(a, b)| a * b).sum();
                v.iter_mut().zip(u).for_each(|(a, b)| *a -= d * b);
            }
            let n = v.iter().map(|a| a * a).sum::<f64>().sqrt();
            if n > 1e-6 {
                q.push(v.into_iter().map(|a| a / n).collect());
            }
        }
        let lam: Vec<f64> = (0..dim)
            .map(|k| rho * (0.9 + 0.1 * k as f64 / (dim - 1) as f64))
            .collect();
        let a: Vec<Vec<f64>> = (0..dim)
            .map(|i| {
                (0..dim)
                    .map(|j| (0..dim).map(|k| q[k][i] * lam[k] * q[k][j]).sum())
                    .collect()
            })
            .collect();
        let c = (0..dim).map(|_| r()).collect();
        (a, c)
    }

    fn apply(a: &[Vec<f64>], c: &[f64], x: &[f64]) -> Vec<f64> {
        a.iter()
            .zip(c)
            .map(|(row, ci)| row.iter().zip(x).map(|(p, q)| p * q).sum::<f64>() + ci)
            .collect()
    }

    fn residual(a: &[Vec<f64>], c: &[f64], x: &[f64]) -> f64 {
        let g = apply(a, c, x);
        g.iter()
            .zip(x)
            .map(|(p, q)| (p - q) * (p - q))
            .sum::<f64>()
            .sqrt()
    }

    #[test]
    fn accelerates_a_slow_linear_contraction() {
        // ρ = 0.99: plain iteration needs ~2 000 steps for 1e-8; Anderson with m = dim is
        // GMRES and converges in about dim steps.
        let dim = 12;
        let (a, c) = linear_map(dim, 0.99, 7);
        let x0 = vec![0.0; dim];
        let r0 = residual(&a, &c, &x0);
        let mut plain = x0.clone();
        for _ in 0..40 {
            plain = apply(&a, &c, &plain);
        }
        let mut aa = Anderson::new(dim, dim);
        let mut x = x0;
        let mut out = vec![0.0; dim];
        for _ in 0..40 {
            let g = apply(&a, &c, &x);
            aa.step(&x, &g, &mut out);
            x.clone_from(&out);
        }
        let plain_rel = residual(&a, &c, &plain) / r0;
        let aa_rel = residual(&a, &c, &x) / r0;
        assert!(plain_rel > 0.1, "plain iteration is slow here: {plain_rel}");
        assert!(aa_rel < 1e-8, "Anderson residual {aa_rel}");
    }

    #[test]
    fn mix_is_the_least_squares_combination() {
        // Against a dense solve of min ‖f − ΔF γ‖ by nalgebra's SVD.
        let dim = 9;
        let m = 3;
        let (a, c) = linear_map(dim, 0.9, 3);
        let mut aa = Anderson::new(m, dim);
        let mut xs = vec![vec![0.3; dim]];
        let mut out = vec![0.0; dim];
        for _ in 0..5 {
            let x = xs.last().unwrap().clone();
            let g = apply(&a, &c, &x);
            aa.step(&x, &g, &mut out);
            xs.push(out.clone());
        }
        // Recompute the last step by hand from the last m + 1 iterates.
        let k = xs.len() - 2;
        let gs: Vec<Vec<f64>> = xs.iter().map(|x| apply(&a, &c, x)).collect();
        let fs: Vec<Vec<f64>> = xs
            .iter()
            .zip(&gs)
            .map(|(x, g)| g.iter().zip(x).map(|(p, q)| p - q).collect())
            .collect();
        let cols = m;
        let dfm = nalgebra::DMatrix::from_fn(dim, cols, |i, j| {
            let s = k - cols + j;
            fs[s + 1][i] - fs[s][i]
        });
        let f = nalgebra::DVector::from_fn(dim, |i, _| fs[k][i]);
        let gamma = dfm
            .clone()
            .svd(true, true)
            .solve(&f, 1e-14)
            .expect("svd solve");
        let expected: Vec<f64> = (0..dim)
            .map(|i| {
                let mut v = gs[k][i];
                for j in 0..cols {
                    let s = k - cols + j;
                    v -= gamma[j] * (gs[s + 1][i] - gs[s][i]);
                }
                v
            })
            .collect();
        for i in 0..dim {
            assert!(
                (xs[k + 1][i] - expected[i]).abs() < 1e-9,
                "entry {i}: {} vs {}",
                xs[k + 1][i],
                expected[i]
            );
        }
    }

    #[test]
    fn singular_history_falls_back_to_the_plain_step() {
        // A constant map: every Δf column is −Δx, and after one step x = g, so Δf = 0.
        let dim = 4;
        let mut aa = Anderson::new(3, dim);
        let g = vec![1.0, 2.0, 3.0, 4.0];
        let mut out = vec![0.0; dim];
        assert!(!aa.step(&g, &g, &mut out));
        assert!(!aa.step(&g, &g, &mut out), "zero Gram matrix must not mix");
        assert_eq!(out, g);
        assert_eq!(aa.columns(), 0);
        let nan = vec![f64::NAN; dim];
        assert!(!aa.step(&nan, &g, &mut out));
        assert_eq!(out, g, "a non-finite history must not mix");
    }
}
