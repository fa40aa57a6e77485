//! The parts of a reproduction's report (`report.json`): Pick-Up's, Peg-in-Hole's and the robot's
//! parameter sets. [`crate::reproduce`] fills them, [`crate::targets`] judges them.

use serde::Serialize;

use crate::paper::{PegInHoleParams, PickUpParams};

/// A peak of the Peg-in-Hole product surface as reported.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PegInHolePeak {
    /// Xpih in metres.
    pub x_pih_m: f64,
    /// Φpih in degrees.
    pub phi_pih_deg: f64,
    /// The product surface there, relative to the optimum.
    pub relative_height: f64,
}

/// The Pick-Up part of the report.
#[derive(Debug, Clone, Serialize)]
pub struct PickUpReport {
    /// Lattice axes `[h_pu_m, x_pu_m, phi_pu_rad]`: `(min, max, step)`.
    pub lattice: Vec<(f64, f64, f64)>,
    /// Repetitions per set.
    pub repetitions: u32,
    /// The KDE optimum.
    pub optimum: PickUpParams,
    /// The paper's optimum (§4.1).
    pub paper_optimum: PickUpParams,
    /// Whether each coordinate is within one lattice step of the paper's: `[x, h, phi]`.
    pub within_one_step: [bool; 3],
    /// Success rate of the sweep at the optimum's lattice point.
    pub sweep_success_at_optimum: f64,
    /// Mean grasp score of the sweep at the optimum's lattice point.
    pub sweep_grasp_score_at_optimum: f64,
    /// Episodes swept.
    pub episodes: u64,
    /// Failure causes over the whole sweep, in the order of `bottlegym_env::FailureCause::ALL`
    /// (`none` first; `unreachable` last, 0 without an arm).
    pub causes: [u64; bottlegym_env::FailureCause::ALL.len()],
    /// The density's reading at the paper's optimum (identification's features).
    pub features: PickUpFeatures,
}

/// Continuous readings of the Pick-Up density for the identification
/// (`benchmarks/identification/`): the paper's Fig. 10 has its maximum at its optimum, so 1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PickUpFeatures {
    /// The density at the paper's optimum [2.5 mm, −27.5 mm, −7.5°] relative to its maximum.
    pub at_paper_optimum: f64,
}

/// The Peg-in-Hole part of the report.
#[derive(Debug, Clone, Serialize)]
pub struct PegInHoleReport {
    /// Lattice axes `[x_pih_m, phi_pih_rad]`: `(min, max, step)`.
    pub lattice: Vec<(f64, f64, f64)>,
    /// Repetitions per set.
    pub repetitions: u32,
    /// The optimum of the product surface.
    pub optimum: PegInHoleParams,
    /// The other peaks, highest first (at most five).
    pub peaks: Vec<PegInHolePeak>,
    /// Of those, the one nearest the paper's second peak (distance in lattice steps).
    pub second_peak: Option<PegInHolePeak>,
    /// Whether `second_peak` lies within 5 mm and 5° of the paper's second peak.
    pub second_peak_near_paper: bool,
    /// The lowest product on the straight segment from the optimum to `second_peak`, relative to
    /// the lower of the two (1: no valley between them).
    pub valley: Option<f64>,
    /// The paper's optimum and second peak (§4.3).
    pub paper_optimum: PegInHoleParams,
    /// The paper's second peak.
    pub paper_second_peak: PegInHoleParams,
    /// Whether each coordinate of the optimum is within one lattice step of the paper's: `[x, phi]`.
    pub within_one_step: [bool; 2],
    /// KDE bandwidths `[x m, phi rad]` of the success and the force surfaces.
    pub bandwidths: [[f64; 2]; 2],
    /// Warnings of the KDEs.
    pub warnings: Vec<String>,
    /// The box the diffusion KDE was solved on.
    pub kde_domain: crate::kde_agent::KdeDomain,
    /// Continuous readings of the product surface at the paper's two sets.
    pub features: PegInHoleFeatures,
    /// Episodes swept.
    pub episodes: u64,
}

/// Continuous readings of the Peg-in-Hole product surface at the paper's optimum and second peak
/// (§4.3), which move smoothly with the scene where the argmax jumps: the identification's
/// features (`benchmarks/identification/`). The paper's figure has 1, 1 and a valley well
/// below 1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PegInHoleFeatures {
    /// The product at the paper's optimum [3.5 mm, 5°] relative to the surface's maximum.
    pub at_paper_optimum: f64,
    /// The product at the paper's second peak [-10 mm, -30°] relative to the surface's maximum.
    pub at_paper_second_peak: f64,
    /// The product at the paper's second peak relative to the largest product within 5 mm and
    /// 10° of it: 1 when a peak is there.
    pub second_peak_prominence: f64,
    /// The lowest product on the segment between the paper's two sets relative to the lower of
    /// the two (1: no valley).
    pub valley_between_paper_sets: f64,
}

/// The simulated success at a parameter set the paper tried on the robot.
#[derive(Debug, Clone, Serialize)]
pub struct RobotSet {
    /// `pick_up` or `peg_in_hole`.
    pub task: &'static str,
    /// What the paper says about it.
    pub paper: &'static str,
    /// The paper's real success rate, where it gives one.
    pub paper_real_success: Option<f64>,
    /// The parameters (SI, angles in degrees in the names).
    pub params: serde_json::Value,
    /// Episodes simulated at exactly these parameters.
    pub episodes: u32,
    /// Simulated success rate.
    pub simulated_success: f64,
    /// Mean peak contact force (Peg-in-Hole) or mean grasp score (Pick-Up).
    pub mean_force_n_or_grasp_score: f64,
}
