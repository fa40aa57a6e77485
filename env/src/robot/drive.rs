//! The arm in the world: a UR5 whose links are kinematic capsules, driven through the
//! differential IK so that its TCP follows the poses an episode commands.
//!
//! Each physics step, [`ArmDrive::track`] solves one QP step ([`DiffIk::step`]) from the
//! current joints towards the commanded TCP pose at the step's end, moves the links to the
//! result and hands back the TCP pose that the arm really reaches: that, not the command, is
//! where the gripper goes. A step the IK cannot make within its residual thresholds (a joint at
//! its position or speed limit, the pose out of reach) ends the arm's motion: it stays where the
//! step left it, and [`ArmReport::unreachable`] says when, how far off and which joint held it.
//!
//! The links touch what is in the world as kinematic bodies do: they push the bottle and the
//! crate, and their contacts with the table (fixed) are found but carry no force. Every first
//! touch of a link and a body is reported ([`ArmReport::link_contacts`]). The links never
//! collide with each other, nor with the bodies the episode names as part of the hand.

use rapier3d::prelude::*;

use super::closed_form::best_closed_form_ik;
use super::ik::{ConvergeOptions, DiffIk, IkError, LimitingJoint};
use super::ur5::{JointVector, N_JOINTS, Ur5};
use crate::math::{Iso, to_pose, to_vector};
use crate::record::{Record, ToRecord};
use crate::sim_world::SimWorld;

/// The collision group of the arm's links: they interact with every group but their own.
const ARM_GROUP: Group = Group::GROUP_32;

/// The links' names, the link that joint `i` moves first: link `i + 1` spans from DH frame `i`'s
/// origin to frame `i + 1`'s.
pub const LINK_NAMES: [&str; N_JOINTS] = ["shoulder", "upper_arm", "forearm", "wrist_1", "wrist_2", "wrist_3"];

/// The links' capsule radii (m), shoulder first. EST: the UR5's joint housings, Ø 90 mm at the
/// shoulder and elbow and Ø 75 mm at the wrists (its datasheet's base is Ø 149 mm), the tubes
/// between them a little thinner.
pub const LINK_RADII_M: [f64; N_JOINTS] = [0.045, 0.045, 0.038, 0.0375, 0.0375, 0.0375];

/// What the arm did over an episode.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ArmReport {
    /// Each joint's largest speed over the episode (rad/s), shoulder pan first.
    pub peak_joint_speed_rad_s: [f64; N_JOINTS],
    /// The largest TCP position residual a step left (m).
    pub max_residual_m: f64,
    /// The largest TCP orientation residual a step left (rad).
    pub max_residual_rad: f64,
    /// The arm could not follow: when and why (`None` when it followed all the way).
    pub unreachable: Option<Unreachable>,
    /// The first touch of each link and body, in time order.
    pub link_contacts: Vec<LinkContact>,
    /// IK steps solved.
    pub ik_steps: u32,
}

/// Where the arm stopped following.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unreachable {
    /// Simulated time of the step it could not make (s); 0 for the start pose.
    pub t_s: f64,
    /// How far the TCP stayed from the command (m).
    pub residual_m: f64,
    /// ... and by what angle (rad).
    pub residual_rad: f64,
    /// The joint whose limit held it back, if one did.
    pub limiting_joint: Option<LimitingJoint>,
}

impl Unreachable {
    /// The limiting joint's name, or `""`.
    pub fn joint_name(&self) -> &'static str {
        self.limiting_joint.map(|l| l.name()).unwrap_or("")
    }
}

/// A link's first touch of a body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkContact {
    /// The link ([`LINK_NAMES`]).
    pub link: &'static str,
    /// The body it touched.
    pub body: RigidBodyHandle,
    /// When (s).
    pub t_s: f64,
}

/// A UR5 in a world (module docs).
#[derive(Debug, Clone)]
pub struct ArmDrive {
    arm: Ur5,
    ik: DiffIk,
    q: JointVector,
    links: [RigidBodyHandle; N_JOINTS],
    colliders: [ColliderHandle; N_JOINTS],
    report: ArmReport,
}

impl ArmDrive {
    /// Puts `arm` into `world` with its TCP at `tcp`: the joints start on the closed-form
    /// solution farthest from a singularity, refined by the QP; the links are added as kinematic
    /// bodies, and the colliders of `hand` (the gripper's bodies) stop colliding with them.
    ///
    /// When `tcp` is out of reach the arm is placed as close as the QP gets it, and the report
    /// says `unreachable` at t = 0: the episode should not move it.
    pub fn start(world: &mut SimWorld, arm: Ur5, ik: DiffIk, tcp: &Iso, hand: &[RigidBodyHandle]) -> Self {
        let posture = JointVector::from_iterator(ik.config().posture_deg.iter().map(|d| d.to_radians()));
        let seed = best_closed_form_ik(&arm, tcp).unwrap_or(posture);
        let (q, unreachable) = match ik.converge(&arm, &seed, tcp, &ConvergeOptions::default()) {
            Ok(s) => (s.q, None),
            Err(e) => unreachable_of(&e, 0.0, seed),
        };
        let frames = arm.frames(&q);
        let dh = arm.dh();
        let groups = InteractionGroups::new(ARM_GROUP, Group::ALL.difference(ARM_GROUP), InteractionTestMode::And);
        let mut links = [RigidBodyHandle::invalid(); N_JOINTS];
        let mut colliders = [ColliderHandle::invalid(); N_JOINTS];
        for i in 0..N_JOINTS {
            let body = world
                .bodies
                .insert(RigidBodyBuilder::kinematic_position_based().pose(to_pose(&frames.links[i + 1])));
            // Frame i's origin in frame i + 1: the inverse of Rz(q) Tz(d) Tx(a) Rx(alpha) applied
            // to the origin, which does not depend on q.
            let (a, d, alpha) = (dh[i].a, dh[i].d, dh[i].alpha);
            let back = crate::math::Vec3::new(-a, -d * alpha.sin(), -d * alpha.cos());
            let capsule = ColliderBuilder::capsule_from_endpoints(
                to_vector(&crate::math::Vec3::zeros()),
                to_vector(&back),
                LINK_RADII_M[i],
            )
            .collision_groups(groups)
            .active_collision_types(ActiveCollisionTypes::default() | ActiveCollisionTypes::KINEMATIC_FIXED);
            colliders[i] = world.colliders.insert_with_parent(capsule, body, &mut world.bodies);
            links[i] = body;
        }
        for &body in hand {
            let handles: Vec<ColliderHandle> = world
                .bodies
                .get(body)
                .map(|b| b.colliders().to_vec())
                .unwrap_or_default();
            for c in handles {
                if let Some(col) = world.colliders.get_mut(c) {
                    let g = col.collision_groups();
                    col.set_collision_groups(g.with_filter(g.filter.difference(ARM_GROUP)));
                }
            }
        }
        Self {
            arm,
            ik,
            q,
            links,
            colliders,
            report: ArmReport {
                unreachable,
                ..ArmReport::default()
            },
        }
    }

    /// [`Self::start`] for a task's optional arm (`robot`: the arm and its IK, `None` without
    /// one).
    pub fn start_optional(
        robot: Option<&(Ur5, DiffIk)>,
        world: &mut SimWorld,
        tcp: &Iso,
        hand: &[RigidBodyHandle],
    ) -> Option<Self> {
        robot.map(|(arm, ik)| Self::start(world, arm.clone(), ik.clone(), tcp, hand))
    }

    /// The TCP where the arm has it now.
    pub fn tcp(&self) -> Iso {
        self.arm.tcp_pose(&self.q)
    }

    /// The joints now (rad).
    pub fn joints(&self) -> &JointVector {
        &self.q
    }

    /// The arm.
    pub fn arm(&self) -> &Ur5 {
        &self.arm
    }

    /// The links' bodies, shoulder first.
    pub fn links(&self) -> &[RigidBodyHandle; N_JOINTS] {
        &self.links
    }

    /// What the arm did so far.
    pub fn report(&self) -> &ArmReport {
        &self.report
    }

    /// Whether the arm has stopped following.
    pub fn stopped_following(&self) -> bool {
        self.report.unreachable.is_some()
    }

    /// One physics step of `dt_s` ending at `t_s`: the IK's step towards `target`, the links
    /// moved to it; returns the TCP pose the arm reaches (the target within the thresholds, or
    /// where the arm stops).
    pub fn track(&mut self, world: &mut SimWorld, target: &Iso, dt_s: f64, t_s: f64) -> Iso {
        if !self.stopped_following() {
            match self.ik.step(&self.arm, &self.q, target, dt_s) {
                Ok(step) => {
                    self.record_step(&step.dq, dt_s, step.residual_m, step.residual_rad);
                    self.q = step.q;
                }
                Err(e) => {
                    let (q, unreachable) = unreachable_of(&e, t_s, self.q);
                    if let IkError::Unreachable {
                        residual_m,
                        residual_rad,
                        ..
                    } = e
                    {
                        self.record_step(&(q - self.q), dt_s, residual_m, residual_rad);
                    }
                    self.q = q;
                    self.report.unreachable = unreachable;
                }
            }
        }
        let frames = self.arm.frames(&self.q);
        for (i, &body) in self.links.iter().enumerate() {
            if let Some(b) = world.bodies.get_mut(body) {
                b.set_next_kinematic_position(to_pose(&frames.links[i + 1]));
            }
        }
        frames.tcp
    }

    fn record_step(&mut self, dq: &JointVector, dt_s: f64, residual_m: f64, residual_rad: f64) {
        let r = &mut self.report;
        for (peak, d) in r.peak_joint_speed_rad_s.iter_mut().zip(dq.iter()) {
            *peak = peak.max(d.abs() / dt_s);
        }
        r.max_residual_m = r.max_residual_m.max(residual_m);
        r.max_residual_rad = r.max_residual_rad.max(residual_rad);
        r.ik_steps += 1;
    }

    /// Notes the links' new touches after the world's step that ended at `t_s`.
    pub fn after_step(&mut self, world: &SimWorld, t_s: f64) {
        for (i, &c) in self.colliders.iter().enumerate() {
            for pair in world.narrow_phase.contact_pairs_with(c) {
                if !pair.has_any_active_contact() {
                    continue;
                }
                let other = if pair.collider1 == c {
                    pair.collider2
                } else {
                    pair.collider1
                };
                let Some(body) = world.colliders.get(other).and_then(|o| o.parent()) else {
                    continue;
                };
                let link = LINK_NAMES[i];
                if !self
                    .report
                    .link_contacts
                    .iter()
                    .any(|l| l.link == link && l.body == body)
                {
                    self.report.link_contacts.push(LinkContact { link, body, t_s });
                }
            }
        }
    }
}

/// The configuration to stay at and the report's entry for an IK error at `t_s` (`at`: the
/// configuration to keep when the error has no closer one).
fn unreachable_of(e: &IkError, t_s: f64, at: JointVector) -> (JointVector, Option<Unreachable>) {
    match e {
        IkError::Unreachable {
            residual_m,
            residual_rad,
            limiting_joint,
            closest,
        } => (
            *closest,
            Some(Unreachable {
                t_s,
                residual_m: *residual_m,
                residual_rad: *residual_rad,
                limiting_joint: *limiting_joint,
            }),
        ),
        // A QP that failed or an input out of range: the arm stays where it is, the command
        // is not followed.
        _ => (
            at,
            Some(Unreachable {
                t_s,
                residual_m: f64::NAN,
                residual_rad: f64::NAN,
                limiting_joint: None,
            }),
        ),
    }
}

/// The bodies a link's touch is reported for ([`ArmOutcome::first_contact`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Touched {
    /// The table.
    Table,
    /// The crate.
    Crate,
    /// The bottle.
    Bottle,
}

/// `"link:body"` for each link and touched body (the record's texts are static).
const CONTACT_NAMES: [[&str; 3]; N_JOINTS] = [
    ["shoulder:table", "shoulder:crate", "shoulder:bottle"],
    ["upper_arm:table", "upper_arm:crate", "upper_arm:bottle"],
    ["forearm:table", "forearm:crate", "forearm:bottle"],
    ["wrist_1:table", "wrist_1:crate", "wrist_1:bottle"],
    ["wrist_2:table", "wrist_2:crate", "wrist_2:bottle"],
    ["wrist_3:table", "wrist_3:crate", "wrist_3:bottle"],
];

/// What an episode reports of its arm (the `arm_*` fields of `info` and the JSON).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmOutcome {
    /// Each joint's largest speed (rad/s), shoulder pan first.
    pub peak_joint_speed_rad_s: [f64; N_JOINTS],
    /// The largest TCP position residual of a step (m).
    pub max_residual_m: f64,
    /// The largest TCP orientation residual of a step (rad).
    pub max_residual_rad: f64,
    /// Where the arm stopped following, if it did.
    pub unreachable: Option<Unreachable>,
    /// The first touch of a link and the table, crate or bottle, as `"link:body"` (`""`: none).
    pub first_contact: &'static str,
    /// Per link, when it first touched the table, crate or bottle (s; -1: never).
    pub link_contact_s: [f64; N_JOINTS],
    /// IK steps solved.
    pub ik_steps: u32,
}

impl ArmOutcome {
    /// The outcome of `report`; `touched` says what a body is (`None`: not reported).
    pub fn of(report: &ArmReport, touched: impl Fn(RigidBodyHandle) -> Option<Touched>) -> Self {
        let mut first_contact = "";
        let mut link_contact_s = [-1.0; N_JOINTS];
        for c in &report.link_contacts {
            let Some(t) = touched(c.body) else {
                continue;
            };
            let k = t as usize;
            let i = LINK_NAMES.iter().position(|&l| l == c.link).expect("a link's name");
            if first_contact.is_empty() {
                first_contact = CONTACT_NAMES[i][k];
            }
            if link_contact_s[i] < 0.0 {
                link_contact_s[i] = c.t_s;
            }
        }
        Self {
            peak_joint_speed_rad_s: report.peak_joint_speed_rad_s,
            max_residual_m: report.max_residual_m,
            max_residual_rad: report.max_residual_rad,
            unreachable: report.unreachable,
            first_contact,
            link_contact_s,
            ik_steps: report.ik_steps,
        }
    }
}

impl ToRecord for ArmOutcome {
    fn write_record(&self, r: &mut Record) {
        let u = self.unreachable;
        r.bool("arm_unreachable", u.is_some())
            .text("arm_limiting_joint", u.map(|u| u.joint_name()).unwrap_or(""))
            .float("arm_unreachable_t_s", u.map_or(-1.0, |u| u.t_s))
            .vector("arm_peak_joint_speed_rad_s", &self.peak_joint_speed_rad_s)
            .float("arm_max_residual_m", self.max_residual_m)
            .float("arm_max_residual_rad", self.max_residual_rad)
            .text("arm_first_contact", self.first_contact)
            .vector("arm_link_contact_s", &self.link_contact_s)
            .int("arm_ik_steps", i64::from(self.ik_steps));
    }
}
