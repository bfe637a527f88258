//! Goal capture along a coasting step in the horizontal plane.
//!
//! A coasting step of a horizontal-plane trim is a straight segment or a
//! circular arc. When the goal set (position within `r` ft of the origin,
//! heading within `h` deg of the goal heading 0) is small next to a grid cell,
//! testing only the end of the step misses most arrivals: a step of 50 ft
//! jumps over a 10 ft goal. [`first_entry`] finds the first time along the
//! step at which the pose is inside the goal set, exactly (closed form for
//! both a line and an arc), so that a DP action or a guidance decision that
//! flies through the goal ends there, at the right time.
//!
//! Conventions: positions in ft, headings in deg counter-clockwise from `+x`,
//! a positive turn rate turns left (the heading increases).

use std::f64::consts::{PI, TAU};

/// A horizontal-plane goal set at the origin, heading 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalSet {
    /// Position tolerance, ft (> 0).
    pub radius_ft: f64,
    /// Heading tolerance, deg (> 0; 180 or more accepts any heading).
    pub heading_deg: f64,
}

impl GoalSet {
    /// Whether `pose = [x, y, psi]` is inside.
    pub fn contains(&self, pose: &[f64]) -> bool {
        let r = self.radius_ft;
        // (the square around the disc first: no square root far from the goal)
        pose[0].abs() <= r
            && pose[1].abs() <= r
            && pose[0].hypot(pose[1]) <= r
            && heading_error_deg(pose[2]) <= self.heading_deg
    }
}

/// Smallest absolute difference of a heading from 0, deg, in `[0, 180]`.
#[inline]
pub(crate) fn heading_error_deg(psi: f64) -> f64 {
    ((psi + 180.0).rem_euclid(360.0) - 180.0).abs()
}

/// Entries sooner than this, s, are the pose itself: a vehicle that the
/// last step left on the boundary of the capture set (which lies a hair
/// inside the goal set) is in the goal already, and a step of this length
/// would not move it (found: a left-turn trim at the goal after the loss of
/// a right turn took 100,000 steps of 1e-14 s there instead of switching to
/// the goal trim). Capture steps are offered, by guidance and the DP alike,
/// only for entries later than this.
pub const CAPTURE_MIN_S: f64 = 1e-9;

/// The first time `t` in `[0, tau]` at which a vehicle coasting from `pose`
/// at `speed` ft/s with `turn_rate_deg_s` is inside `goal`, or `None`.
///
/// Exact: on a line the distance to the origin is a quadratic in `t`; on an
/// arc the set of headings with the position inside the disc is one arc of
/// the circle of headings (the squared distance is `a + b sin(psi + phi)`),
/// which is intersected with the heading window.
pub fn first_entry(goal: GoalSet, pose: &[f64], speed: f64, turn_rate_deg_s: f64, tau: f64) -> Option<f64> {
    first_entry_at(goal, pose, pose[2].to_radians().sin_cos(), speed, turn_rate_deg_s, tau)
}

/// [`first_entry`] with `sin_cos` of the pose's heading given (`pose[2].to_radians().sin_cos()`,
/// which the caller has computed anyway, e.g. to rotate its steps).
pub(crate) fn first_entry_at(
    goal: GoalSet,
    pose: &[f64],
    sin_cos: (f64, f64),
    speed: f64,
    turn_rate_deg_s: f64,
    tau: f64,
) -> Option<f64> {
    if tau.is_nan() || tau < 0.0 || speed < 0.0 {
        return None;
    }
    if goal.contains(pose) {
        return Some(0.0);
    }
    if turn_rate_deg_s == 0.0 {
        return line_entry(goal, pose, sin_cos, speed, tau);
    }
    arc_entry(goal, pose, sin_cos, speed, turn_rate_deg_s, tau)
}

fn line_entry(goal: GoalSet, pose: &[f64], (sn, cs): (f64, f64), speed: f64, tau: f64) -> Option<f64> {
    if speed == 0.0 || heading_error_deg(pose[2]) > goal.heading_deg {
        return None;
    }
    // |p + s u|^2 = r^2 with s the distance flown
    let b = pose[0] * cs + pose[1] * sn;
    let c = pose[0] * pose[0] + pose[1] * pose[1] - goal.radius_ft * goal.radius_ft;
    let disc = b * b - c;
    if disc < 0.0 {
        return None;
    }
    let s = -b - disc.sqrt();
    let t = s / speed;
    (t >= 0.0 && t <= tau).then_some(t)
}

fn arc_entry(
    goal: GoalSet,
    pose: &[f64],
    (sn, cs): (f64, f64),
    speed: f64,
    turn_rate_deg_s: f64,
    tau: f64,
) -> Option<f64> {
    let w = turn_rate_deg_s.to_radians();
    let rs = speed / w; // signed radius: the centre is to the left for w > 0
    let psi0 = pose[2].to_radians();
    let cx = pose[0] - rs * sn;
    let cy = pose[1] + rs * cs;
    let r = goal.radius_ft;
    // the circle never comes within r of the origin: | |c| - R | > r, tested first on squares
    // with a margin (no square root for the many states far from the goal), then exactly
    let (d2, rr) = (cx * cx + cy * cy, rs.abs());
    let (outer, inner) = (rr + r, (rr - r).max(0.0));
    if d2 > outer * outer * (1.0 + 1e-9) || d2 < inner * inner * (1.0 - 1e-9) {
        return None;
    }
    if (cx.hypot(cy) - rr).abs() > r {
        return None;
    }
    // position(psi) = c + rs (sin psi, -cos psi):
    // |p|^2 = |c|^2 + rs^2 + 2 rs (cx sin psi - cy cos psi) = a + b sin(psi + phi)
    let a = cx * cx + cy * cy + rs * rs - r * r;
    let (ka, kb) = (2.0 * rs * cx, -2.0 * rs * cy); // ka sin + kb cos
    let b = ka.hypot(kb);
    let phi = kb.atan2(ka);
    // headings (rad) where the position is inside: sin(psi + phi) <= -a / b
    let inside: (f64, f64) = if b == 0.0 {
        if a <= 0.0 {
            (0.0, TAU)
        } else {
            return None;
        }
    } else {
        let k = -a / b;
        if k >= 1.0 {
            (0.0, TAU)
        } else if k < -1.0 {
            return None;
        } else {
            // sin u <= k for u in [pi - asin k, 2 pi + asin k]
            let s = k.asin();
            (PI - s - phi, PI + 2.0 * s)
        }
    };
    let window: (f64, f64) = if goal.heading_deg >= 180.0 {
        (0.0, TAU)
    } else {
        (-goal.heading_deg.to_radians(), 2.0 * goal.heading_deg.to_radians())
    };
    let mut best = f64::INFINITY;
    for piece in intersect(inside, window) {
        best = best.min(angle_to_arc(psi0, piece, w > 0.0));
    }
    let t = best / w.abs();
    (t <= tau).then_some(t)
}

/// Intersection of two arcs `(start, length)` of the circle, rad: at most two arcs.
fn intersect(a: (f64, f64), b: (f64, f64)) -> Vec<(f64, f64)> {
    if a.1 >= TAU {
        return vec![b];
    }
    if b.1 >= TAU {
        return vec![a];
    }
    let a0 = a.0.rem_euclid(TAU);
    let b0 = b.0.rem_euclid(TAU);
    let mut out = Vec::with_capacity(2);
    for k in [-1.0, 0.0, 1.0] {
        let lo = a0.max(b0 + k * TAU);
        let hi = (a0 + a.1).min(b0 + k * TAU + b.1);
        if hi >= lo {
            out.push((lo, hi - lo));
        }
    }
    out
}

/// Angle (rad, >= 0) turned from heading `psi` until the heading is in
/// `arc`, turning left (`left`) or right.
fn angle_to_arc(psi: f64, arc: (f64, f64), left: bool) -> f64 {
    let into = (psi - arc.0).rem_euclid(TAU);
    if into <= arc.1 {
        return 0.0;
    }
    if left {
        (arc.0 - psi).rem_euclid(TAU)
    } else {
        (psi - (arc.0 + arc.1)).rem_euclid(TAU)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The pose after coasting `t` s (the same motion as `ma::coast`).
    fn fly(pose: [f64; 3], speed: f64, w_deg: f64, t: f64) -> [f64; 3] {
        let psi = pose[2].to_radians();
        if w_deg == 0.0 {
            return [pose[0] + speed * t * psi.cos(), pose[1] + speed * t * psi.sin(), pose[2]];
        }
        let w = w_deg.to_radians();
        let r = speed / w;
        let p2 = psi + w * t;
        [pose[0] + r * (p2.sin() - psi.sin()), pose[1] - r * (p2.cos() - psi.cos()), pose[2] + w_deg * t]
    }

    /// Brute force: the first of `n` samples inside the goal.
    fn sampled(goal: GoalSet, pose: [f64; 3], speed: f64, w: f64, tau: f64, n: usize) -> Option<f64> {
        (0..=n).map(|k| tau * k as f64 / n as f64).find(|&t| goal.contains(&fly(pose, speed, w, t)))
    }

    #[test]
    fn straight_through_the_goal() {
        let g = GoalSet { radius_ft: 10.0, heading_deg: 5.0 };
        // 100 ft west, heading East: enters at 90 ft = 1.8 s
        let t = first_entry(g, &[-100.0, 0.0, 0.0], 50.0, 0.0, 5.0).unwrap();
        assert!((t - 1.8).abs() < 1e-12);
        // too short a step, wrong heading, or passing beside
        assert_eq!(first_entry(g, &[-100.0, 0.0, 0.0], 50.0, 0.0, 1.7), None);
        assert_eq!(first_entry(g, &[-100.0, 0.0, 6.0], 50.0, 0.0, 5.0), None);
        assert_eq!(first_entry(g, &[-100.0, 10.5, 0.0], 50.0, 0.0, 5.0), None);
        // going away
        assert_eq!(first_entry(g, &[100.0, 0.0, 0.0], 50.0, 0.0, 5.0), None);
    }

    #[test]
    fn left_arc_onto_the_goal_pose() {
        // a quarter circle of radius R ending at the origin heading East:
        // start at (-R, R) heading South (-90 deg), turning left
        let w: f64 = 20.0;
        let r = 50.0 / w.to_radians();
        let g = GoalSet { radius_ft: 10.0, heading_deg: 5.0 };
        let t = first_entry(g, &[-r, r, -90.0], 50.0, w, 10.0).unwrap();
        // the heading is inside the window from 85 deg of turn on, the
        // position once the chord to the origin is 10 ft: 2 asin(10 / 2R) before the end
        let want = (90.0 - 2.0 * (10.0 / (2.0 * r)).asin().to_degrees()) / w;
        assert!((t - want).abs() < 1e-9, "{t} vs {want}");
        let at = fly([-r, r, -90.0], 50.0, w, t);
        assert!(g.contains(&at) || (at[0].hypot(at[1]) - 10.0).abs() < 1e-6);
        // the same arc turning right never gets the heading right in time
        assert_eq!(first_entry(g, &[-r, r, -90.0], 50.0, -w, 4.0), None);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]
        /// The closed form agrees with dense sampling of the step (to one
        /// sample spacing), and says `None` only when no sample is inside.
        #[test]
        fn first_entry_matches_sampling(
            x in -600.0..600.0f64, y in -600.0..600.0f64, psi in 0.0..360.0f64,
            w in prop_oneof![Just(0.0), Just(20.0), Just(-20.0), Just(7.5)],
            tau in 0.0..25.0f64, r in 5.0..60.0f64, h in 2.0..30.0f64,
        ) {
            let g = GoalSet { radius_ft: r, heading_deg: h };
            let n = 20_000;
            let got = first_entry(g, &[x, y, psi], 50.0, w, tau);
            let want = sampled(g, [x, y, psi], 50.0, w, tau, n);
            let dt = tau / n as f64;
            match (got, want) {
                (Some(a), Some(b)) => prop_assert!(a <= b + 1e-9 && a >= b - dt - 1e-9, "{a} vs {b}"),
                (Some(a), None) => {
                    // entered and left between two samples: the entry pose is on the boundary
                    let at = fly([x, y, psi], 50.0, w, a);
                    prop_assert!(at[0].hypot(at[1]) <= r + 1e-6 && heading_error_deg(at[2]) <= h + 1e-6);
                }
                (None, Some(b)) => prop_assert!(false, "missed the entry at {b}"),
                (None, None) => {}
            }
        }
    }
}
