//! Online KDE learning with action elimination over a parameter lattice, after Sørensen et al.
//! (2016), with the Wilson-score KDE bounds of Sørensen et al. (2020).
//!
//! The exhaustive way to find good parameters (the paper's sweeps) runs every lattice point the
//! same number of times and smooths the success map afterwards. [`OnlineKde`] instead learns
//! while it samples, in the ask/tell style of black-box optimisers:
//!
//! 1. [`ask`](OnlineKde::ask) hands out the lattice points to run next: round-robin over the
//!    *surviving* points, least-sampled first, in an order shuffled per round by the learner's
//!    seed. This is the "sample the plausible set" scheme of Sørensen et al. 2016.
//! 2. [`tell`](OnlineKde::tell) reports one episode's outcome `s ∈ [0, 1]` at a point `j`
//!    (Peg-in-Hole: success 0/1; Pick-Up: the grasp score, 0 on failure). The learner keeps the
//!    kernel-weighted sums
//!
//!    `S_i = Σ_j K(i, j) s_j`, `N_i = Σ_j K(i, j) n_j`,
//!
//!    where `s_j` is the sum of the outcomes told at `j`, `n_j` their number and `K` a product
//!    Gaussian of `bandwidth_steps` lattice steps per axis with `K(i, i) = 1`, cut off beyond
//!    4 bandwidths along any axis (as Matlab's `mvksdensity` does on large problems). The smoothed
//!    mean is `S_i / N_i`; the confidence bounds are the **Wilson score interval** of `S_i`
//!    successes in `N_i` trials with the given `z` — the WS-KDE estimator of Sørensen et al.
//!    (2020), whose bounds hold for any `[0, 1]`-bounded outcome, not only Bernoulli ones
//!    (Iversen et al. 2025). A tell touches only the kernel's neighbourhood of `j`.
//! 3. **Action elimination** (Even-Dar, Mannor & Mansour 2006): once every point has had
//!    `initial_samples` tells, a point survives while its upper bound is at least the largest
//!    lower bound among the surviving points. Eliminated points are never asked again, but their
//!    data (and later tells at them) still feed their neighbours' estimates. The point holding the
//!    largest lower bound always survives, so at least one point is always alive.
//! 4. [`recommend`](OnlineKde::recommend) is the surviving point of largest lower bound (with
//!    sparse data the largest smoothed mean is a lucky, barely supported point).
//!
//! Everything is deterministic: the same lattice, options and sequence of calls give the same
//! asks, bounds and recommendations bit for bit (the only randomness is a seeded `Pcg64Mcg`).
//!
//! The bounds are not simultaneous and not corrected for repeated looks (Sørensen et al. use a
//! fixed `z`, as here), so on a flat field a few equally good points fall below the luckiest
//! one's lower bound by chance: on a constant 21 × 21 field with 10 tells per point, z = 1.96
//! eliminated 2–63 of the 441 points over 20 seeds, z = 2.576 none over 10 seeds (while still
//! finding a narrow optimum, only with slower shrinkage). Raise `confidence_z` when keeping every
//! near-optimal point matters more than speed. Kernel-weighted counts also count a neighbour's
//! sample as (a fraction of) a sample of the point itself, so the intervals are those of the
//! *smoothed* success rate: a kernel much wider than the optimum biases its estimate down, and
//! Sørensen et al. (2016) attribute over- and under-estimated peaks to a too narrow one.
//!
//! References:
//! * L. C. Sørensen, J. P. Buch, H. G. Petersen, D. Kraft, *Online Action Learning using Kernel
//!   Density Estimation for Quick Discovery of Good Parameters for Peg-in-Hole Insertion*,
//!   ICINCO 2016.
//! * L. C. Sørensen, S. Mathiesen, D. Kraft, H. G. Petersen, *Wilson Score Kernel Density
//!   Estimation for Bernoulli Trials*, ICINCO 2020.
//! * E. Even-Dar, S. Mannor, Y. Mansour, *Action Elimination and Stopping Conditions for the
//!   Multi-Armed Bandit and Reinforcement Learning Problems*, JMLR 7, 2006.
//! * F. Iversen, L. C. Sørensen, S. Mathiesen, H. G. Petersen, *Global Optimization of
//!   Stochastic Black-Box Functions with Arbitrary Noise Distributions using WS-KDE*,
//!   arXiv:2509.09238, 2025.
//!
//! # Example
//!
//! ```
//! use bottlegym_agents::lattice::Lattice;
//! use bottlegym_agents::online_kde::{OnlineKde, OnlineKdeOptions};
//!
//! // A 1-D lattice of 11 points; the success rate peaks at index 7.
//! let lattice = Lattice::new(vec![0.0], vec![0.1], vec![11]).unwrap();
//! let p = |i: usize| 0.9 - 0.08 * (i as f64 - 7.0).abs();
//! let mut learner = OnlineKde::new(lattice, OnlineKdeOptions::default()).unwrap();
//! // A deterministic stand-in for episodes: success on a fixed fraction of the visits.
//! let mut visits = vec![0u32; 11];
//! for _ in 0..40 {
//!     for i in learner.ask(11) {
//!         visits[i] += 1;
//!         let success = (visits[i] as f64 * p(i)).fract() + p(i) >= 1.0;
//!         learner.tell(i, if success { 1.0 } else { 0.0 }).unwrap();
//!     }
//! }
//! assert!(learner.n_alive() < 11);
//! assert!(learner.alive()[7]);
//! assert!(learner.recommend().abs_diff(7) <= 1);
//! ```

use std::fmt;

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_pcg::Pcg64Mcg;

use crate::input_error::InputError;
use crate::kde::KdeError;
use crate::lattice::Lattice;

/// The kernel is cut off beyond this many bandwidths along any axis.
pub const KERNEL_CUTOFF_BANDWIDTHS: f64 = 4.0;

/// Settings of an [`OnlineKde`] learner.
///
/// # Example
///
/// ```
/// use bottlegym_agents::online_kde::OnlineKdeOptions;
/// let options = OnlineKdeOptions { bandwidth_steps: 1.5, seed: 7, ..Default::default() };
/// assert_eq!(options.confidence_z, 1.96);
/// assert_eq!(options.initial_samples, 1);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OnlineKdeOptions {
    /// Kernel bandwidth (standard deviation) per axis in lattice steps (default 1.0); finite
    /// and `> 0`.
    pub bandwidth_steps: f64,
    /// z of the confidence bounds (default 1.96, i.e. two-sided 95 % per point); finite and
    /// `> 0`.
    pub confidence_z: f64,
    /// Samples (tells) every point gets before the first elimination (default 1). With 0,
    /// elimination runs from the first tell (points without data have bounds `[0, 1]`).
    pub initial_samples: u32,
    /// Seed of the learner's own choices (tie-breaks, order of sampling within a round).
    pub seed: u64,
}

impl Default for OnlineKdeOptions {
    fn default() -> Self {
        Self {
            bandwidth_steps: 1.0,
            confidence_z: 1.96,
            initial_samples: 1,
            seed: 0,
        }
    }
}

/// The online KDE learner with action elimination (see the [module docs](self) for the method).
///
/// # Example
///
/// ```
/// use bottlegym_agents::lattice::Lattice;
/// use bottlegym_agents::online_kde::{OnlineKde, OnlineKdeOptions};
/// let lattice = Lattice::new(vec![0.0, 0.0], vec![1.0, 1.0], vec![3, 4]).unwrap();
/// let mut learner = OnlineKde::new(lattice, OnlineKdeOptions::default()).unwrap();
/// assert_eq!(learner.recommend(), 6); // no data yet: the centre point (1, 2)
/// let batch = learner.ask(12); // the first round visits every point once
/// let mut sorted = batch.clone();
/// sorted.sort();
/// assert_eq!(sorted, (0..12).collect::<Vec<_>>());
/// for &i in &batch {
///     learner.tell(i, if i == 5 { 1.0 } else { 0.25 }).unwrap();
/// }
/// assert_eq!(learner.episodes(), 12);
/// assert_eq!(learner.recommend(), 5);
/// assert!(learner.tell(12, 1.0).is_err()); // out of range
/// assert!(learner.tell(0, 1.5).is_err()); // not in [0, 1]
/// ```
#[derive(Clone)]
pub struct OnlineKde {
    lattice: Lattice,
    options: OnlineKdeOptions,
    /// Row-major strides of the lattice axes.
    strides: Vec<usize>,
    /// Kernel weights per offset `0..=radius` (the same for every axis, in steps).
    kernel: Vec<f64>,
    /// Kernel radius in steps along each axis (clipped to the axis length).
    radius: Vec<usize>,
    /// `S_i`: kernel-weighted outcome sums.
    sum: Vec<f64>,
    /// `N_i`: kernel-weighted counts.
    count: Vec<f64>,
    /// Wilson bounds, kept current only for the surviving points once eliminating (the rest
    /// are computed when asked for).
    lower: Vec<f64>,
    upper: Vec<f64>,
    alive: Vec<bool>,
    n_alive: usize,
    /// Tells per point.
    told: Vec<u64>,
    /// Points handed out by `ask` whose outcome has not been told yet.
    pending: Vec<u64>,
    episodes: u64,
    /// Points whose tells are still below `initial_samples`.
    below_initial: usize,
    /// Elimination has started.
    eliminating: bool,
    /// Surviving points in increasing order (may hold eliminated ones when `survivors_dirty`).
    survivors: Vec<usize>,
    survivors_dirty: bool,
    /// The surviving point of largest lower bound (lowest index among ties) and that bound;
    /// maintained only while eliminating.
    best: (usize, f64),
    /// The current round of `ask`: a shuffled list of survivors, the position in it and the
    /// least load (tells + pending) among the survivors when the round began.
    round: Vec<usize>,
    cursor: usize,
    level: u64,
    rng: Pcg64Mcg,
    /// Scratch: the points touched by the last tell and their kernel weights.
    touched: Vec<(usize, f64)>,
}

impl fmt::Debug for OnlineKde {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("OnlineKde")
            .field("shape", &self.lattice.shape())
            .field("options", &self.options)
            .field("episodes", &self.episodes)
            .field("n_alive", &self.n_alive)
            .field("eliminating", &self.eliminating)
            .field("recommend", &self.recommend())
            .finish_non_exhaustive()
    }
}

/// The argument of a tell that is out of range.
enum TellArg {
    Index,
    Outcome,
}

/// The Wilson score interval of `s` successes in `n` trials (both may be fractional), clamped to
/// `[0, 1]`; `[0, 1]` when `n` is 0.
fn wilson(s: f64, n: f64, z: f64) -> (f64, f64) {
    if n <= 0.0 {
        return (0.0, 1.0);
    }
    let p = (s / n).clamp(0.0, 1.0);
    let z2 = z * z;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denom;
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

impl OnlineKde {
    /// A learner over `lattice` with no data: every point alive, bounds `[0, 1]`.
    ///
    /// Errors ([`InputError::InvalidArgument`], naming the field) when `bandwidth_steps` or
    /// `confidence_z` is not a finite number `> 0`.
    pub fn new(lattice: Lattice, options: OnlineKdeOptions) -> Result<Self, KdeError> {
        let h = options.bandwidth_steps;
        if !(h.is_finite() && h > 0.0) {
            return Err(InputError::invalid("bandwidth_steps", h, "must be a finite number > 0").into());
        }
        let z = options.confidence_z;
        if !(z.is_finite() && z > 0.0) {
            return Err(InputError::invalid("confidence_z", z, "must be a finite number > 0").into());
        }
        let shape = lattice.shape().to_vec();
        let len = lattice.len();
        let mut strides = vec![1; shape.len()];
        for j in (0..shape.len().saturating_sub(1)).rev() {
            strides[j] = strides[j + 1] * shape[j + 1];
        }
        let longest = shape.iter().copied().max().unwrap_or(1);
        // floor(4 h), but never past the longest axis (a huge bandwidth must not blow up).
        let reach = (KERNEL_CUTOFF_BANDWIDTHS * h).floor();
        let reach = if reach >= (longest - 1) as f64 {
            longest - 1
        } else {
            reach as usize
        };
        let kernel: Vec<f64> = (0..=reach)
            .map(|d| {
                let u = d as f64 / h;
                (-0.5 * u * u).exp()
            })
            .collect();
        let radius = shape.iter().map(|&n| reach.min(n - 1)).collect();
        let below_initial = if options.initial_samples == 0 { 0 } else { len };
        let mut learner = Self {
            lattice,
            options,
            strides,
            kernel,
            radius,
            sum: vec![0.0; len],
            count: vec![0.0; len],
            lower: vec![0.0; len],
            upper: vec![1.0; len],
            alive: vec![true; len],
            n_alive: len,
            told: vec![0; len],
            pending: vec![0; len],
            episodes: 0,
            below_initial,
            eliminating: false,
            survivors: (0..len).collect(),
            survivors_dirty: false,
            best: (0, 0.0),
            round: Vec::new(),
            cursor: 0,
            level: 0,
            rng: Pcg64Mcg::seed_from_u64(options.seed),
            touched: Vec::new(),
        };
        if below_initial == 0 {
            learner.start_eliminating();
        }
        Ok(learner)
    }

    /// The lattice indices to run next, `n` of them (none when `n == 0`).
    ///
    /// Round-robin over the surviving points, least-sampled first: a round visits, in an order
    /// shuffled by the seed, every survivor whose load (tells so far plus points handed out and
    /// not yet told) is the least load among the survivors when the round began; when a round is
    /// used up the next begins. So consecutive asks without tells spread over the survivors,
    /// and an `n` larger than the number of survivors repeats points (the next round's). A point
    /// handed out counts as sampled from then on, even before its outcome is told.
    pub fn ask(&mut self, n: usize) -> Vec<usize> {
        let mut out = Vec::with_capacity(n);
        while out.len() < n {
            if self.cursor >= self.round.len() {
                self.start_round();
            }
            let p = self.round[self.cursor];
            self.cursor += 1;
            if self.alive[p] && self.told[p] + self.pending[p] <= self.level {
                self.pending[p] += 1;
                out.push(p);
            }
        }
        out
    }

    /// Reports one episode's outcome (in `[0, 1]`) at lattice point `index`; updates the
    /// estimates around it and eliminates.
    ///
    /// Any index may be told, also one not asked for or already eliminated (its data still feeds
    /// the neighbours). Errors ([`InputError::InvalidArgument`] naming `index` or `outcome`) when
    /// `index` is out of range or `outcome` is not in `[0, 1]` (NaN included); the learner is
    /// then unchanged.
    pub fn tell(&mut self, index: usize, outcome: f64) -> Result<(), KdeError> {
        match self.tell_problem(index, outcome) {
            Some((TellArg::Index, expected)) => Err(InputError::invalid("index", index, expected).into()),
            Some((TellArg::Outcome, expected)) => Err(InputError::invalid("outcome", outcome, expected).into()),
            None => {
                self.apply(index, outcome);
                Ok(())
            }
        }
    }

    /// [`OnlineKde::tell`] for each pair of `indices` and `outcomes`, in order. All are checked
    /// before any is applied, so an error ([`InputError::LengthMismatch`], or
    /// [`InputError::InvalidEntry`] naming `indices[k]` or `outcomes[k]`) leaves the learner
    /// unchanged.
    pub fn tell_batch(&mut self, indices: &[usize], outcomes: &[f64]) -> Result<(), KdeError> {
        InputError::check_length("outcomes", outcomes.len(), indices.len())?;
        for (k, (&index, &outcome)) in indices.iter().zip(outcomes).enumerate() {
            let (field, value, expected) = match self.tell_problem(index, outcome) {
                None => continue,
                Some((TellArg::Index, expected)) => ("indices", index.to_string(), expected),
                Some((TellArg::Outcome, expected)) => ("outcomes", outcome.to_string(), expected),
            };
            return Err(InputError::InvalidEntry {
                field,
                index: k,
                value,
                expected,
            }
            .into());
        }
        for (&index, &outcome) in indices.iter().zip(outcomes) {
            self.apply(index, outcome);
        }
        Ok(())
    }

    /// Which argument of a tell is out of range, and what it accepts.
    fn tell_problem(&self, index: usize, outcome: f64) -> Option<(TellArg, String)> {
        let len = self.lattice.len();
        if index >= len {
            Some((TellArg::Index, format!("must be a lattice index in [0, {len})")))
        } else if !(0.0..=1.0).contains(&outcome) {
            Some((TellArg::Outcome, "must be a number in [0, 1]".to_owned()))
        } else {
            None
        }
    }

    /// A checked tell.
    fn apply(&mut self, index: usize, outcome: f64) {
        self.episodes += 1;
        self.told[index] += 1;
        self.pending[index] = self.pending[index].saturating_sub(1);
        if self.told[index] == u64::from(self.options.initial_samples) {
            self.below_initial -= 1;
        }

        // Update S, N and the survivors' bounds over the kernel's neighbourhood.
        self.collect_neighbourhood(index);
        let z = self.options.confidence_z;
        let best_before = self.best;
        let mut best_dropped = false;
        let mut candidate: Option<(usize, f64)> = None;
        for &(i, k) in &self.touched {
            self.sum[i] += k * outcome;
            self.count[i] += k;
            if self.eliminating && self.alive[i] {
                let (lo, hi) = wilson(self.sum[i], self.count[i], z);
                self.lower[i] = lo;
                self.upper[i] = hi;
                if i == best_before.0 && lo < best_before.1 {
                    best_dropped = true;
                }
                if candidate.is_none_or(|(c, v)| lo > v || (lo == v && i < c)) {
                    candidate = Some((i, lo));
                }
            }
        }

        if !self.eliminating {
            if self.below_initial == 0 {
                self.start_eliminating();
            }
            return;
        }
        if best_dropped {
            self.rescan_best();
        } else if let Some((c, v)) = candidate
            && (v > self.best.1 || (v == self.best.1 && c < self.best.0))
        {
            self.best = (c, v);
        }
        if self.best.1 > best_before.1 {
            // The threshold rose: anyone may fall below it.
            self.eliminate_all();
        } else {
            // Only the touched points' upper bounds changed.
            let threshold = self.best.1;
            for t in 0..self.touched.len() {
                let i = self.touched[t].0;
                if self.alive[i] && self.upper[i] < threshold {
                    self.alive[i] = false;
                    self.n_alive -= 1;
                    self.survivors_dirty = true;
                }
            }
        }
    }

    /// The recommended lattice index: the surviving point of largest **lower** confidence bound
    /// (Sørensen et al.'s "best lower bound"); among equal bounds the larger smoothed mean, then
    /// the lowest index. Points with no data within the kernel's reach are skipped; before any
    /// tell (when no point has data) it is the centre of the lattice, the point with index
    /// `shape[j] / 2` (rounded down) along every axis.
    ///
    /// Why the lower bound and not the mean: with sparse data a point's smoothed mean copies its
    /// nearest sample, so the largest mean is often a barely supported point whose one neighbour
    /// happened to succeed; measured on Pick-Up at 25 episodes (`benchmarks/sample_efficiency`),
    /// the largest mean scored a true success of 0.15, the largest lower bound 0.93.
    pub fn recommend(&self) -> usize {
        let mut best: Option<(usize, f64, f64)> = None;
        for &i in &self.survivors {
            if !self.alive[i] || self.count[i] <= 0.0 {
                continue;
            }
            let m = (self.sum[i] / self.count[i]).clamp(0.0, 1.0);
            let (lo, _) = wilson(self.sum[i], self.count[i], self.options.confidence_z);
            let better = best.is_none_or(|(b, lb, mb)| lo > lb || (lo == lb && (m > mb || (m == mb && i < b))));
            if better {
                best = Some((i, lo, m));
            }
        }
        best.map_or_else(
            || {
                let centre: Vec<usize> = self.lattice.shape().iter().map(|&n| n / 2).collect();
                self.lattice.flat_index(&centre).unwrap_or(0)
            },
            |(i, _, _)| i,
        )
    }

    /// The lattice the learner works on.
    pub fn lattice(&self) -> &Lattice {
        &self.lattice
    }

    /// The options the learner was built with.
    pub fn options(&self) -> &OnlineKdeOptions {
        &self.options
    }

    /// The kernel-smoothed mean outcome `S_i / N_i` per lattice point (row-major); NaN at points
    /// with no data within the kernel's reach.
    pub fn mean(&self) -> Vec<f64> {
        self.sum
            .iter()
            .zip(&self.count)
            .map(|(&s, &n)| if n > 0.0 { (s / n).clamp(0.0, 1.0) } else { f64::NAN })
            .collect()
    }

    /// The lower Wilson bound per lattice point (0 where there are no data).
    pub fn lower(&self) -> Vec<f64> {
        self.bounds().map(|(lo, _)| lo).collect()
    }

    /// The upper Wilson bound per lattice point (1 where there are no data).
    pub fn upper(&self) -> Vec<f64> {
        self.bounds().map(|(_, hi)| hi).collect()
    }

    fn bounds(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        let z = self.options.confidence_z;
        self.sum.iter().zip(&self.count).map(move |(&s, &n)| wilson(s, n, z))
    }

    /// Whether each lattice point is still alive (not eliminated).
    pub fn alive(&self) -> &[bool] {
        &self.alive
    }

    /// The number of points alive (at least 1).
    pub fn n_alive(&self) -> usize {
        self.n_alive
    }

    /// The number of tells so far.
    pub fn episodes(&self) -> u64 {
        self.episodes
    }

    /// The number of tells per lattice point (row-major).
    pub fn counts(&self) -> &[u64] {
        &self.told
    }

    /// Whether elimination has started (every point has had `initial_samples` tells).
    pub fn eliminating(&self) -> bool {
        self.eliminating
    }

    /// Fills `touched` with the points within the kernel's reach of `centre`, in increasing
    /// order, and their weights `K(centre, i)`.
    fn collect_neighbourhood(&mut self, centre: usize) {
        self.touched.clear();
        let c = self.lattice.multi_index(centre);
        let shape = self.lattice.shape();
        let dim = shape.len();
        let lo: Vec<usize> = (0..dim).map(|j| c[j].saturating_sub(self.radius[j])).collect();
        let hi: Vec<usize> = (0..dim).map(|j| (c[j] + self.radius[j]).min(shape[j] - 1)).collect();
        let mut idx = lo.clone();
        let last = dim - 1;
        let kernel = &self.kernel;
        loop {
            let base: usize = (0..last).map(|j| idx[j] * self.strides[j]).sum();
            let weight: f64 = (0..last).map(|j| kernel[idx[j].abs_diff(c[j])]).product();
            self.touched
                .extend((lo[last]..=hi[last]).map(|k| (base + k, weight * kernel[k.abs_diff(c[last])])));
            // Advance the odometer over the axes before the last one.
            let mut j = last;
            loop {
                if j == 0 {
                    return;
                }
                j -= 1;
                if idx[j] < hi[j] {
                    idx[j] += 1;
                    break;
                }
                idx[j] = lo[j];
            }
        }
    }

    fn start_eliminating(&mut self) {
        self.eliminating = true;
        let z = self.options.confidence_z;
        for i in 0..self.sum.len() {
            (self.lower[i], self.upper[i]) = wilson(self.sum[i], self.count[i], z);
        }
        self.rescan_best();
        self.eliminate_all();
    }

    /// Recomputes the surviving point of largest lower bound.
    fn rescan_best(&mut self) {
        let mut best: Option<(usize, f64)> = None;
        for &i in &self.survivors {
            if self.alive[i] && best.is_none_or(|(_, v)| self.lower[i] > v) {
                best = Some((i, self.lower[i]));
            }
        }
        // There is always a survivor: the holder of the largest lower bound is never eliminated.
        self.best = best.unwrap_or((0, 0.0));
    }

    /// Eliminates every survivor whose upper bound is below the largest lower bound, and
    /// compacts the list of survivors.
    fn eliminate_all(&mut self) {
        let threshold = self.best.1;
        let (alive, upper) = (&mut self.alive, &self.upper);
        let mut removed = 0;
        self.survivors.retain(|&i| {
            if !alive[i] {
                return false;
            }
            if upper[i] < threshold {
                alive[i] = false;
                removed += 1;
                return false;
            }
            true
        });
        self.n_alive -= removed;
        self.survivors_dirty = false;
    }

    /// Begins a new round of `ask`: the survivors in a fresh shuffled order, and the least load
    /// among them.
    fn start_round(&mut self) {
        if self.survivors_dirty {
            let alive = &self.alive;
            self.survivors.retain(|&i| alive[i]);
            self.survivors_dirty = false;
        }
        self.round.clear();
        self.round.extend_from_slice(&self.survivors);
        self.round.shuffle(&mut self.rng);
        self.cursor = 0;
        self.level = self
            .survivors
            .iter()
            .map(|&i| self.told[i] + self.pending[i])
            .min()
            .unwrap_or(0);
    }
}

#[cfg(test)]
mod tests;
