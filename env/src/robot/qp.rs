//! The box-constrained QP of one IK step, `min ½ xᵀHx + cᵀx` subject to `lower ≤ x ≤ upper`,
//! solved by clarabel and polished on the active set it finds.
//!
//! Three things around the solver call, each for a reason:
//!
//! - **Scaling.** Clarabel stops on an absolute duality gap when the objective is below 1
//!   (`gap_rel` divides by `max(1, |cost|)`). Near the target an IK step is micro-radians and its
//!   objective ~1e-12, so any point passes a 1e-8 gap: measured, an unscaled step with the default
//!   tolerances came out 24 times too large. So the problem is solved in units of the
//!   unconstrained minimiser, `x = σ y` with `σ = ‖H⁻¹c‖∞`, and the objective divided by the
//!   unconstrained `yᵀHy`: every QP clarabel sees has a solution of size ~1 and a cost ~1.
//! - **Polish.** An interior point stops inside the box, near but not on an active bound. The
//!   bounds clarabel's duals mark active (dual above slack) are fixed exactly and the free
//!   variables solved from the reduced linear system; the result is kept if it satisfies the KKT
//!   conditions (free variables inside their bounds, every multiplier pushing outwards), which
//!   prove it optimal, as OSQP's polish does. That also rescues a solve that stopped short
//!   (`InsufficientProgress`, `MaxIterations`) when its last iterate has the right active set.
//!   Otherwise clarabel's point, clamped into the box, is the answer, or its status the error.
//! - **Clamping.** Whatever the path, the returned `x` lies in `[lower, upper]` exactly.
//!
//! Solver settings ([`settings`]): `verbose` off (clarabel prints by default); gap and feasibility
//! tolerances 1e-8 (clarabel's defaults, on the scaled problem); at most 50 interior-point
//! iterations (10-20 are needed); equilibration, presolve and the direct solver (qdldl) at their
//! defaults. A new solver object per step: every step changes `P`, and reusing one would save only
//! 20-30 % (reference §3.3).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
};
use nalgebra as na;

use super::ur5::{JointVector, N_JOINTS};

/// A 6 × 6 symmetric positive definite Hessian.
pub(super) type Hessian = na::Matrix6<f64>;

/// Which bound of a variable the solution rests on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Active {
    /// Strictly inside the box.
    Free,
    /// At its lower bound.
    Lower,
    /// At its upper bound.
    Upper,
}

/// The QP's solution.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct BoxQpSolution {
    /// The minimiser, inside the box.
    pub x: JointVector,
    /// Which bound each variable rests on.
    pub active: [Active; N_JOINTS],
    /// The multiplier of each active bound (`|∂f/∂x_i|` at the solution; 0 when free).
    pub multiplier: JointVector,
    /// Clarabel's interior-point iterations.
    pub iterations: u32,
    /// Whether the polished active-set solution was accepted.
    pub polished: bool,
}

/// The maximum interior-point iterations; clarabel needs about 10 on this problem.
const MAX_ITERATIONS: u32 = 50;

/// Gap and feasibility tolerance of the scaled problem: clarabel's default. The polish makes the
/// answer exact once the active set is right, and asking the interior point for more ends in
/// `InsufficientProgress` on ill-conditioned steps (a folded elbow).
const TOLERANCE: f64 = 1e-8;

/// The settings of every IK solve (see the module docs).
fn settings() -> DefaultSettings<f64> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(MAX_ITERATIONS)
        .tol_gap_abs(TOLERANCE)
        .tol_gap_rel(TOLERANCE)
        .tol_feas(TOLERANCE)
        .build()
        .expect("constant settings are valid")
}

/// Solves `min ½ xᵀHx + cᵀx` s.t. `lower ≤ x ≤ upper`; `H` must be positive definite, every input
/// finite and `lower ≤ upper`. The error is clarabel's status when it finds no solution.
pub(super) fn solve_box_qp(
    h: &Hessian,
    c: &JointVector,
    lower: &JointVector,
    upper: &JointVector,
) -> Result<BoxQpSolution, SolverStatus> {
    let chol = na::Cholesky::new(*h).ok_or(SolverStatus::NumericalError)?;
    let unconstrained = -chol.solve(c);
    let mut sigma = unconstrained.amax();
    if !(sigma.is_finite() && sigma > 0.0) {
        sigma = 1.0;
    }
    let y = unconstrained / sigma;
    let mut kappa = (y.transpose() * h * y)[0];
    if !(kappa.is_finite() && kappa > 0.0) {
        kappa = 1.0;
    }

    // P: the upper triangle of H / κ in CSC, column by column.
    let mut colptr = Vec::with_capacity(N_JOINTS + 1);
    let mut rowval = Vec::with_capacity(21);
    let mut nzval = Vec::with_capacity(21);
    colptr.push(0);
    for j in 0..N_JOINTS {
        for i in 0..=j {
            rowval.push(i);
            nzval.push(h[(i, j)] / kappa);
        }
        colptr.push(rowval.len());
    }
    let p = CscMatrix::new(N_JOINTS, N_JOINTS, colptr, rowval, nzval);
    let q: Vec<f64> = c.iter().map(|ci| ci / (sigma * kappa)).collect();
    // A = [I; -I]: rows 0..6 are y ≤ upper/σ, rows 6..12 are -y ≤ -lower/σ.
    let a = CscMatrix::new(
        2 * N_JOINTS,
        N_JOINTS,
        (0..=N_JOINTS).map(|j| 2 * j).collect(),
        (0..N_JOINTS).flat_map(|j| [j, N_JOINTS + j]).collect(),
        (0..N_JOINTS).flat_map(|_| [1.0, -1.0]).collect(),
    );
    let b: Vec<f64> = upper
        .iter()
        .map(|u| u / sigma)
        .chain(lower.iter().map(|l| -l / sigma))
        .collect();
    let cones = [NonnegativeConeT(2 * N_JOINTS)];
    let mut solver =
        DefaultSolver::new(&p, &q, &a, &b, &cones, settings()).map_err(|_| SolverStatus::NumericalError)?;
    solver.solve();
    let sol = &solver.solution;
    let solved = matches!(sol.status, SolverStatus::Solved | SolverStatus::AlmostSolved);
    // Stopped short, clarabel still leaves its last iterate, whose active set the polish may
    // certify (the KKT conditions prove optimality whatever the solver's status).
    let stopped_short = matches!(
        sol.status,
        SolverStatus::InsufficientProgress | SolverStatus::MaxIterations | SolverStatus::MaxTime
    );
    if !(solved || stopped_short) {
        return Err(sol.status);
    }
    let mut active = [Active::Free; N_JOINTS];
    for (i, a) in active.iter_mut().enumerate() {
        if sol.z[i] > sol.s[i] {
            *a = Active::Upper;
        } else if sol.z[N_JOINTS + i] > sol.s[N_JOINTS + i] {
            *a = Active::Lower;
        }
    }
    let iterations = sol.iterations;
    let (x, polished) = match polish(h, c, lower, upper, &active) {
        Some(x) => (x, true),
        None if solved => {
            let ipm = JointVector::from_iterator(sol.x.iter().map(|yi| yi * sigma));
            (ipm.zip_zip_map(lower, upper, |x, l, u| x.clamp(l, u)), false)
        }
        None => return Err(sol.status),
    };
    let gradient = h * x + c;
    let multiplier = JointVector::from_fn(|i, _| match active[i] {
        Active::Free => 0.0,
        _ => gradient[i].abs(),
    });
    Ok(BoxQpSolution {
        x,
        active,
        multiplier,
        iterations,
        polished,
    })
}

/// The exact minimiser with the `active` bounds fixed, if it is the QP's solution (KKT).
fn polish(
    h: &Hessian,
    c: &JointVector,
    lower: &JointVector,
    upper: &JointVector,
    active: &[Active; N_JOINTS],
) -> Option<JointVector> {
    let fixed = JointVector::from_fn(|i, _| match active[i] {
        Active::Free => 0.0,
        Active::Lower => lower[i],
        Active::Upper => upper[i],
    });
    // Rows and columns of fixed variables become the identity, which keeps the system SPD.
    let mut reduced = *h;
    let mut rhs = -(c + h * fixed);
    for i in 0..N_JOINTS {
        if active[i] != Active::Free {
            reduced.row_mut(i).fill(0.0);
            reduced.column_mut(i).fill(0.0);
            reduced[(i, i)] = 1.0;
            rhs[i] = 0.0;
        }
    }
    let x = fixed + na::Cholesky::new(reduced)?.solve(&rhs);
    let gradient = h * x + c;
    let scale = gradient.amax().max(c.amax()).max(f64::MIN_POSITIVE);
    let tolerance = 1e-9;
    for i in 0..N_JOINTS {
        let ok = match active[i] {
            Active::Free => {
                let slack = tolerance * (upper[i] - lower[i]);
                x[i] >= lower[i] - slack && x[i] <= upper[i] + slack
            }
            // At the upper bound the objective must want to go further up: ∂f/∂x ≤ 0.
            Active::Upper => gradient[i] <= tolerance * scale,
            Active::Lower => gradient[i] >= -tolerance * scale,
        };
        if !ok {
            return None;
        }
    }
    Some(x.zip_zip_map(lower, upper, |x, l, u| x.clamp(l, u)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn random_spd(seed: u64) -> Hessian {
        let mut s = seed;
        let m = Hessian::from_fn(|_, _| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        });
        m.transpose() * m + Hessian::identity() * 1e-3
    }

    #[test]
    fn an_inactive_box_gives_the_unconstrained_minimiser_to_machine_precision() {
        let h = random_spd(1);
        let c = JointVector::new(1e-9, -2e-9, 3e-10, 0.0, 5e-9, -1e-9);
        let sol = solve_box_qp(&h, &c, &JointVector::repeat(-1.0), &JointVector::repeat(1.0)).unwrap();
        let exact = -h.cholesky().unwrap().solve(&c);
        assert_relative_eq!(sol.x, exact, max_relative = 1e-12, epsilon = 1e-22);
        assert!(sol.active.iter().all(|a| *a == Active::Free));
    }

    #[test]
    fn active_bounds_are_met_exactly_and_match_a_projected_gradient_reference() {
        let h = random_spd(7);
        let c = JointVector::new(3.0, -2.0, 1.0, -4.0, 0.5, 2.0);
        let (lo, hi) = (JointVector::repeat(-0.5), JointVector::repeat(0.5));
        let sol = solve_box_qp(&h, &c, &lo, &hi).unwrap();
        assert!(sol.polished);
        // Projected gradient descent with step 1/L as an independent reference.
        let l = h.symmetric_eigenvalues().max();
        let mut x = JointVector::zeros();
        for _ in 0..200_000 {
            x = (x - (h * x + c) / l).zip_zip_map(&lo, &hi, |x, l, u| x.clamp(l, u));
        }
        assert_relative_eq!(sol.x, x, epsilon = 1e-9);
        assert!(sol.active.iter().any(|a| *a != Active::Free));
        for i in 0..N_JOINTS {
            match sol.active[i] {
                Active::Upper => assert_eq!(sol.x[i], hi[i]),
                Active::Lower => assert_eq!(sol.x[i], lo[i]),
                Active::Free => assert!(sol.multiplier[i] == 0.0),
            }
        }
    }
}
