//! A scripted Peg-in-Hole policy that uses the wrist's force reading: descend along the
//! perceived hole axis, and when the bottle lands on the crate instead of entering it, search
//! the hole plane on an Archimedean spiral, probing down at each point.
//!
//! It shows what force feedback buys over the open-loop primitive: the perception error moves
//! the perceived hole by millimetres, the spiral finds the real one by touch (the classic
//! assembly strategy; see ../shared/reference/robot-and-scene.md, RobWorkSim's insertion
//! search).

use crate::error::{EnvError, Result};
use crate::math::{Iso, Vec3};

/// The settings of [`SpiralSearch`], all EST (a careful search, not a tuned one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpiralSettings {
    /// Descent per control step, m (1 mm at 20 Hz: 20 mm/s, slow enough to feel the rim
    /// before the protective stop).
    pub descent_m: f64,
    /// The rise of the wrist's upward force over its reading at the start that means contact,
    /// N (six times the sensor's 1 N noise).
    pub contact_n: f64,
    /// Distance between the spiral's turns, m (less than the 5 mm the bottle may be off the axis
    /// and still enter a cell with 2.5 mm clearance on each side).
    pub pitch_m: f64,
    /// Arc length between probe points, m.
    pub step_m: f64,
    /// How far above the contact height the bottle moves between probes, m.
    pub lift_m: f64,
    /// The bottom centre's depth below the perceived hole plane at which the search stops and
    /// holds, m (past the one-step evaluation's 15 mm).
    pub depth_m: f64,
}

impl Default for SpiralSettings {
    fn default() -> Self {
        Self {
            descent_m: 0.001,
            contact_n: 6.0,
            pitch_m: 0.002,
            step_m: 0.0015,
            lift_m: 0.002,
            depth_m: 0.02,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    /// Going down at the current offset.
    Descend,
    /// Lifted off the rim, moving to the next spiral point.
    Move,
    /// Deep enough: holding.
    Hold,
}

/// The force-guided spiral search for `PegInHoleControl` with `obs_mode = "state+ft"`.
#[derive(Debug, Clone)]
pub struct SpiralSearch {
    settings: SpiralSettings,
    max_step_m: f64,
    max_step_rad: f64,
    hole: usize,
    bottle: usize,
    fz: usize,
    elapsed: usize,
    phase: Phase,
    theta: f64,
    offset: (f64, f64),
    target_z: f64,
    contact_z: f64,
    baseline_fz: f64,
}

impl SpiralSearch {
    /// The search for an environment whose observation has `names` (it needs `hole_*`,
    /// `bottle_*`, `ft_fz_n` and `elapsed_fraction`) and whose largest action is
    /// `action_high` (`[dx_m, dy_m, dz_m, rx_rad, ry_rad, rz_rad]`, the action space's upper
    /// bounds).
    ///
    /// # Errors
    /// [`EnvError::InvalidConfig`] when the observation lacks a component it needs (a
    /// Pick-Up environment, or `obs_mode = "state"`).
    pub fn new(names: &[&str], action_high: &[f64], settings: SpiralSettings) -> Result<Self> {
        let find = |n: &str| {
            names
                .iter()
                .position(|x| *x == n)
                .ok_or_else(|| EnvError::InvalidConfig {
                    field: "control.obs_mode".into(),
                    value: format!("an observation without {n}"),
                    expected: "the spiral search needs PegInHoleControl with obs_mode = \"state+ft\"".into(),
                })
        };
        Ok(Self {
            settings,
            max_step_m: action_high[0],
            max_step_rad: action_high[3],
            hole: find("hole_x_m")?,
            bottle: find("bottle_x_m")?,
            fz: find("ft_fz_n")?,
            elapsed: find("elapsed_fraction")?,
            phase: Phase::Descend,
            theta: 0.0,
            offset: (0.0, 0.0),
            target_z: 0.0,
            contact_z: 0.0,
            baseline_fz: 0.0,
        })
    }

    fn pose(obs: &[f64], at: usize) -> Iso {
        Iso::new(
            Vec3::new(obs[at], obs[at + 1], obs[at + 2]),
            Vec3::new(obs[at + 3], obs[at + 4], obs[at + 5]),
        )
    }

    /// The next normalized action for observation `obs` (a new episode starts when its elapsed
    /// fraction is 0).
    pub fn act(&mut self, obs: &[f64]) -> [f64; 6] {
        let s = self.settings;
        let hole = Self::pose(obs, self.hole);
        let bottle_in_tcp = Self::pose(obs, self.bottle);
        // Where the bottle's bottom centre is in the perceived hole frame.
        let now = hole.inverse() * bottle_in_tcp;
        let z = now.translation.z;
        let fz = obs[self.fz];
        if obs[self.elapsed] == 0.0 {
            *self = Self {
                phase: Phase::Descend,
                theta: 0.0,
                offset: (0.0, 0.0),
                target_z: z,
                contact_z: 0.0,
                baseline_fz: fz,
                ..self.clone()
            };
        }
        // The upward push of the crate on the bottle raises the reading (which is the bottle's
        // pull on the hand, negative along the TCP's z when it hangs free).
        let contact = fz - self.baseline_fz > s.contact_n;
        match self.phase {
            Phase::Descend if z < -s.depth_m => self.phase = Phase::Hold,
            Phase::Descend if contact => {
                self.contact_z = z;
                self.theta += (s.step_m / (s.pitch_m * self.theta / std::f64::consts::TAU).max(s.step_m)).min(1.0);
                let r = s.pitch_m * self.theta / std::f64::consts::TAU;
                self.offset = (r * self.theta.cos(), r * self.theta.sin());
                self.target_z = self.contact_z + s.lift_m;
                self.phase = Phase::Move;
            }
            Phase::Descend => self.target_z = z - s.descent_m,
            Phase::Move => {
                self.phase = Phase::Descend;
                self.target_z = z - s.descent_m;
            }
            Phase::Hold => self.target_z = z,
        }
        // The bottle's wanted pose in the hole frame: upright, on the search offset.
        let want = Iso::translation(self.offset.0, self.offset.1, self.target_z);
        // The TCP moves so that the bottle goes from `now` to `want` (the hole stays), in the
        // TCP's own frame.
        let step = hole * want * bottle_in_tcp.inverse();
        let (t, r) = (step.translation.vector, step.rotation.scaled_axis());
        let (m, w) = (self.max_step_m, self.max_step_rad);
        [t.x / m, t.y / m, t.z / m, r.x / w, r.y / w, r.z / w].map(|v| v.clamp(-1.0, 1.0))
    }
}
