//! Feedback around trim trajectories and replanning (thesis 4.3-4.4), for
//! horizontal-plane automata flown on a plant that does not follow the
//! automaton exactly (wind, command delay, maneuver execution error).
//!
//! The guidance law (Eq. 2.2) plans in the automaton: a run of
//! [`crate::law::simulate`] from the vehicle's pose relative to the goal is a
//! sequence of trim segments (coasting in a trim; the lateral automata's
//! switches take no time), the *reference*. Flying it open loop (the trim's
//! turn rate and speed commanded for the planned durations) lets the errors
//! "build up" (thesis 4.3). Two remedies, both here:
//!
//! * **feedback around the trim trajectory** (thesis 4.4, [`track`]): compare
//!   the vehicle's pose with the reference pose at the same time and correct
//!   the trim's commands proportionally, within a limited authority: turn rate
//!   `r = r_trim - clamp(k_psi e_psi + k_y e_cross)`, airspeed
//!   `v = v_trim - clamp(k_x e_along)`;
//! * **replanning** from the measured pose ([`fly_leg`]): every `replan_s` s
//!   (thesis 4.3: "we increased the frequency at which the guidance system
//!   calculated the vehicle's trajectory"), or only when the vehicle is off the
//!   reference by more than a threshold (thesis 4.4: small errors are the
//!   feedback's, large ones are replanned).
//!
//! A leg ends when the vehicle crosses the goal's *gate*, the line through the
//! goal position perpendicular to the goal heading, in that heading's
//! direction, within a half width ([`LegSettings::gate_half_width_ft`]); the
//! position error of the leg is the distance from the goal position where it
//! crosses (the cross-track miss). Poses are `[x ft, y ft, psi deg]`, headings
//! counter-clockwise from +x; the goal frame is the one [`crate::coord::relative`]
//! defines (the state of a horizontal-plane value function).

use automaton::{Automaton, Kinematics};

use crate::coord::relative;
use crate::law::Run;
use crate::ma::{coast, COAST};

/// Why a run cannot be a reference.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrackingError {
    /// Only horizontal-plane automata are tracked here.
    #[error("automaton `{0}` is not a horizontal-plane automaton; trim tracking needs poses (x, y, psi)")]
    NotHorizontal(String),
    /// A maneuver that takes time has no trim trajectory to track.
    #[error("the run takes a maneuver of {0} s at t = {1} s; only coasting and zero-time switches can be tracked")]
    TimedManeuver(f64, f64),
    /// The run has no sample.
    #[error("the run has no sample to start a reference from")]
    Empty,
}

/// One trim segment of a reference.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment {
    t0: f64,
    mode: usize,
    s0: [f64; 3],
}

/// A reference trajectory: the trim segments of a planned run, in absolute
/// time, in the goal frame; past its end it continues in its last trim.
#[derive(Debug, Clone, PartialEq)]
pub struct Reference<'a> {
    automaton: &'a Automaton,
    segments: Vec<Segment>,
    end_t: f64,
}

impl<'a> Reference<'a> {
    /// The reference of `run` (planned over `automaton`, times from 0) started
    /// at absolute time `t0`, s.
    ///
    /// # Errors
    /// [`TrackingError`] for an automaton that is not horizontal-plane, a
    /// maneuver that takes time, or an empty run.
    pub fn from_run(automaton: &'a Automaton, run: &Run, t0: f64) -> Result<Self, TrackingError> {
        if automaton.kinematics() != Kinematics::HorizontalPlane {
            return Err(TrackingError::NotHorizontal(automaton.name().into()));
        }
        let last = run.samples.last().ok_or(TrackingError::Empty)?;
        let mut segments = Vec::new();
        for w in run.samples.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            let dt = b.t - a.t;
            if dt <= 0.0 {
                continue; // a switch: no time, no trajectory
            }
            if a.label != COAST {
                return Err(TrackingError::TimedManeuver(dt, a.t));
            }
            segments.push(Segment { t0: t0 + a.t, mode: a.mode, s0: [a.state[0], a.state[1], a.state[2]] });
        }
        // past the end: the last trim, from the last state
        segments.push(Segment { t0: t0 + last.t, mode: last.mode, s0: [last.state[0], last.state[1], last.state[2]] });
        Ok(Self { automaton, segments, end_t: t0 + last.t })
    }

    /// Absolute time at which the plan ends (the planned arrival), s.
    pub fn end_time(&self) -> f64 {
        self.end_t
    }

    fn segment(&self, t: f64) -> &Segment {
        let k = self.segments.partition_point(|s| s.t0 <= t);
        &self.segments[k.saturating_sub(1)]
    }

    /// The trim (mode index) the reference is in at time `t`.
    pub fn mode_at(&self, t: f64) -> usize {
        self.segment(t).mode
    }

    /// The reference pose at time `t` (goal frame).
    pub fn pose(&self, t: f64) -> [f64; 3] {
        let g = self.segment(t);
        let trim = &self.automaton.trims()[g.mode];
        let mut out = [0.0; 3];
        coast(Kinematics::HorizontalPlane, trim, &g.s0, (t - g.t0).max(0.0), &mut out);
        out[2] = out[2].rem_euclid(360.0);
        out
    }
}

/// Gains and authority of the feedback around the trim trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingGains {
    /// Turn rate per ft of cross-track error, deg/s per ft.
    pub cross_deg_s_per_ft: f64,
    /// Turn rate per deg of heading error, 1/s.
    pub heading_per_s: f64,
    /// Airspeed per ft of along-track error, ft/s per ft.
    pub along_per_s: f64,
    /// Largest turn-rate correction, deg/s.
    pub max_turn_correction_deg_s: f64,
    /// Largest airspeed correction, ft/s.
    pub max_speed_correction_ft_s: f64,
}

impl TrackingGains {
    /// Gains for the 50 ft/s lateral automaton: the cross-track loop
    /// `e_y'' = -k_psi e_y' - k_y v e_y` at a natural frequency of 0.3 rad/s
    /// with damping 0.8 (`k_psi = 0.48 /s`, `k_y = 0.09 / 50 rad/s per ft`),
    /// the along-track error removed at 0.2 /s; at most 5 deg/s of turn rate
    /// (the authority the 20 deg/s trims leave below a 35 deg bank limit) and
    /// 10 ft/s of airspeed.
    pub const LATERAL_50FT_S: TrackingGains = TrackingGains {
        cross_deg_s_per_ft: 0.0018 * 57.295_779_513_082_32,
        heading_per_s: 0.48,
        along_per_s: 0.2,
        max_turn_correction_deg_s: 5.0,
        max_speed_correction_ft_s: 10.0,
    };
}

/// A command to the inner loop: the trim's speed and turn rate, corrected.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrimCommand {
    /// The trim (mode index) being flown.
    pub mode: usize,
    /// Airspeed, ft/s.
    pub speed_ft_s: f64,
    /// Turn rate, deg/s (counter-clockwise positive).
    pub turn_rate_deg_s: f64,
}

/// Errors of `pose` from `reference` (both in the same frame): along track
/// (ft, ahead positive), cross track (ft, left positive), heading (deg in
/// `[-180, 180)`, left positive).
pub fn errors(pose: &[f64; 3], reference: &[f64; 3]) -> (f64, f64, f64) {
    let (dx, dy) = (pose[0] - reference[0], pose[1] - reference[1]);
    let (s, c) = reference[2].to_radians().sin_cos();
    let e_psi = (pose[2] - reference[2] + 180.0).rem_euclid(360.0) - 180.0;
    (c * dx + s * dy, -s * dx + c * dy, e_psi)
}

/// The command at time `t` for a vehicle at `pose` (goal frame): the trim of
/// `reference` at `t`, corrected by `gains` (thesis 4.4) or not (`None`: open
/// loop).
pub fn track(reference: &Reference<'_>, t: f64, pose: &[f64; 3], gains: Option<&TrackingGains>) -> TrimCommand {
    let mode = reference.mode_at(t);
    let trim = &reference.automaton.trims()[mode];
    let (mut speed, mut turn) = (trim.velocity, trim.turn_rate_deg_s);
    if let Some(k) = gains {
        let (along, cross, e_psi) = errors(pose, &reference.pose(t));
        let dr = (k.heading_per_s * e_psi + k.cross_deg_s_per_ft * cross)
            .clamp(-k.max_turn_correction_deg_s, k.max_turn_correction_deg_s);
        let dv = (k.along_per_s * along).clamp(-k.max_speed_correction_ft_s, k.max_speed_correction_ft_s);
        turn -= dr;
        speed -= dv;
    }
    TrimCommand { mode, speed_ft_s: speed, turn_rate_deg_s: turn }
}

/// Longitudinal feedback on altitude (thesis 4.3: "a simple feedback control
/// law with limited control authority to command the longitudinal axis"):
/// flight-path angle `k (h_target - h)` deg, clamped to `+-gamma_max_deg`.
pub fn altitude_command(h_ft: f64, target_ft: f64, k_deg_per_ft: f64, gamma_max_deg: f64) -> f64 {
    (k_deg_per_ft * (target_ft - h_ft)).clamp(-gamma_max_deg, gamma_max_deg)
}

/// Full turns to fly before heading for a waypoint so that an altitude change
/// of `dh_ft` at `climb_rate_ft_s` fits in the time to go (`time_to_go_s`,
/// the value function's estimate, plus the turns): the spiral of thesis 4.3
/// (Fig. 4-3: "a spiral pattern to gain altitude over short distances").
/// `turn_s` is the time of one full turn. 0 when the climb fits.
pub fn orbits_for_climb(dh_ft: f64, climb_rate_ft_s: f64, time_to_go_s: f64, turn_s: f64) -> usize {
    if !(climb_rate_ft_s > 0.0 && turn_s > 0.0 && time_to_go_s.is_finite()) {
        return 0;
    }
    let short = dh_ft.abs() / climb_rate_ft_s - time_to_go_s;
    if short <= 0.0 {
        0
    } else {
        (short / turn_s).ceil() as usize
    }
}

/// The vehicle flown by [`fly_leg`]: it takes trim commands and reports its
/// ground pose (`[x ft, y ft, course deg]`, in the frame of the goal poses).
pub trait Plant {
    /// Ground pose: position and course over the ground.
    fn pose(&self) -> [f64; 3];
    /// Issue `cmd` and advance the plant by `dt_s` s.
    fn apply(&mut self, cmd: &TrimCommand, dt_s: f64);
}

/// Settings of [`fly_leg`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegSettings {
    /// Integration and command step, s.
    pub dt_s: f64,
    /// Plan again from the measured pose this often, s (`None`: plan once at
    /// the start of the leg, and again only when the plan has ended).
    pub replan_s: Option<f64>,
    /// Plan again when the vehicle is farther than this from the reference:
    /// `(position ft, heading deg)` (thesis 4.4: feedback corrects small errors
    /// "without replanning"; "for large heading and position errors, the system
    /// can replan the vehicle's trajectory from the new position"). `None`: never.
    pub replan_error: Option<(f64, f64)>,
    /// The finishing region of thesis 4.4 ("the planner can calculate a
    /// reference trajectory ... to a finishing region by which the vehicle can
    /// use the feedback commands to reach the goal"): `(depth ft, half width ft,
    /// heading deg)`, the box up to `depth` before the gate, within `half width`
    /// of the goal's axis and `heading` of its heading. Inside it guidance stops
    /// planning and tracks the goal's axis in a straight trim. `None`: plan to
    /// the goal all the way.
    pub final_region: Option<(f64, f64, f64)>,
    /// Plan again when the plan has ended and the gate is not crossed
    /// (`false`: fly on in the last trim, the open-loop execution of one plan).
    pub replan_at_end: bool,
    /// Feedback around the trim trajectory (`None`: the trims' commands alone).
    pub gains: Option<TrackingGains>,
    /// Half width of the gate, ft: a crossing farther from the goal does not count.
    pub gate_half_width_ft: f64,
    /// Largest heading error at the gate, deg.
    pub gate_heading_deg: f64,
}

impl LegSettings {
    /// Open-loop execution of one plan: no feedback, no replanning, no
    /// finishing region; commands every `dt_s` s, a gate `gate_half_width_ft`
    /// ft either side of the goal taking headings within `gate_heading_deg` deg.
    pub fn open_loop(dt_s: f64, gate_half_width_ft: f64, gate_heading_deg: f64) -> Self {
        Self {
            dt_s,
            replan_s: None,
            replan_error: None,
            final_region: None,
            replan_at_end: false,
            gains: None,
            gate_half_width_ft,
            gate_heading_deg,
        }
    }
}

/// How a leg ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LegEnd {
    /// The gate was crossed.
    Passed {
        /// Time of the crossing, s.
        t_s: f64,
        /// Distance from the goal position at the crossing, ft.
        error_ft: f64,
        /// Heading error at the crossing, deg.
        heading_error_deg: f64,
    },
    /// The time budget ran out first.
    TimeLimit,
}

/// One recorded point of a leg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackPoint {
    /// Time, s.
    pub t: f64,
    /// The vehicle's ground pose.
    pub pose: [f64; 3],
    /// The reference pose in the same frame.
    pub reference: [f64; 3],
    /// The trim flown.
    pub mode: usize,
}

/// A flown leg.
#[derive(Debug, Clone, PartialEq)]
pub struct LegRun {
    /// How it ended.
    pub end: LegEnd,
    /// The track, every `record_s` s.
    pub track: Vec<TrackPoint>,
    /// Plans computed.
    pub plans: usize,
    /// The trim flown at the end.
    pub final_mode: usize,
    /// Time at the end, s.
    pub t_end: f64,
}

impl LegRun {
    /// The position error at the gate, ft (`None`: not crossed).
    pub fn error_ft(&self) -> Option<f64> {
        match self.end {
            LegEnd::Passed { error_ft, .. } => Some(error_ft),
            LegEnd::TimeLimit => None,
        }
    }
}

/// The absolute pose of `rel`, a pose relative to `goal` in its frame (the
/// inverse of [`crate::coord::relative`]).
pub fn absolute(rel: &[f64; 3], goal: &[f64; 3]) -> [f64; 3] {
    let (s, c) = goal[2].to_radians().sin_cos();
    [goal[0] + c * rel[0] - s * rel[1], goal[1] + s * rel[0] + c * rel[1], (rel[2] + goal[2]).rem_euclid(360.0)]
}

/// Fly `plant` to the gate of `goal` (an absolute pose) from time `t0_s`
/// until `t_max_s`: `plan(mode, relative pose, t)` is the guidance law's run
/// over `automaton` from the vehicle's pose relative to the goal
/// ([`crate::coord::relative`]) in the trim it flies; the run is tracked as a
/// [`Reference`] with `settings.gains` and planned again every
/// `settings.replan_s`, when the vehicle is off the reference by more than
/// `settings.replan_error`, and when the plan has ended
/// (`settings.replan_at_end`). The track is recorded every `record_s` s.
///
/// # Errors
/// [`TrackingError`] when a plan cannot be a reference.
#[allow(clippy::too_many_arguments)]
pub fn fly_leg<P, F>(
    automaton: &Automaton,
    goal: &[f64; 3],
    plant: &mut P,
    mode0: usize,
    mut plan: F,
    settings: &LegSettings,
    (t0_s, t_max_s): (f64, f64),
    record_s: f64,
) -> Result<LegRun, TrackingError>
where
    P: Plant + ?Sized,
    F: FnMut(usize, &[f64; 3], f64) -> Run,
{
    let dt = settings.dt_s;
    let mut t = t0_s;
    let mut rel = relative(plant.pose(), *goal);
    let mut reference: Option<Reference<'_>> = None;
    let mut planned_at = f64::NEG_INFINITY;
    let mut mode = mode0;
    let mut plans = 0;
    let mut points = Vec::new();
    let mut next_record = t;
    let mut finishing = false;
    let straight = automaton.trims().iter().position(|q| q.turn_rate_deg_s == 0.0);
    loop {
        if let (Some((depth, half, deg)), Some(q)) = (settings.final_region, straight) {
            let e_psi = crate::capture::heading_error_deg(rel[2]);
            let inside = |k: f64| rel[0] < 0.0 && rel[0] >= -k * depth && rel[1].abs() <= k * half && e_psi <= k * deg;
            if !finishing && inside(1.0) {
                // the goal's axis, in the straight trim, from abeam the vehicle
                reference = Some(Reference::from_run(automaton, &axis_run(q, rel[0]), t)?);
                finishing = true;
            } else if finishing && !inside(2.0) {
                // blown out of the region (twice its size): plan again
                finishing = false;
                reference = None;
            }
        }
        let due = match (&reference, settings.replan_s) {
            _ if finishing => false,
            (None, _) => true,
            (Some(r), every) => {
                let off = settings.replan_error.is_some_and(|(ft, deg)| {
                    let (along, cross, e_psi) = errors(&rel, &r.pose(t));
                    along.hypot(cross) > ft || e_psi.abs() > deg
                });
                off || every.is_some_and(|p| t >= planned_at + p - 1e-9)
                    || (settings.replan_at_end && t >= r.end_time())
            }
        };
        if due {
            let run = plan(mode, &rel, t);
            reference = Some(Reference::from_run(automaton, &run, t)?);
            planned_at = t;
            plans += 1;
        }
        let r = reference.as_ref().expect("planned above");
        let cmd = track(r, t, &rel, settings.gains.as_ref());
        mode = cmd.mode;
        if t >= next_record - 1e-9 {
            points.push(TrackPoint { t, pose: plant.pose(), reference: absolute(&r.pose(t), goal), mode });
            next_record = t + record_s;
        }
        if t >= t_max_s {
            return Ok(LegRun { end: LegEnd::TimeLimit, track: points, plans, final_mode: mode, t_end: t });
        }
        plant.apply(&cmd, dt);
        t += dt;
        let next = relative(plant.pose(), *goal);
        if rel[0] < 0.0 && next[0] >= 0.0 {
            // the crossing, by linear interpolation along the step
            let f = -rel[0] / (next[0] - rel[0]);
            let y = rel[1] + f * (next[1] - rel[1]);
            let e_psi = crate::capture::heading_error_deg(next[2]);
            if y.abs() <= settings.gate_half_width_ft && e_psi <= settings.gate_heading_deg {
                let pose = plant.pose();
                points.push(TrackPoint { t, pose, reference: absolute(&r.pose(t), goal), mode });
                let end = LegEnd::Passed { t_s: t - dt + f * dt, error_ft: y.abs(), heading_error_deg: e_psi };
                return Ok(LegRun { end, track: points, plans, final_mode: mode, t_end: t });
            }
        }
        rel = next;
    }
}

/// The goal's axis from `x` ft (negative: before the goal) on, in trim `mode`: a run of one
/// sample, which a [`Reference`] continues in that trim.
fn axis_run(mode: usize, x: f64) -> Run {
    let start = crate::law::Sample { t: 0.0, mode, state: vec![x, 0.0, 0.0], label: dp::NO_ACTION };
    Run { outcome: crate::law::Outcome::Reached, time: 0.0, cost: 0.0, decisions: 0, samples: vec![start] }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::law::{Outcome, Sample};
    use automaton::{ManeuverModel, Trim};
    use dp::NO_ACTION;

    fn turning(id: u32, v: f64, r: f64) -> Trim {
        Trim { turn_rate_deg_s: r, ..Trim::new(id, v) }
    }

    fn lateral() -> Automaton {
        let trims = vec![turning(1, 50.0, 20.0), Trim::new(2, 50.0), turning(3, 50.0, -20.0)];
        Automaton::fully_connected("lat", Kinematics::HorizontalPlane, ManeuverModel::Instantaneous, trims).unwrap()
    }

    fn sample(t: f64, mode: usize, s: [f64; 3], label: u32) -> Sample {
        Sample { t, mode, state: s.to_vec(), label }
    }

    /// Straight 10 s from (-1000, 0), switch to the left turn, 4.5 s of it, end.
    fn run() -> Run {
        let mut mid = [0.0; 3];
        coast(Kinematics::HorizontalPlane, &Trim::new(2, 50.0), &[-1000.0, 0.0, 0.0], 10.0, &mut mid);
        let mut end = [0.0; 3];
        coast(Kinematics::HorizontalPlane, &turning(1, 50.0, 20.0), &mid, 4.5, &mut end);
        Run {
            outcome: Outcome::Reached,
            time: 14.5,
            cost: 14.5,
            decisions: 3,
            samples: vec![
                sample(0.0, 1, [-1000.0, 0.0, 0.0], COAST),
                sample(10.0, 1, mid, crate::ma::maneuver_label(0)),
                sample(10.0, 0, mid, COAST),
                sample(14.5, 0, end, NO_ACTION),
            ],
        }
    }

    #[test]
    fn a_reference_follows_the_planned_trims_and_continues_in_the_last() {
        let a = lateral();
        let r = Reference::from_run(&a, &run(), 100.0).unwrap();
        assert_eq!(r.end_time(), 114.5);
        assert_eq!(r.mode_at(105.0), 1);
        assert_eq!(r.mode_at(110.0), 0);
        let p = r.pose(105.0);
        assert!((p[0] + 750.0).abs() < 1e-9 && p[1].abs() < 1e-9 && p[2] == 0.0, "{p:?}");
        assert!((r.pose(114.5)[2] - 90.0).abs() < 1e-9);
        // past the end: still turning left
        assert!((r.pose(119.0)[2] - 180.0).abs() < 1e-9);
        let mut timed = run();
        timed.samples[1].t = 9.0;
        timed.samples[1].label = crate::ma::maneuver_label(0);
        timed.samples[0].label = crate::ma::maneuver_label(1);
        assert!(matches!(Reference::from_run(&a, &timed, 0.0), Err(TrackingError::TimedManeuver(..))));
    }

    #[test]
    fn feedback_turns_towards_the_reference_within_its_authority() {
        let a = lateral();
        let r = Reference::from_run(&a, &run(), 0.0).unwrap();
        let k = TrackingGains::LATERAL_50FT_S;
        let on = r.pose(5.0);
        assert_eq!(track(&r, 5.0, &on, Some(&k)), TrimCommand { mode: 1, speed_ft_s: 50.0, turn_rate_deg_s: 0.0 });
        // 10 ft left of the reference: turn right; 1000 ft left: at most the authority
        let left = [on[0], on[1] + 10.0, 0.0];
        let c = track(&r, 5.0, &left, Some(&k));
        assert!(c.turn_rate_deg_s < 0.0 && c.turn_rate_deg_s > -5.0, "{c:?}");
        let far = [on[0], on[1] + 1000.0, 0.0];
        assert_eq!(track(&r, 5.0, &far, Some(&k)).turn_rate_deg_s, -5.0);
        // behind the reference: faster; open loop: the trim alone
        let behind = [on[0] - 20.0, on[1], 0.0];
        assert!((track(&r, 5.0, &behind, Some(&k)).speed_ft_s - 54.0).abs() < 1e-9);
        assert_eq!(track(&r, 5.0, &far, None).turn_rate_deg_s, 0.0);
        assert_eq!(track(&r, 12.0, &far, None).turn_rate_deg_s, 20.0);
    }

    #[test]
    fn errors_are_in_the_reference_frame() {
        let (al, cr, ps) = errors(&[1.0, 2.0, 350.0], &[0.0, 0.0, 90.0]);
        assert!((al - 2.0).abs() < 1e-12 && (cr + 1.0).abs() < 1e-12 && (ps + 100.0).abs() < 1e-12, "{al} {cr} {ps}");
        let g = [300.0, -200.0, 135.0];
        let v = [10.0, 20.0, 30.0];
        let back = absolute(&relative(v, g), &g);
        assert!(back.iter().zip(v).all(|(a, b)| (a - b).abs() < 1e-9), "{back:?}");
    }

    #[test]
    fn climbs_and_spirals() {
        assert_eq!(altitude_command(1000.0, 1400.0, 0.1, 10.0), 10.0);
        assert_eq!(altitude_command(1000.0, 1020.0, 0.1, 10.0), 2.0);
        assert_eq!(altitude_command(1000.0, 0.0, 0.1, 10.0), -10.0);
        // 400 ft at 8 ft/s is 50 s: with 30 s to go, two 18 s turns make up the 20 s
        assert_eq!(orbits_for_climb(400.0, 8.0, 30.0, 18.0), 2);
        assert_eq!(orbits_for_climb(-400.0, 8.0, 33.0, 18.0), 1);
        assert_eq!(orbits_for_climb(400.0, 8.0, 50.0, 18.0), 0);
        assert_eq!(orbits_for_climb(400.0, 8.0, f64::INFINITY, 18.0), 0);
    }

    /// A perfect Dubins vehicle in a wind: it flies the commanded turn rate and airspeed
    /// exactly and reports its course over the ground.
    struct Ideal {
        x: f64,
        y: f64,
        heading: f64,
        wind: (f64, f64),
        speed: f64,
    }

    impl Ideal {
        fn new(wind: (f64, f64)) -> Self {
            Self { x: 0.0, y: 0.0, heading: 0.0, wind, speed: 50.0 }
        }
    }

    impl Plant for Ideal {
        fn pose(&self) -> [f64; 3] {
            let (s, c) = self.heading.to_radians().sin_cos();
            let (vx, vy) = (self.speed * c + self.wind.0, self.speed * s + self.wind.1);
            [self.x, self.y, vy.atan2(vx).to_degrees().rem_euclid(360.0)]
        }
        fn apply(&mut self, cmd: &TrimCommand, dt: f64) {
            let t = turning(1, cmd.speed_ft_s, cmd.turn_rate_deg_s);
            let mut out = [0.0; 3];
            coast(Kinematics::HorizontalPlane, &t, &[self.x, self.y, self.heading], dt, &mut out);
            (self.x, self.y, self.heading) = (out[0] + self.wind.0 * dt, out[1] + self.wind.1 * dt, out[2]);
            self.speed = cmd.speed_ft_s;
        }
    }

    #[test]
    fn a_leg_ends_at_the_gate_with_the_cross_track_miss() {
        let a = lateral();
        // straight along the goal's axis, heading +x (a plan from the abeam point)
        let plan = |m: usize, s: &[f64; 3], _t: f64| Run {
            outcome: Outcome::Reached,
            time: -s[0] / 50.0,
            cost: 0.0,
            decisions: 1,
            samples: vec![sample(0.0, m, [s[0], 0.0, 0.0], COAST), sample(-s[0] / 50.0, m, [0.0; 3], NO_ACTION)],
        };
        let goal = [2000.0, 0.0, 0.0];
        let settings = LegSettings::open_loop(0.05, 200.0, 30.0);
        let mut v = Ideal::new((0.0, 3.0));
        let leg = fly_leg(&a, &goal, &mut v, 1, plan, &settings, (0.0, 60.0), 1.0).unwrap();
        // 40 s of a 3 ft/s crosswind: 120 ft off at the gate, open loop
        let LegEnd::Passed { t_s, error_ft, .. } = leg.end else { panic!("{:?}", leg.end) };
        assert!((t_s - 40.0).abs() < 1e-6 && (error_ft - 120.0).abs() < 1e-6, "{:?}", leg.end);
        assert_eq!(leg.plans, 1);
        // with feedback the crosswind is flown out
        let fb = LegSettings { gains: Some(TrackingGains::LATERAL_50FT_S), ..settings };
        let leg = fly_leg(&a, &goal, &mut Ideal::new((0.0, 3.0)), 1, plan, &fb, (0.0, 60.0), 1.0).unwrap();
        assert!(leg.error_ft().unwrap() < 1.0, "{:?}", leg.end);
        // a gate missed by more than its half width: the time limit
        let leg = fly_leg(&a, &goal, &mut Ideal::new((0.0, 10.0)), 1, plan, &settings, (0.0, 60.0), 1.0).unwrap();
        assert_eq!(leg.end, LegEnd::TimeLimit);
        assert!(leg.track.len() >= 60);
    }
}
