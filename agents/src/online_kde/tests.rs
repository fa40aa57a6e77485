// Index loops read better in these tests, which index several parallel arrays.
#![allow(clippy::needless_range_loop)]

use super::*;
use crate::input_error::InputError;
use rand::Rng;

fn grid(shape: &[usize]) -> Lattice {
    Lattice::new(vec![0.0; shape.len()], vec![1.0; shape.len()], shape.to_vec()).unwrap()
}

/// A smooth bump of maximum 0.95 at `(13, 7)` on a 21 × 21 lattice, falling to 0.35 far away
/// (≤ 0.6 beyond about 4 steps).
fn bump(lattice: &Lattice) -> Vec<f64> {
    (0..lattice.len())
        .map(|i| {
            let m = lattice.multi_index(i);
            let (dx, dy) = (m[0] as f64 - 13.0, m[1] as f64 - 7.0);
            0.35 + 0.6 * (-(dx * dx + dy * dy) / (2.0 * 2.5 * 2.5)).exp()
        })
        .collect()
}

fn bernoulli(rng: &mut Pcg64Mcg, p: f64) -> f64 {
    if rng.random::<f64>() < p { 1.0 } else { 0.0 }
}

/// Runs `budget` episodes in batches of `batch`, checking `each` after every tell.
fn run(
    learner: &mut OnlineKde,
    p: &[f64],
    budget: usize,
    batch: usize,
    rng: &mut Pcg64Mcg,
    mut each: impl FnMut(&OnlineKde),
) {
    let mut done = 0;
    while done < budget {
        for i in learner.ask(batch.min(budget - done)) {
            learner.tell(i, bernoulli(rng, p[i])).unwrap();
            each(learner);
            done += 1;
        }
    }
}

fn chebyshev(lattice: &Lattice, a: usize, b: usize) -> usize {
    let (ma, mb) = (lattice.multi_index(a), lattice.multi_index(b));
    ma.iter().zip(&mb).map(|(x, y)| x.abs_diff(*y)).max().unwrap()
}

#[test]
fn finds_the_bump_optimum_with_fewer_episodes_than_the_exhaustive_grid() {
    let lattice = grid(&[21, 21]);
    let p = bump(&lattice);
    let optimum = lattice.flat_index(&[13, 7]).unwrap();
    let exhaustive = 10 * lattice.len();
    let budget = exhaustive / 2;
    let mut learner = OnlineKde::new(lattice.clone(), OnlineKdeOptions::default()).unwrap();
    let mut rng = Pcg64Mcg::seed_from_u64(2016);
    let mut alive_trace = Vec::new();
    run(&mut learner, &p, budget, 21, &mut rng, |l| {
        assert!(l.alive()[optimum], "optimum eliminated after {} episodes", l.episodes());
        alive_trace.push(l.n_alive());
    });
    assert_eq!(learner.episodes() as usize, budget);
    // Survivors never grow and end far fewer than the lattice.
    assert!(alive_trace.windows(2).all(|w| w[1] <= w[0]));
    assert!(
        learner.n_alive() < lattice.len() / 10,
        "{} survivors",
        learner.n_alive()
    );
    let r = learner.recommend();
    assert!(learner.alive()[r]);
    assert!(
        chebyshev(&lattice, r, optimum) <= 1,
        "recommended {:?}, optimum (13, 7)",
        lattice.multi_index(r)
    );
    // The survivors are near the optimum: all within the bump's top.
    for i in 0..lattice.len() {
        if learner.alive()[i] {
            assert!(p[i] > 0.7, "survivor {:?} has p = {}", lattice.multi_index(i), p[i]);
        }
    }
    // Once elimination has shrunk the set, the asks concentrate on the survivors: the 13 points
    // of p > 0.8 (3 % of the lattice) got over a tenth of the episodes.
    let good: u64 = (0..lattice.len())
        .filter(|&i| p[i] > 0.8)
        .map(|i| learner.counts()[i])
        .sum();
    assert!(
        good as usize > budget / 10,
        "{good} of {budget} episodes near the optimum"
    );
}

#[test]
fn finds_the_bump_optimum_for_several_seeds() {
    let lattice = grid(&[21, 21]);
    let p = bump(&lattice);
    let optimum = lattice.flat_index(&[13, 7]).unwrap();
    for seed in 0..5 {
        let options = OnlineKdeOptions {
            seed,
            ..Default::default()
        };
        let mut learner = OnlineKde::new(lattice.clone(), options).unwrap();
        let mut rng = Pcg64Mcg::seed_from_u64(100 + seed);
        run(&mut learner, &p, 5 * lattice.len(), 21, &mut rng, |_| {});
        let r = learner.recommend();
        assert!(
            chebyshev(&lattice, r, optimum) <= 1,
            "seed {seed}: recommended {:?}",
            lattice.multi_index(r)
        );
    }
}

#[test]
fn graded_outcomes_in_the_unit_interval_work_like_successes() {
    // Pick-Up style: a grasp score in [0.5, 1] on success, 0 on failure.
    let lattice = grid(&[21, 21]);
    let p = bump(&lattice);
    let optimum = lattice.flat_index(&[13, 7]).unwrap();
    let mut learner = OnlineKde::new(lattice.clone(), OnlineKdeOptions::default()).unwrap();
    let mut rng = Pcg64Mcg::seed_from_u64(7);
    let budget = 5 * lattice.len();
    let mut done = 0;
    while done < budget {
        for i in learner.ask(21) {
            let score = if rng.random::<f64>() < p[i] {
                0.5 + 0.5 * rng.random::<f64>()
            } else {
                0.0
            };
            learner.tell(i, score).unwrap();
            assert!(learner.alive()[optimum]);
            done += 1;
        }
    }
    assert!(learner.n_alive() < lattice.len() / 4);
    assert!(chebyshev(&lattice, learner.recommend(), optimum) <= 1);
}

#[test]
fn a_constant_field_keeps_nearly_every_point() {
    let lattice = grid(&[21, 21]);
    let p = vec![0.5; lattice.len()];
    let mut learner = OnlineKde::new(lattice.clone(), OnlineKdeOptions::default()).unwrap();
    let mut rng = Pcg64Mcg::seed_from_u64(3);
    run(&mut learner, &p, 10 * lattice.len(), 21, &mut rng, |_| {});
    // All points are equally good. With a fixed z = 1.96 and a look after every tell, the
    // unluckiest few (a few per cent over 10 looks per point) fall below the luckiest's lower
    // bound; no more.
    let eliminated = lattice.len() - learner.n_alive();
    assert!(eliminated <= lattice.len() / 10, "{eliminated} points eliminated");
    let (mean, lower, upper) = (learner.mean(), learner.lower(), learner.upper());
    for i in (0..lattice.len()).filter(|&i| learner.alive()[i]) {
        assert!((mean[i] - 0.5).abs() < 0.15, "mean[{i}] = {}", mean[i]);
    }
    let covered = (0..lattice.len())
        .filter(|&i| lower[i] <= 0.5 && 0.5 <= upper[i])
        .count();
    assert!(covered >= lattice.len() * 95 / 100, "{covered} intervals hold 0.5");
    // Sampling stayed balanced over the survivors.
    let counts: Vec<u64> = (0..lattice.len())
        .filter(|&i| learner.alive()[i])
        .map(|i| learner.counts()[i])
        .collect();
    let (lo, hi) = (counts.iter().min().unwrap(), counts.iter().max().unwrap());
    assert!(hi - lo <= 1, "counts from {lo} to {hi}");
    assert!(*lo >= 10);

    // With z = 2.576 (99 %) nothing at all is eliminated over the same budget.
    for seed in 0..3 {
        let options = OnlineKdeOptions {
            confidence_z: 2.576,
            seed,
            ..Default::default()
        };
        let mut learner = OnlineKde::new(lattice.clone(), options).unwrap();
        let mut rng = Pcg64Mcg::seed_from_u64(1000 + seed);
        run(&mut learner, &p, 10 * lattice.len(), 21, &mut rng, |_| {});
        assert_eq!(learner.n_alive(), lattice.len(), "seed {seed}");
    }
}

#[test]
fn constant_field_with_two_levels_eliminates_only_the_bad_half() {
    // Left half p = 0.9, right half p = 0.1: everything on the right (but the kernel's blur at
    // the border) must go, nothing on the left.
    let lattice = grid(&[10, 10]);
    let p: Vec<f64> = (0..lattice.len())
        .map(|i| if lattice.multi_index(i)[1] < 5 { 0.9 } else { 0.1 })
        .collect();
    let mut learner = OnlineKde::new(lattice.clone(), OnlineKdeOptions::default()).unwrap();
    let mut rng = Pcg64Mcg::seed_from_u64(11);
    run(&mut learner, &p, 2000, 10, &mut rng, |_| {});
    for i in 0..lattice.len() {
        let col = lattice.multi_index(i)[1];
        if col >= 6 {
            assert!(!learner.alive()[i], "bad point {:?} survived", lattice.multi_index(i));
        }
    }
    assert!(learner.alive()[learner.recommend()]);
    assert!(lattice.multi_index(learner.recommend())[1] < 5);
}

#[test]
fn ask_is_round_robin_over_survivors_least_sampled_first() {
    let lattice = grid(&[4, 5]);
    let mut learner = OnlineKde::new(lattice, OnlineKdeOptions::default()).unwrap();
    assert!(learner.ask(0).is_empty());
    // Without tells, consecutive asks still spread: two rounds of 20.
    let first = learner.ask(7);
    let rest = learner.ask(13);
    let mut all: Vec<usize> = first.iter().chain(&rest).copied().collect();
    all.sort();
    assert_eq!(all, (0..20).collect::<Vec<_>>());
    // More than the survivors: the next round's points repeat.
    let big = learner.ask(45);
    assert_eq!(big.len(), 45);
    let mut seen = [0; 20];
    for &i in &big {
        seen[i] += 1;
    }
    assert!(seen.iter().all(|&c| c == 2 || c == 3));
    // Points told outside of ask count as sampled and are skipped until the others catch up.
    let mut learner = OnlineKde::new(grid(&[4, 5]), OnlineKdeOptions::default()).unwrap();
    for _ in 0..3 {
        learner.tell(0, 0.5).unwrap();
    }
    let asked = learner.ask(19);
    assert!(!asked.contains(&0));
    for &i in &asked {
        learner.tell(i, 0.5).unwrap();
    }
    // Now every other point has 1 tell, point 0 has 3: two more rounds without it, then a
    // round of all 20.
    assert!(!learner.ask(19 * 2).contains(&0));
    let mut next = learner.ask(20);
    next.sort();
    assert_eq!(next, (0..20).collect::<Vec<_>>());
}

#[test]
fn eliminated_points_are_never_asked_and_still_count() {
    let lattice = grid(&[21, 21]);
    let p = bump(&lattice);
    let mut learner = OnlineKde::new(lattice.clone(), OnlineKdeOptions::default()).unwrap();
    let mut rng = Pcg64Mcg::seed_from_u64(5);
    run(&mut learner, &p, 1500, 21, &mut rng, |_| {});
    let dead: Vec<usize> = (0..lattice.len()).filter(|&i| !learner.alive()[i]).collect();
    assert!(!dead.is_empty());
    for i in learner.ask(3 * lattice.len()) {
        assert!(learner.alive()[i], "asked eliminated point {i}");
    }
    // A tell at an eliminated point is accepted and moves its neighbours' estimates.
    let d = dead[0];
    let before = learner.mean();
    learner.tell(d, 1.0).unwrap();
    assert!(!learner.alive()[d]);
    assert!(learner.mean()[d] > before[d]);
}

#[test]
fn initial_samples_delay_elimination() {
    // Columns 0-3 succeed always, columns 4-7 never.
    let lattice = grid(&[4, 8]);
    let good = |i: usize| lattice.multi_index(i)[1] < 4;
    let options = OnlineKdeOptions {
        initial_samples: 3,
        ..Default::default()
    };
    let mut learner = OnlineKde::new(lattice.clone(), options).unwrap();
    for round in 0..3 {
        for i in learner.ask(32) {
            assert!(!learner.eliminating(), "round {round}");
            assert_eq!(learner.n_alive(), 32);
            learner.tell(i, if good(i) { 1.0 } else { 0.0 }).unwrap();
        }
    }
    // The last tell of the third round starts elimination.
    assert!(learner.eliminating());
    assert!(learner.counts().iter().all(|&c| c == 3));
    assert!(learner.n_alive() < 32);
    for i in 0..32 {
        if good(i) {
            assert!(learner.alive()[i]);
        }
    }
    assert!(good(learner.recommend()));
    // The same without the delay eliminates after the first round already.
    let mut eager = OnlineKde::new(lattice.clone(), OnlineKdeOptions::default()).unwrap();
    for i in eager.ask(32) {
        eager.tell(i, if good(i) { 1.0 } else { 0.0 }).unwrap();
    }
    assert!(eager.eliminating());
}

#[test]
fn initial_samples_zero_eliminates_from_the_start() {
    let options = OnlineKdeOptions {
        initial_samples: 0,
        ..Default::default()
    };
    let mut learner = OnlineKde::new(grid(&[30]), options).unwrap();
    assert!(learner.eliminating());
    for _ in 0..30 {
        learner.tell(3, 1.0).unwrap();
        learner.tell(25, 0.0).unwrap();
    }
    assert!(!learner.alive()[25]);
    assert!(learner.alive()[3]);
    // Points with no data nearby keep [0, 1] and survive.
    assert!(learner.alive()[15]);
    assert!(learner.mean()[15].is_nan());
    assert_eq!((learner.lower()[15], learner.upper()[15]), (0.0, 1.0));
    assert_eq!(learner.recommend(), 3);
}

#[test]
fn recommend_before_any_tell_is_the_centre() {
    let learner = OnlineKde::new(grid(&[17, 25, 37]), OnlineKdeOptions::default()).unwrap();
    assert_eq!(learner.lattice().multi_index(learner.recommend()), vec![8, 12, 18]);
    let learner = OnlineKde::new(grid(&[4]), OnlineKdeOptions::default()).unwrap();
    assert_eq!(learner.recommend(), 2);
    assert!(learner.mean().iter().all(|m| m.is_nan()));
    assert_eq!(learner.episodes(), 0);
    assert_eq!(learner.n_alive(), 4);
}

#[test]
fn the_estimator_matches_the_formula() {
    // Two tells on a 1-D lattice: S_i, N_i with K = exp(-d²/(2h²)), cut beyond 4h.
    let options = OnlineKdeOptions {
        bandwidth_steps: 1.5,
        initial_samples: 5,
        ..Default::default()
    };
    let mut learner = OnlineKde::new(grid(&[20]), options).unwrap();
    learner.tell(4, 1.0).unwrap();
    learner.tell(6, 0.25).unwrap();
    let k = |d: f64| {
        if d.abs() <= 6.0 {
            (-d * d / (2.0 * 1.5 * 1.5)).exp()
        } else {
            0.0
        }
    };
    let (mean, lower, upper) = (learner.mean(), learner.lower(), learner.upper());
    for i in 0..20 {
        let x = i as f64;
        let (s, n) = (k(x - 4.0) + 0.25 * k(x - 6.0), k(x - 4.0) + k(x - 6.0));
        if n == 0.0 {
            assert!(mean[i].is_nan());
            assert_eq!((lower[i], upper[i]), (0.0, 1.0));
            continue;
        }
        let ph = s / n;
        assert!((mean[i] - ph).abs() < 1e-14, "mean[{i}]");
        let z = 1.96f64;
        let c = (ph + z * z / (2.0 * n)) / (1.0 + z * z / n);
        let w = z / (1.0 + z * z / n) * (ph * (1.0 - ph) / n + z * z / (4.0 * n * n)).sqrt();
        assert!((lower[i] - (c - w).max(0.0)).abs() < 1e-12, "lower[{i}]");
        assert!((upper[i] - (c + w).min(1.0)).abs() < 1e-12, "upper[{i}]");
    }
    // K(i, i) = 1: one tell of 1.0 makes N = 1 at that point exactly.
    let mut single = OnlineKde::new(grid(&[20]), OnlineKdeOptions::default()).unwrap();
    single.tell(10, 1.0).unwrap();
    let (lo, hi) = wilson(1.0, 1.0, 1.96);
    assert_eq!((single.lower()[10], single.upper()[10]), (lo, hi));
    assert!((lo - 1.0 / (1.0 + 1.96 * 1.96)).abs() < 1e-15 && hi == 1.0);
}

/// A from-scratch reference: the whole kernel sum and a full elimination pass after every tell.
struct Reference {
    lattice: Lattice,
    h: f64,
    z: f64,
    data: Vec<(usize, f64)>,
    alive: Vec<bool>,
}

impl Reference {
    fn tell(&mut self, index: usize, outcome: f64, eliminating: bool) {
        self.data.push((index, outcome));
        if !eliminating {
            return;
        }
        let (lower, upper) = self.bounds();
        let best = (0..self.lattice.len())
            .filter(|&i| self.alive[i])
            .map(|i| lower[i])
            .fold(f64::NEG_INFINITY, f64::max);
        for i in 0..self.lattice.len() {
            if upper[i] < best {
                self.alive[i] = false;
            }
        }
    }

    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let reach = (4.0 * self.h).floor();
        let multi: Vec<Vec<usize>> = (0..self.lattice.len()).map(|i| self.lattice.multi_index(i)).collect();
        let mut lower = Vec::new();
        let mut upper = Vec::new();
        for mi in &multi {
            let (mut s, mut n) = (0.0, 0.0);
            for &(j, o) in &self.data {
                let mj = &multi[j];
                let k = mi
                    .iter()
                    .zip(mj)
                    .map(|(a, b)| {
                        let d = a.abs_diff(*b) as f64;
                        if d <= reach {
                            (-0.5 * (d / self.h).powi(2)).exp()
                        } else {
                            0.0
                        }
                    })
                    .product::<f64>();
                s += k * o;
                n += k;
            }
            let (lo, hi) = wilson(s, n, self.z);
            lower.push(lo);
            upper.push(hi);
        }
        (lower, upper)
    }
}

#[test]
fn incremental_updates_match_a_full_recomputation() {
    for (shape, h) in [(vec![9, 11], 1.0), (vec![4, 3, 5], 0.7), (vec![40], 2.3)] {
        let lattice = grid(&shape);
        let len = lattice.len();
        let options = OnlineKdeOptions {
            bandwidth_steps: h,
            confidence_z: 1.5,
            ..Default::default()
        };
        let mut learner = OnlineKde::new(lattice.clone(), options).unwrap();
        let mut reference = Reference {
            lattice: lattice.clone(),
            h,
            z: 1.5,
            data: Vec::new(),
            alive: vec![true; len],
        };
        let mut rng = Pcg64Mcg::seed_from_u64(len as u64);
        // A field with some structure so that elimination happens.
        let p: Vec<f64> = (0..len)
            .map(|i| 0.2 + 0.7 * ((i * 7919) % len) as f64 / len as f64)
            .collect();
        for step in 0..5 * len {
            // Mostly asked points, sometimes arbitrary ones (also eliminated ones).
            let i = if step % 5 == 4 {
                rng.random_range(0..len)
            } else {
                learner.ask(1)[0]
            };
            let o = if step % 3 == 0 {
                rng.random::<f64>()
            } else {
                bernoulli(&mut rng, p[i])
            };
            learner.tell(i, o).unwrap();
            reference.tell(i, o, learner.eliminating());
            assert_eq!(learner.alive(), &reference.alive[..], "shape {shape:?}, step {step}");
        }
        let (lower, upper) = reference.bounds();
        for i in 0..len {
            assert!((learner.lower()[i] - lower[i]).abs() < 1e-10);
            assert!((learner.upper()[i] - upper[i]).abs() < 1e-10);
        }
        assert_eq!(learner.n_alive(), reference.alive.iter().filter(|&&a| a).count());
        assert!(learner.n_alive() < len, "shape {shape:?}: nothing eliminated");
    }
}

#[test]
fn same_options_and_tells_give_the_same_asks_bit_for_bit() {
    let lattice = grid(&[21, 21]);
    let p = bump(&lattice);
    let trace = |seed: u64| {
        let options = OnlineKdeOptions {
            seed,
            ..Default::default()
        };
        let mut learner = OnlineKde::new(lattice.clone(), options).unwrap();
        let mut rng = Pcg64Mcg::seed_from_u64(99);
        let mut asks = Vec::new();
        let mut recs = Vec::new();
        for _ in 0..100 {
            let batch = learner.ask(13);
            for &i in &batch {
                learner.tell(i, bernoulli(&mut rng, p[i])).unwrap();
            }
            asks.extend(batch);
            recs.push(learner.recommend());
        }
        let bits: Vec<u64> = learner
            .lower()
            .iter()
            .chain(&learner.upper())
            .map(|v| v.to_bits())
            .collect();
        (asks, recs, bits, learner.alive().to_vec())
    };
    let a = trace(42);
    let b = trace(42);
    assert_eq!(a, b);
    // A clone carries on identically too.
    let mut l1 = OnlineKde::new(lattice.clone(), OnlineKdeOptions::default()).unwrap();
    l1.ask(50);
    let mut l2 = l1.clone();
    assert_eq!(l1.ask(500), l2.ask(500));
    // The seed changes the order of sampling.
    let c = trace(43);
    assert_ne!(a.0, c.0);
}

/// `err` is an invalid argument of `field` and its message names it.
fn assert_names(err: &KdeError, field: &str) {
    assert!(
        matches!(err, KdeError::Input(InputError::InvalidArgument { field: f, .. }) if *f == field),
        "{err:?}"
    );
    assert!(err.to_string().contains(field), "{err}");
}

#[test]
fn errors_name_the_field() {
    let lattice = grid(&[3, 3]);
    let bandwidth = |bandwidth_steps| OnlineKdeOptions {
        bandwidth_steps,
        ..Default::default()
    };
    let confidence = |confidence_z| OnlineKdeOptions {
        confidence_z,
        ..Default::default()
    };
    let bad_options = [0.0, -1.0, f64::NAN, f64::INFINITY]
        .map(|v| (bandwidth(v), "bandwidth_steps"))
        .into_iter()
        .chain([0.0, f64::NAN, f64::INFINITY].map(|v| (confidence(v), "confidence_z")));
    for (options, field) in bad_options {
        assert_names(&OnlineKde::new(lattice.clone(), options).unwrap_err(), field);
    }
    // A huge bandwidth is fine: the kernel is clipped to the lattice.
    let wide = OnlineKdeOptions {
        bandwidth_steps: 1e300,
        ..Default::default()
    };
    let mut learner = OnlineKde::new(lattice.clone(), wide).unwrap();
    learner.tell(0, 1.0).unwrap();
    assert!(learner.mean().iter().all(|&m| m == 1.0));

    let mut learner = OnlineKde::new(lattice, OnlineKdeOptions::default()).unwrap();
    learner.tell(4, 0.5).unwrap();
    let before = (
        learner.lower(),
        learner.upper(),
        learner.episodes(),
        learner.counts().to_vec(),
    );
    for (index, outcome, field) in [
        (9, 0.5, "index"),
        (usize::MAX, 0.5, "index"),
        (0, f64::NAN, "outcome"),
        (0, -0.01, "outcome"),
        (0, 1.0 + 1e-12, "outcome"),
        (0, f64::INFINITY, "outcome"),
    ] {
        assert_names(&learner.tell(index, outcome).unwrap_err(), field);
    }
    assert_eq!(
        before,
        (
            learner.lower(),
            learner.upper(),
            learner.episodes(),
            learner.counts().to_vec()
        )
    );
    // The ends of [0, 1] are accepted.
    learner.tell(0, 0.0).unwrap();
    learner.tell(8, 1.0).unwrap();
}

#[test]
fn pick_up_sized_lattice_runs_twenty_thousand_tells_quickly() {
    // The Pick-Up lattice: 17 × 25 × 37 = 15,725 points.
    let lattice = grid(&[17, 25, 37]);
    assert_eq!(lattice.len(), 15_725);
    let p: Vec<f64> = (0..lattice.len())
        .map(|i| {
            let m = lattice.multi_index(i);
            let d2 = (m[0] as f64 - 10.0).powi(2) + (m[1] as f64 - 6.0).powi(2) + (m[2] as f64 - 20.0).powi(2);
            0.3 + 0.65 * (-d2 / 50.0).exp()
        })
        .collect();
    let mut learner = OnlineKde::new(lattice.clone(), OnlineKdeOptions::default()).unwrap();
    let mut rng = Pcg64Mcg::seed_from_u64(17);
    let start = std::time::Instant::now();
    for t in 0..20_000 {
        if t == 15_725 {
            eprintln!("first round: {:?}", start.elapsed());
        }
        let i = learner.ask(1)[0];
        learner.tell(i, bernoulli(&mut rng, p[i])).unwrap();
    }
    let elapsed = start.elapsed();
    eprintln!(
        "20,000 ask/tell on 15,725 points: {elapsed:?}, {} alive, recommend {:?}",
        learner.n_alive(),
        lattice.multi_index(learner.recommend())
    );
    assert_eq!(learner.episodes(), 20_000);
    assert!(learner.eliminating() && learner.n_alive() < lattice.len());
    // Generous even for a debug build on a shared machine; release takes a fraction of this.
    assert!(elapsed.as_secs_f64() < 30.0, "{elapsed:?}");
}

#[test]
fn the_recommendation_prefers_a_well_supported_point_to_a_lucky_single_sample() {
    let lattice = grid(&[21]);
    let options = OnlineKdeOptions {
        initial_samples: 1000, // no elimination: only the recommendation rule is under test
        ..OnlineKdeOptions::default()
    };
    let mut learner = OnlineKde::new(lattice, options).unwrap();
    // One success far out; 20 episodes around point 12, 18 of them successes.
    learner.tell(0, 1.0).unwrap();
    for k in 0..20 {
        learner.tell(12, if k < 18 { 1.0 } else { 0.0 }).unwrap();
    }
    let mean = learner.mean();
    assert!(mean[0] > mean[12], "the lone sample has the larger mean");
    let best = learner.recommend();
    assert!((11..=13).contains(&best), "recommended {best}");
    let lower = learner.lower();
    assert!(lower[best] > lower[0]);
}

#[test]
fn a_batch_tell_is_checked_whole_then_applied_in_order() {
    let lattice = grid(&[4, 5]);
    let mut batched = OnlineKde::new(lattice.clone(), OnlineKdeOptions::default()).unwrap();
    let mut one_by_one = batched.clone();
    let err = batched.tell_batch(&[1, 2, 3], &[0.5, 1.5, 0.0]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "invalid argument: outcomes[1] = 1.5: must be a number in [0, 1]"
    );
    let err = batched.tell_batch(&[1, 20], &[0.5, 0.5]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "invalid argument: indices[1] = 20: must be a lattice index in [0, 20)"
    );
    assert!(matches!(
        batched.tell_batch(&[1, 2], &[0.5]),
        Err(KdeError::Input(InputError::LengthMismatch {
            field: "outcomes",
            expected: 2,
            got: 1
        }))
    ));
    assert_eq!(batched.episodes(), 0, "nothing applied");
    let (indices, outcomes) = ([3, 0, 3, 19, 7], [1.0, 0.0, 0.25, 1.0, 0.5]);
    batched.tell_batch(&indices, &outcomes).unwrap();
    for (&i, &o) in indices.iter().zip(&outcomes) {
        one_by_one.tell(i, o).unwrap();
    }
    assert_eq!(batched.counts(), one_by_one.counts());
    assert_eq!(batched.lower(), one_by_one.lower());
    assert_eq!(batched.alive(), one_by_one.alive());
}
