//! The paper's numbers (Thulesen & Krüger), in one place: its optima, the parameter sets it tried
//! on the robot, and the lattices and repetitions the reproduction sweeps at each [`Scale`].
//!
//! Everything that quotes the paper (the reproduction's report and targets, the CLI, the demo
//! table, the fidelity study) reads these constants.

use serde::Serialize;

use crate::lattice::Lattice;
use crate::scale::Scale;

/// A Pick-Up parameter set as reported (angles in degrees).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PickUpParams {
    /// Xpu in metres.
    pub x_pu_m: f64,
    /// Hpu in metres.
    pub h_pu_m: f64,
    /// Φpu in degrees.
    pub phi_pu_deg: f64,
}

impl PickUpParams {
    /// The lattice point `[h_pu_m, x_pu_m, phi_pu_rad]` (SI, lattice-axis order).
    pub fn point(&self) -> [f64; 3] {
        [self.h_pu_m, self.x_pu_m, self.phi_pu_deg.to_radians()]
    }
}

/// A Peg-in-Hole parameter set as reported (angles in degrees).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PegInHoleParams {
    /// Xpih in metres.
    pub x_pih_m: f64,
    /// Φpih in degrees.
    pub phi_pih_deg: f64,
}

impl PegInHoleParams {
    /// The lattice point `[x_pih_m, phi_pih_rad]` (SI, lattice-axis order).
    pub fn point(&self) -> [f64; 2] {
        [self.x_pih_m, self.phi_pih_deg.to_radians()]
    }
}

/// A parameter set the paper tried on the robot: the set, what the paper says about it, and
/// its real success rate where it gives one.
pub type RobotTrial<P> = (P, &'static str, Option<f64>);

/// The paper's Pick-Up optimum (§4.1).
pub const PAPER_PU_OPTIMUM: PickUpParams = PickUpParams {
    x_pu_m: -0.0275,
    h_pu_m: 0.0025,
    phi_pu_deg: -7.5,
};

/// The paper's Peg-in-Hole optimum (§4.3).
pub const PAPER_PIH_OPTIMUM: PegInHoleParams = PegInHoleParams {
    x_pih_m: 0.0035,
    phi_pih_deg: 5.0,
};

/// The paper's second Peg-in-Hole peak, "around the [−0.01m, −30°] parameter set" (§4.3).
pub const PAPER_PIH_SECOND_PEAK: PegInHoleParams = PegInHoleParams {
    x_pih_m: -0.01,
    phi_pih_deg: -30.0,
};

/// The Pick-Up parameter set tried on the robot (§4.2).
pub const PAPER_PU_ROBOT_SET: RobotTrial<PickUpParams> = (
    PAPER_PU_OPTIMUM,
    "the simulated optimum; 90 % on the robot, the failure a slip while lifting (§4.2)",
    Some(0.9),
);

/// The Peg-in-Hole parameter sets tried on the robot (§4.4).
pub const PAPER_PIH_ROBOT_SETS: [RobotTrial<PegInHoleParams>; 4] = [
    (
        PAPER_PIH_OPTIMUM,
        "the simulated optimum; 100 % on the robot (§4.4)",
        Some(1.0),
    ),
    (
        PAPER_PIH_SECOND_PEAK,
        "the second peak; 70 % on the robot (§4.4)",
        Some(0.7),
    ),
    (
        PegInHoleParams {
            x_pih_m: -0.0025,
            phi_pih_deg: -15.0,
        },
        "good results on the robot (§4.4)",
        None,
    ),
    (
        PegInHoleParams {
            x_pih_m: 0.005,
            phi_pih_deg: 25.0,
        },
        "good results on the robot (§4.4)",
        None,
    ),
];

/// The paper's simulation counts (§3.3: "a total number of 157250 individual simulations for the
/// Pick-Up action and 2925 simulations for PiH"): the budgets sample efficiency is measured against.
pub const PAPER_PU_EPISODES: u64 = 157_250;
/// See [`PAPER_PU_EPISODES`].
pub const PAPER_PIH_EPISODES: u64 = 2_925;

/// The Xpu values of the paper's Pick-Up maps (Figs. 8 and 10), one panel each.
pub const PAPER_PU_FIGURE_XS_M: [f64; 4] = [0.0, -0.0275, -0.0475, -0.06];

/// What a reproduction at one [`Scale`] sweeps: the lattices as `(min, max, step)` per axis (SI
/// units, lattice-axis order), repetitions per set, and the episodes at each robot set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScaleGrids {
    /// Pick-Up axes `[h_pu_m, x_pu_m, phi_pu_rad]`.
    pub pick_up: [(f64, f64, f64); 3],
    /// Episodes per Pick-Up set.
    pub pick_up_repetitions: u32,
    /// Peg-in-Hole axes `[x_pih_m, phi_pih_rad]`.
    pub peg_in_hole: [(f64, f64, f64); 2],
    /// Episodes per Peg-in-Hole set.
    pub peg_in_hole_repetitions: u32,
    /// Episodes at each parameter set tried on the robot.
    pub robot_episodes: u32,
}

/// Φ in [−45°, 45°] by `step_deg`, in radians.
const fn angles(step_deg: f64) -> (f64, f64, f64) {
    ((-45f64).to_radians(), 45f64.to_radians(), step_deg.to_radians())
}

/// The paper's Peg-in-Hole lattice (§3.3): Xpih by 5 mm, Φpih by 2°, both ends included (46
/// angles; the paper's 2,925 simulations, 585 sets × 5, imply 45).
const PAPER_PIH_GRID: [(f64, f64, f64); 2] = [(-0.03, 0.03, 0.005), angles(2.0)];

/// The grids of `scale`; [`Scale::Full`] is the paper's (§3.3: Hpu, Xpu by 2.5 mm, Φpu by 2.5°,
/// 10 repetitions; Peg-in-Hole 5 repetitions).
pub const fn grids(scale: Scale) -> ScaleGrids {
    match scale {
        Scale::Quick => ScaleGrids {
            pick_up: [(-0.02, 0.02, 0.005), (-0.06, 0.0, 0.005), angles(5.0)],
            pick_up_repetitions: 3,
            peg_in_hole: PAPER_PIH_GRID,
            peg_in_hole_repetitions: 3,
            robot_episodes: 50,
        },
        Scale::Full => ScaleGrids {
            pick_up: [(-0.02, 0.02, 0.0025), (-0.06, 0.0, 0.0025), angles(2.5)],
            pick_up_repetitions: 10,
            peg_in_hole: PAPER_PIH_GRID,
            peg_in_hole_repetitions: 5,
            robot_episodes: 200,
        },
        Scale::Smoke => ScaleGrids {
            pick_up: [(-0.02, 0.02, 0.01), (-0.06, 0.0, 0.015), angles(15.0)],
            pick_up_repetitions: 1,
            peg_in_hole: [(-0.03, 0.03, 0.01), angles(10.0)],
            peg_in_hole_repetitions: 1,
            robot_episodes: 4,
        },
    }
}

/// The lattices of a [`ScaleGrids`].
#[derive(Debug, Clone, PartialEq)]
pub struct ScaleLattices {
    /// Pick-Up, axes `[h_pu_m, x_pu_m, phi_pu_rad]`.
    pub pick_up: Lattice,
    /// Peg-in-Hole, axes `[x_pih_m, phi_pih_rad]`.
    pub peg_in_hole: Lattice,
}

/// The lattices of `scale`.
pub fn lattices(scale: Scale) -> ScaleLattices {
    let g = grids(scale);
    ScaleLattices {
        pick_up: Lattice::from_ranges(&g.pick_up).expect("the paper's grids are whole lattices"),
        peg_in_hole: Lattice::from_ranges(&g.peg_in_hole).expect("the paper's grids are whole lattices"),
    }
}

/// The captions of the paper's Figs. 8-11, as printed: the figures `bottlegym reproduce` redraws
/// (`report.html` shows each beside its own).
pub const PAPER_FIGURE_CAPTIONS: [(u8, &str); 4] = [
    (
        8,
        "The success probability maps for the Pick-Up action, for fixed Xpu values, before applying KDE.",
    ),
    (
        9,
        "The success probability map and the force profile map for the PiH action before applying KDE (Source: [21]).",
    ),
    (
        10,
        "The success probability maps for the Pick-Up action, for fixed Xpu values, after applying KDE.",
    ),
    (
        11,
        "The success probability map and the force profile map for the PiH action after applying KDE and the \
         multiplied representation of the two (Source: [21]).",
    ),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_scale_has_whole_lattices_of_the_documented_sizes() {
        for (scale, pu, pih) in [
            (Scale::Quick, [9, 13, 19], [13, 46]),
            (Scale::Full, [17, 25, 37], [13, 46]),
            (Scale::Smoke, [5, 5, 7], [7, 10]),
        ] {
            let l = lattices(scale);
            assert_eq!(l.pick_up.shape(), pu, "{scale:?}");
            assert_eq!(l.peg_in_hole.shape(), pih, "{scale:?}");
        }
    }

    #[test]
    fn the_const_angles_are_the_runtime_conversion() {
        // The grids are computed at compile time; the sweeps' CSVs depend on every bit.
        for step_deg in [2.0, 2.5, 5.0, 10.0, 15.0] {
            let (lo, hi, step) = angles(step_deg);
            let at_run_time = |d: f64| std::hint::black_box(d).to_radians().to_bits();
            assert_eq!(lo.to_bits(), at_run_time(-45.0));
            assert_eq!(hi.to_bits(), at_run_time(45.0));
            assert_eq!(step.to_bits(), at_run_time(step_deg));
        }
    }
}
