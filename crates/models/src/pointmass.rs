//! A nonlinear point-mass aircraft with an inner loop that tracks trim
//! commands, and the disturbances of thesis 4.3-4.4 (wind, command delay,
//! maneuver execution error).
//!
//! The thesis flies its guidance on a nonlinear UCAV model in Simulink
//! (section 4.3, Fig. 4-3); this is the stand-in, stated in full:
//!
//! * state: position `x` East and `y` North (ft), altitude `h` (ft), heading
//!   `psi` (deg, counter-clockwise from East, as every horizontal-plane state
//!   in vfguide), airspeed `v` (ft/s), turn rate `r` (deg/s) and flight-path
//!   angle `gamma` (deg);
//! * kinematics: `x' = v cos(gamma) cos(psi) + w_x`, `y' = v cos(gamma) sin(psi) + w_y`,
//!   `h' = v sin(gamma)`, `psi' = r` (`w` the wind, ft/s);
//! * inner loop (the autopilot tracking the trim commands): first-order lags
//!   `v' = (v_c - v) / tau_v`, `r' = ((1 + e) r_c + b - r) / tau_r`,
//!   `gamma' = (gamma_c - gamma) / tau_gamma` on the commands `v_c`, `r_c`,
//!   `gamma_c` issued `delay` s earlier, where `e` and `b` are the maneuver
//!   execution error (scale and bias of the achieved turn rate);
//! * limits: airspeed in `[v_min, v_max]`; turn rate within the coordinated
//!   turn at the bank-angle limit, `|r| <= g tan(phi_max) / v` (rad/s), and
//!   within `turn_rate_range_deg_s` (a failure narrows it: a vehicle that can
//!   no longer turn right has a floor near 0); flight-path angle within
//!   `+-gamma_max`. The commands are clamped to the limits before the lag, so
//!   the lagged states stay inside them.
//!
//! Integrated by classical Runge-Kutta (RK4) with the commands held over a
//! step. Units: ft, ft/s, deg, deg/s, s. No file IO.

use std::collections::VecDeque;

/// Standard gravity, ft/s^2.
pub const G_FT_S2: f64 = 32.174;

/// The aircraft and its inner loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Airframe {
    /// Slowest airspeed, ft/s.
    pub v_min_ft_s: f64,
    /// Fastest airspeed, ft/s.
    pub v_max_ft_s: f64,
    /// Bank-angle limit, deg: turn rate at most `g tan(phi_max) / v`.
    pub bank_limit_deg: f64,
    /// Flight-path angle limit, deg (either way).
    pub gamma_max_deg: f64,
    /// Turn rates the airframe can hold, deg/s (`(min, max)`, counter-clockwise
    /// positive); the bank-angle limit applies as well. A failure narrows it.
    pub turn_rate_range_deg_s: (f64, f64),
    /// Time constant of the airspeed loop, s.
    pub tau_v_s: f64,
    /// Time constant of the turn-rate (bank) loop, s.
    pub tau_r_s: f64,
    /// Time constant of the flight-path angle loop, s.
    pub tau_gamma_s: f64,
}

impl Airframe {
    /// A small UAV flying the lateral automaton (thesis Table A.11: 50 ft/s,
    /// 20 deg/s turns, a 28.5 deg bank): 35-65 ft/s, 35 deg of bank (25.8 deg/s
    /// at 50 ft/s, so a 20 deg/s turn keeps 5.8 deg/s of authority), +-10 deg of
    /// flight-path angle (8.7 ft/s of climb at 50 ft/s), lags of 2 s (speed),
    /// 0.5 s (turn rate) and 1 s (flight-path angle).
    pub const SMALL_UAV: Airframe = Airframe {
        v_min_ft_s: 35.0,
        v_max_ft_s: 65.0,
        bank_limit_deg: 35.0,
        gamma_max_deg: 10.0,
        turn_rate_range_deg_s: (f64::NEG_INFINITY, f64::INFINITY),
        tau_v_s: 2.0,
        tau_r_s: 0.5,
        tau_gamma_s: 1.0,
    };

    /// Largest turn rate at airspeed `v_ft_s` by the bank-angle limit, deg/s.
    pub fn bank_turn_rate_deg_s(&self, v_ft_s: f64) -> f64 {
        (G_FT_S2 * self.bank_limit_deg.to_radians().tan() / v_ft_s.max(1e-9)).to_degrees()
    }

    /// The turn rates this airframe can fly at `v_ft_s`, deg/s: the bank-angle
    /// limit intersected with [`Airframe::turn_rate_range_deg_s`].
    pub fn turn_rate_limits_deg_s(&self, v_ft_s: f64) -> (f64, f64) {
        let b = self.bank_turn_rate_deg_s(v_ft_s);
        let (lo, hi) = self.turn_rate_range_deg_s;
        let (lo, hi) = (lo.max(-b), hi.min(b));
        if lo <= hi {
            (lo, hi)
        } else {
            // an empty range: hold the limit nearest to straight flight
            let z = 0.0_f64.clamp(lo.min(hi), lo.max(hi));
            (z, z)
        }
    }
}

/// The disturbances of thesis 4.3-4.4: what makes open-loop primitive
/// execution drift.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Disturbance {
    /// Constant wind, ft/s: `(East, North)`, the velocity of the air mass.
    pub wind_ft_s: (f64, f64),
    /// Transport delay of every command, s.
    pub command_delay_s: f64,
    /// Maneuver execution error: relative error of the achieved turn rate
    /// (`0.1`: a commanded 20 deg/s turn settles at 22 deg/s).
    pub turn_rate_scale_error: f64,
    /// Maneuver execution error: bias of the achieved turn rate, deg/s.
    pub turn_rate_bias_deg_s: f64,
}

impl Disturbance {
    /// No disturbance.
    pub const NONE: Disturbance = Disturbance {
        wind_ft_s: (0.0, 0.0),
        command_delay_s: 0.0,
        turn_rate_scale_error: 0.0,
        turn_rate_bias_deg_s: 0.0,
    };
}

/// The inner loop's commands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// Airspeed, ft/s.
    pub speed_ft_s: f64,
    /// Turn rate, deg/s (counter-clockwise positive).
    pub turn_rate_deg_s: f64,
    /// Flight-path angle, deg (climb positive).
    pub gamma_deg: f64,
}

/// State of the point mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// East, ft.
    pub x_ft: f64,
    /// North, ft.
    pub y_ft: f64,
    /// Altitude, ft.
    pub h_ft: f64,
    /// Heading, deg, counter-clockwise from East, in `[0, 360)`.
    pub psi_deg: f64,
    /// Airspeed, ft/s.
    pub v_ft_s: f64,
    /// Turn rate, deg/s.
    pub r_deg_s: f64,
    /// Flight-path angle, deg.
    pub gamma_deg: f64,
}

impl State {
    /// Level flight at `(x, y, h)` ft, heading `psi_deg`, airspeed `v_ft_s`, not turning.
    pub fn level(x_ft: f64, y_ft: f64, h_ft: f64, psi_deg: f64, v_ft_s: f64) -> Self {
        Self { x_ft, y_ft, h_ft, psi_deg: psi_deg.rem_euclid(360.0), v_ft_s, r_deg_s: 0.0, gamma_deg: 0.0 }
    }
}

/// The aircraft in its environment: airframe, disturbances, state, time and
/// the commands in transit (the delay line).
#[derive(Debug, Clone)]
pub struct PointMass {
    /// The airframe (a failure changes its limits: [`PointMass::airframe_mut`]).
    airframe: Airframe,
    disturbance: Disturbance,
    state: State,
    t: f64,
    /// Commands issued, with their issue times, oldest first; the front one is in effect.
    pending: VecDeque<(f64, Command)>,
}

impl PointMass {
    /// The aircraft at `state` at time 0, holding its current speed, straight
    /// and level until commanded otherwise.
    pub fn new(airframe: Airframe, disturbance: Disturbance, state: State) -> Self {
        let hold = Command { speed_ft_s: state.v_ft_s, turn_rate_deg_s: 0.0, gamma_deg: 0.0 };
        let mut pending = VecDeque::new();
        pending.push_back((f64::NEG_INFINITY, hold));
        Self { airframe, disturbance, state, t: 0.0, pending }
    }

    /// The state.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The airframe.
    pub fn airframe(&self) -> &Airframe {
        &self.airframe
    }

    /// The airframe, to change its limits (a failure).
    pub fn airframe_mut(&mut self) -> &mut Airframe {
        &mut self.airframe
    }

    /// The disturbances.
    pub fn disturbance(&self) -> &Disturbance {
        &self.disturbance
    }

    /// Ground velocity, ft/s: `(East, North)`.
    pub fn ground_velocity(&self) -> (f64, f64) {
        let s = &self.state;
        let (sn, cs) = s.psi_deg.to_radians().sin_cos();
        let vh = s.v_ft_s * s.gamma_deg.to_radians().cos();
        (vh * cs + self.disturbance.wind_ft_s.0, vh * sn + self.disturbance.wind_ft_s.1)
    }

    /// Course over the ground, deg counter-clockwise from East in `[0, 360)`
    /// (the heading when there is no wind).
    pub fn course_deg(&self) -> f64 {
        let (vx, vy) = self.ground_velocity();
        if vx.hypot(vy) < 1e-9 {
            return self.state.psi_deg;
        }
        vy.atan2(vx).to_degrees().rem_euclid(360.0)
    }

    /// Ground pose `[x ft, y ft, course deg]`: what guidance sees.
    pub fn ground_pose(&self) -> [f64; 3] {
        [self.state.x_ft, self.state.y_ft, self.course_deg()]
    }

    /// Issue `cmd` now; it takes effect [`Disturbance::command_delay_s`] later.
    pub fn command(&mut self, cmd: Command) {
        self.pending.push_back((self.t, cmd));
    }

    /// The command in effect at time `t`: the newest one issued at or before
    /// `t - delay` (a small allowance for rounding of the step times).
    fn in_effect(&mut self, t: f64) -> Command {
        let due = t - self.disturbance.command_delay_s + 1e-9;
        while self.pending.len() > 1 && self.pending[1].0 <= due {
            self.pending.pop_front();
        }
        self.pending[0].1
    }

    /// Advance by `dt_s` s (RK4, the command in effect at the start of the step held).
    pub fn step(&mut self, dt_s: f64) {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return;
        }
        let c = self.in_effect(self.t);
        let a = &self.airframe;
        let d = &self.disturbance;
        // commands clamped to the limits (the turn-rate limit at the commanded speed)
        let v_c = c.speed_ft_s.clamp(a.v_min_ft_s, a.v_max_ft_s);
        let (rlo, rhi) = a.turn_rate_limits_deg_s(v_c);
        let r_c = c.turn_rate_deg_s.clamp(rlo, rhi);
        // the execution error acts on the achieved rate, which the airframe still limits
        let r_target = ((1.0 + d.turn_rate_scale_error) * r_c + d.turn_rate_bias_deg_s).clamp(rlo, rhi);
        let g_c = c.gamma_deg.clamp(-a.gamma_max_deg, a.gamma_max_deg);
        let s0 = self.state;
        let f = |s: &[f64; 7]| -> [f64; 7] {
            // [x, y, h, psi, v, r, gamma]
            let (sp, cp) = s[3].to_radians().sin_cos();
            let (sg, cg) = s[6].to_radians().sin_cos();
            [
                s[4] * cg * cp + d.wind_ft_s.0,
                s[4] * cg * sp + d.wind_ft_s.1,
                s[4] * sg,
                s[5],
                (v_c - s[4]) / a.tau_v_s,
                (r_target - s[5]) / a.tau_r_s,
                (g_c - s[6]) / a.tau_gamma_s,
            ]
        };
        let y = [s0.x_ft, s0.y_ft, s0.h_ft, s0.psi_deg, s0.v_ft_s, s0.r_deg_s, s0.gamma_deg];
        let add = |a: &[f64; 7], k: &[f64; 7], h: f64| -> [f64; 7] { std::array::from_fn(|i| a[i] + h * k[i]) };
        let k1 = f(&y);
        let k2 = f(&add(&y, &k1, dt_s / 2.0));
        let k3 = f(&add(&y, &k2, dt_s / 2.0));
        let k4 = f(&add(&y, &k3, dt_s));
        let n: [f64; 7] = std::array::from_fn(|i| y[i] + dt_s / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        self.state = State {
            x_ft: n[0],
            y_ft: n[1],
            h_ft: n[2],
            psi_deg: n[3].rem_euclid(360.0),
            v_ft_s: n[4],
            r_deg_s: n[5],
            gamma_deg: n[6],
        };
        self.t += dt_s;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fly(pm: &mut PointMass, cmd: Command, seconds: f64, dt: f64) {
        pm.command(cmd);
        let n = (seconds / dt).round() as usize;
        for _ in 0..n {
            pm.step(dt);
        }
    }

    #[test]
    fn a_held_turn_settles_on_the_commanded_rate_and_radius() {
        let mut pm = PointMass::new(Airframe::SMALL_UAV, Disturbance::NONE, State::level(0.0, 0.0, 1000.0, 0.0, 50.0));
        let cmd = Command { speed_ft_s: 50.0, turn_rate_deg_s: 20.0, gamma_deg: 0.0 };
        fly(&mut pm, cmd, 10.0, 0.05);
        assert!((pm.state().r_deg_s - 20.0).abs() < 1e-3, "{:?}", pm.state());
        // one more full turn (18 s) returns to the same point, and the turn's centre is R to the left
        let p0 = (pm.state().x_ft, pm.state().y_ft);
        fly(&mut pm, cmd, 18.0, 0.05);
        let p1 = (pm.state().x_ft, pm.state().y_ft);
        assert!((p1.0 - p0.0).hypot(p1.1 - p0.1) < 0.5, "{p0:?} -> {p1:?}");
        assert!((pm.state().h_ft - 1000.0).abs() < 1e-9);
    }

    #[test]
    fn wind_carries_the_vehicle_and_sets_the_course() {
        let dist = Disturbance { wind_ft_s: (0.0, 10.0), ..Disturbance::NONE };
        let mut pm = PointMass::new(Airframe::SMALL_UAV, dist, State::level(0.0, 0.0, 0.0, 0.0, 50.0));
        fly(&mut pm, Command { speed_ft_s: 50.0, turn_rate_deg_s: 0.0, gamma_deg: 0.0 }, 10.0, 0.1);
        assert!((pm.state().x_ft - 500.0).abs() < 1e-6 && (pm.state().y_ft - 100.0).abs() < 1e-6, "{:?}", pm.state());
        assert!((pm.course_deg() - (10.0_f64).atan2(50.0).to_degrees()).abs() < 1e-9);
        assert_eq!(pm.ground_pose()[2], pm.course_deg());
    }

    #[test]
    fn commands_take_effect_after_the_delay() {
        let dist = Disturbance { command_delay_s: 0.5, ..Disturbance::NONE };
        let mut pm = PointMass::new(Airframe::SMALL_UAV, dist, State::level(0.0, 0.0, 0.0, 0.0, 50.0));
        pm.command(Command { speed_ft_s: 50.0, turn_rate_deg_s: 20.0, gamma_deg: 0.0 });
        for _ in 0..5 {
            pm.step(0.1);
        }
        assert_eq!(pm.state().r_deg_s, 0.0, "nothing before the delay");
        pm.step(0.1);
        assert!(pm.state().r_deg_s > 0.0);
    }

    #[test]
    fn limits_clamp_turn_rate_climb_and_speed() {
        let mut a = Airframe::SMALL_UAV;
        let dist = Disturbance { turn_rate_scale_error: 0.5, ..Disturbance::NONE };
        let mut pm = PointMass::new(a, dist, State::level(0.0, 0.0, 0.0, 0.0, 50.0));
        fly(&mut pm, Command { speed_ft_s: 200.0, turn_rate_deg_s: 90.0, gamma_deg: 45.0 }, 30.0, 0.05);
        let s = *pm.state();
        assert!((s.v_ft_s - 65.0).abs() < 0.01, "{s:?}");
        assert!((s.gamma_deg - 10.0).abs() < 1e-6, "{s:?}");
        let bank = a.bank_turn_rate_deg_s(65.0);
        assert!(s.r_deg_s <= bank + 1e-9 && s.r_deg_s > bank - 0.01, "{s:?} vs {bank}");
        // a failure that leaves no right turn: a right-turn command ends near straight flight
        a.turn_rate_range_deg_s = (-1.0, f64::INFINITY);
        *pm.airframe_mut() = a;
        fly(&mut pm, Command { speed_ft_s: 50.0, turn_rate_deg_s: -20.0, gamma_deg: 0.0 }, 10.0, 0.05);
        assert!((pm.state().r_deg_s + 1.0).abs() < 0.01, "{:?}", pm.state());
        assert!((a.bank_turn_rate_deg_s(50.0) - 25.82).abs() < 0.01);
    }

    #[test]
    fn the_execution_error_scales_and_biases_the_turn_rate() {
        let dist = Disturbance { turn_rate_scale_error: 0.1, turn_rate_bias_deg_s: -0.5, ..Disturbance::NONE };
        let mut pm = PointMass::new(Airframe::SMALL_UAV, dist, State::level(0.0, 0.0, 0.0, 0.0, 50.0));
        fly(&mut pm, Command { speed_ft_s: 50.0, turn_rate_deg_s: 20.0, gamma_deg: 0.0 }, 10.0, 0.05);
        assert!((pm.state().r_deg_s - 21.5).abs() < 1e-3, "{:?}", pm.state());
    }
}
