//! Dubins shortest paths: the exact oracle of the lateral maneuver automaton
//! with instantaneous trim switches (DESIGN.md section 4).
//!
//! A Dubins car moves forward at constant speed with a bounded turn rate,
//! i.e. a least turn radius `R`. Dubins (1957) showed that the shortest path
//! between two poses is one of six words of at most three segments, each a
//! left arc (`L`), a right arc (`R`) or a straight line (`S`): `LSL`, `RSR`,
//! `LSR`, `RSL`, `RLR`, `LRL`. The lateral automaton of the thesis (three
//! trims at 50 ft/s turning at +20, 0 and -20 deg/s, zero-time switches) is
//! such a car with `R = V / omega = 143.24 ft`, so [`shortest`]`/ V` is the
//! exact minimum time to reach a pose exactly.
//!
//! Conventions as in the rest of vfguide: positions in ft, headings in deg
//! measured counter-clockwise from `+x` towards `+y`, and a left turn
//! (positive turn rate) increases the heading. The segment formulas are the
//! normalised ones of Shkel and Lumelsky (2001), as in A. Walker's `dubins`
//! library; every path can be checked by [`Path::end`], which integrates it.

use std::f64::consts::TAU;

/// A pose in the horizontal plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Position, ft.
    pub x: f64,
    /// Position, ft.
    pub y: f64,
    /// Heading, deg, counter-clockwise from `+x`.
    pub psi_deg: f64,
}

impl Pose {
    /// A pose from its position (ft) and heading (deg).
    pub fn new(x: f64, y: f64, psi_deg: f64) -> Self {
        Self { x, y, psi_deg }
    }
}

/// One segment of a Dubins word.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Segment {
    /// Arc turning left (counter-clockwise, heading increases).
    Left,
    /// Straight line.
    Straight,
    /// Arc turning right (clockwise, heading decreases).
    Right,
}

/// The six candidate words of a Dubins shortest path.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Word {
    /// Left, straight, left.
    Lsl,
    /// Right, straight, right.
    Rsr,
    /// Left, straight, right.
    Lsr,
    /// Right, straight, left.
    Rsl,
    /// Right, left, right.
    Rlr,
    /// Left, right, left.
    Lrl,
}

impl Word {
    /// All six words, in the order [`shortest`] tries them (on a tie the
    /// earlier word is kept).
    pub const ALL: [Word; 6] = [Word::Lsl, Word::Rsr, Word::Lsr, Word::Rsl, Word::Rlr, Word::Lrl];

    /// The word's segments in order.
    pub fn segments(self) -> [Segment; 3] {
        use Segment::{Left as L, Right as R, Straight as S};
        match self {
            Word::Lsl => [L, S, L],
            Word::Rsr => [R, S, R],
            Word::Lsr => [L, S, R],
            Word::Rsl => [R, S, L],
            Word::Rlr => [R, L, R],
            Word::Lrl => [L, R, L],
        }
    }

    /// The word of the mirror image (reflection across the `x` axis): left
    /// and right swapped.
    pub fn mirror(self) -> Word {
        match self {
            Word::Lsl => Word::Rsr,
            Word::Rsr => Word::Lsl,
            Word::Lsr => Word::Rsl,
            Word::Rsl => Word::Lsr,
            Word::Rlr => Word::Lrl,
            Word::Lrl => Word::Rlr,
        }
    }

    /// The word of the path flown backwards (segments in reverse order; an
    /// arc flown backwards with the heading reversed turns the other way).
    pub fn reverse(self) -> Word {
        match self {
            Word::Lsl => Word::Rsr,
            Word::Rsr => Word::Lsl,
            Word::Lsr => Word::Lsr,
            Word::Rsl => Word::Rsl,
            Word::Rlr => Word::Lrl,
            Word::Lrl => Word::Rlr,
        }
    }

    fn label(self) -> &'static str {
        match self {
            Word::Lsl => "LSL",
            Word::Rsr => "RSR",
            Word::Lsr => "LSR",
            Word::Rsl => "RSL",
            Word::Rlr => "RLR",
            Word::Lrl => "LRL",
        }
    }
}

impl std::fmt::Display for Word {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.label())
    }
}

/// A Dubins path: a word and the lengths of its three segments.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Path {
    /// The word.
    pub word: Word,
    /// Length of each segment, ft (arcs: radius times the angle turned).
    pub lengths: [f64; 3],
    /// Turn radius of the arcs, ft.
    pub radius: f64,
}

impl Path {
    /// Total length, ft.
    pub fn length(&self) -> f64 {
        self.lengths.iter().sum()
    }

    /// The pose after flying the first `s` ft of the path from `from`
    /// (`s` is clamped to `[0, length]`).
    pub fn sample(&self, from: Pose, s: f64) -> Pose {
        let mut rest = s.clamp(0.0, self.length());
        let (mut x, mut y, mut th) = (from.x, from.y, from.psi_deg.to_radians());
        for (seg, &len) in self.word.segments().iter().zip(&self.lengths) {
            let l = rest.min(len);
            rest -= l;
            let r = self.radius;
            match seg {
                Segment::Straight => {
                    x += l * th.cos();
                    y += l * th.sin();
                }
                Segment::Left => {
                    let th2 = th + l / r;
                    x += r * (th2.sin() - th.sin());
                    y += r * (th.cos() - th2.cos());
                    th = th2;
                }
                Segment::Right => {
                    let th2 = th - l / r;
                    x += r * (th.sin() - th2.sin());
                    y += r * (th2.cos() - th.cos());
                    th = th2;
                }
            }
        }
        Pose { x, y, psi_deg: th.to_degrees() }
    }

    /// The pose at the end of the path flown from `from` (heading not
    /// wrapped).
    pub fn end(&self, from: Pose) -> Pose {
        self.sample(from, self.length())
    }
}

/// `a` wrapped into `[0, 2 pi)`.
fn mod2pi(a: f64) -> f64 {
    let r = a.rem_euclid(TAU);
    if r >= TAU {
        0.0
    } else {
        r
    }
}

/// Rounding slack of the existence tests: poses whose circles touch (an
/// arc of zero length in the middle) must not be lost to rounding.
const SLACK: f64 = 1e-10;

/// A squared length that rounding made slightly negative is zero.
fn touching(p2: f64) -> Option<f64> {
    (p2 >= -SLACK).then(|| p2.max(0.0))
}

/// A cosine that rounding pushed slightly past +-1 is +-1.
fn touching_cos(c: f64) -> Option<f64> {
    (c.abs() <= 1.0 + SLACK).then(|| c.clamp(-1.0, 1.0))
}

/// The path of one word from `from` to `to` with turn radius `radius`
/// (ft, > 0), `None` when the word cannot join the two poses.
///
/// # Panics
/// If `radius` is not a finite number > 0.
pub fn path(from: Pose, to: Pose, radius: f64, word: Word) -> Option<Path> {
    assert!(radius > 0.0 && radius.is_finite(), "Dubins radius must be finite and > 0, got {radius}");
    // normalised frame: start at the origin, the goal on the +x axis at d
    let (dx, dy) = (to.x - from.x, to.y - from.y);
    let d = dx.hypot(dy) / radius;
    let theta = if d > 0.0 { dy.atan2(dx) } else { 0.0 };
    let a = mod2pi(from.psi_deg.to_radians() - theta);
    let b = mod2pi(to.psi_deg.to_radians() - theta);
    let (sa, ca) = a.sin_cos();
    let (sb, cb) = b.sin_cos();
    let cab = (a - b).cos();
    let [t, p, q] = match word {
        Word::Lsl => {
            let p2 = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sa - sb);
            let p2 = touching(p2)?;
            let phi = (cb - ca).atan2(d + sa - sb);
            [mod2pi(phi - a), p2.sqrt(), mod2pi(b - phi)]
        }
        Word::Rsr => {
            let p2 = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sb - sa);
            let p2 = touching(p2)?;
            let phi = (ca - cb).atan2(d - sa + sb);
            [mod2pi(a - phi), p2.sqrt(), mod2pi(phi - b)]
        }
        Word::Lsr => {
            let p2 = -2.0 + d * d + 2.0 * cab + 2.0 * d * (sa + sb);
            let p2 = touching(p2)?;
            let p = p2.sqrt();
            let phi = (-ca - cb).atan2(d + sa + sb) - (-2.0f64).atan2(p);
            [mod2pi(phi - a), p, mod2pi(phi - b)]
        }
        Word::Rsl => {
            let p2 = -2.0 + d * d + 2.0 * cab - 2.0 * d * (sa + sb);
            let p2 = touching(p2)?;
            let p = p2.sqrt();
            let phi = (ca + cb).atan2(d - sa - sb) - 2.0f64.atan2(p);
            [mod2pi(a - phi), p, mod2pi(b - phi)]
        }
        Word::Rlr => {
            let c = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sa - sb)) / 8.0;
            let c = touching_cos(c)?;
            let phi = (ca - cb).atan2(d - sa + sb);
            let p = mod2pi(TAU - c.acos());
            let t = mod2pi(a - phi + p / 2.0);
            [t, p, mod2pi(a - b - t + p)]
        }
        Word::Lrl => {
            let c = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sb - sa)) / 8.0;
            let c = touching_cos(c)?;
            let phi = (ca - cb).atan2(d + sa - sb);
            let p = mod2pi(TAU - c.acos());
            let t = mod2pi(-a - phi + p / 2.0);
            [t, p, mod2pi(b - a - t + p)]
        }
    };
    Some(Path { word, lengths: [t * radius, p * radius, q * radius], radius })
}

/// The shortest Dubins path from `from` to `to` with turn radius `radius`
/// (ft, > 0): the least of the six words (one of `LSL`, `RSR` always
/// exists, so there is always a path).
///
/// # Panics
/// If `radius` is not a finite number > 0.
///
/// ```
/// use vfguide_models::dubins::{shortest, Pose, Word};
/// // a left half circle of radius 100 ft
/// let p = shortest(Pose::new(0.0, 0.0, 0.0), Pose::new(0.0, 200.0, 180.0), 100.0);
/// assert!((p.length() - std::f64::consts::PI * 100.0).abs() < 1e-9);
/// assert_eq!(p.word, Word::Lsl);
/// ```
pub fn shortest(from: Pose, to: Pose, radius: f64) -> Path {
    shortest_of(from, to, radius, &Word::ALL).expect("LSL or RSR always joins two poses")
}

/// The turn-straight-turn words (`LSL`, `RSR`, `LSR`, `RSL`): the paths of
/// the AFRL kinematic planner the thesis compares its coordination function
/// with (section 4.5.3, Table 4.2, whose "Kinematic Pln." column this
/// reproduces), which leaves out the three-arc words.
pub const CSC: [Word; 4] = [Word::Lsl, Word::Rsr, Word::Lsr, Word::Rsl];

/// The shortest turn-straight-turn path ([`CSC`]); never shorter than
/// [`shortest`], longer when the optimum is a three-arc word (targets
/// closer than about `2 R` with a large heading change).
pub fn shortest_csc(from: Pose, to: Pose, radius: f64) -> Path {
    shortest_of(from, to, radius, &CSC).expect("LSL or RSR always joins two poses")
}

fn shortest_of(from: Pose, to: Pose, radius: f64, words: &[Word]) -> Option<Path> {
    let mut best: Option<Path> = None;
    for &w in words {
        if let Some(p) = path(from, to, radius, w) {
            let shorter = match best {
                Some(b) => p.length() < b.length() - 1e-12 * radius,
                None => true,
            };
            if shorter {
                best = Some(p);
            }
        }
    }
    best
}

/// Minimum time, s, of a Dubins car flying at `speed` (ft/s) with turn rate
/// `turn_rate_deg_s` (deg/s, the magnitude is used) from `from` to exactly
/// `to`: the shortest path with radius `speed / omega`, divided by `speed`.
///
/// # Panics
/// If the speed or turn rate is not finite and > 0.
pub fn min_time(from: Pose, to: Pose, speed: f64, turn_rate_deg_s: f64) -> f64 {
    let omega = turn_rate_deg_s.abs().to_radians();
    assert!(speed > 0.0 && omega > 0.0 && speed.is_finite() && omega.is_finite(), "speed and turn rate must be > 0");
    shortest(from, to, speed / omega).length() / speed
}

/// Smallest difference between two headings, deg, in `[0, 180]`.
pub fn heading_error_deg(a: f64, b: f64) -> f64 {
    ((a - b + 180.0).rem_euclid(360.0) - 180.0).abs()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::f64::consts::PI;

    const R: f64 = 143.239_448_782_705_8; // 50 ft/s at 20 deg/s

    fn close(a: Pose, b: Pose, tol: f64) -> bool {
        (a.x - b.x).abs() < tol && (a.y - b.y).abs() < tol && heading_error_deg(a.psi_deg, b.psi_deg) < tol
    }

    #[test]
    fn radius_of_the_lateral_automaton() {
        assert!((50.0 / 20f64.to_radians() - R).abs() < 1e-9);
        assert!((R - 143.24).abs() < 0.01);
    }

    #[test]
    fn straight_line() {
        let p = shortest(Pose::new(0.0, 0.0, 0.0), Pose::new(500.0, 0.0, 0.0), R);
        assert!((p.length() - 500.0).abs() < 1e-9, "{p:?}");
        assert!(p.lengths[0].abs() < 1e-9 && p.lengths[2].abs() < 1e-9);
        // along any heading
        let p =
            shortest(Pose::new(10.0, 20.0, 30.0), Pose::new(10.0 + 300.0 * 0.866_025_403_784_438_6, 170.0, 30.0), R);
        assert!((p.length() - 300.0).abs() < 1e-6, "{p:?}");
        assert_eq!(shortest(Pose::new(1.0, 2.0, 3.0), Pose::new(1.0, 2.0, 3.0), R).length(), 0.0);
    }

    #[test]
    fn half_circle_and_quarter_turns() {
        let o = Pose::new(0.0, 0.0, 0.0);
        // left half circle
        let p = shortest(o, Pose::new(0.0, 2.0 * R, 180.0), R);
        assert!((p.length() - PI * R).abs() < 1e-9, "{p:?}");
        assert_eq!(p.word.segments()[0], Segment::Left);
        // right half circle (mirror)
        let p = shortest(o, Pose::new(0.0, -2.0 * R, 180.0), R);
        assert!((p.length() - PI * R).abs() < 1e-9, "{p:?}");
        assert_eq!(p.word.segments()[0], Segment::Right);
        // pure quarter turns left and right
        let p = shortest(o, Pose::new(R, R, 90.0), R);
        assert!((p.length() - PI * R / 2.0).abs() < 1e-9, "{p:?}");
        let p = shortest(o, Pose::new(R, -R, -90.0), R);
        assert!((p.length() - PI * R / 2.0).abs() < 1e-9, "{p:?}");
        // a turn through 45 deg
        let a = 45f64.to_radians();
        let p = shortest(o, Pose::new(R * a.sin(), R * (1.0 - a.cos()), 45.0), R);
        assert!((p.length() - R * a).abs() < 1e-9, "{p:?}");
    }

    #[test]
    fn straight_then_u_turn() {
        // 400 ft straight, then a left half circle
        let p = shortest(Pose::new(0.0, 0.0, 0.0), Pose::new(400.0, 2.0 * R, 180.0), R);
        assert!((p.length() - (400.0 + PI * R)).abs() < 1e-9, "{p:?}");
        assert_eq!(p.word, Word::Lsl);
        assert!(p.lengths[0].abs() < 1e-9 && (p.lengths[1] - 400.0).abs() < 1e-9);
    }

    #[test]
    fn circles_of_lsr_and_rsl() {
        // S-bend: left quarter, right quarter, offset 2R sideways and 2R ahead
        let p = shortest(Pose::new(0.0, 0.0, 0.0), Pose::new(2.0 * R, 2.0 * R, 0.0), R);
        assert!((p.length() - PI * R).abs() < 1e-9, "{p:?}");
        assert_eq!(p.word, Word::Lsr);
        let p = shortest(Pose::new(0.0, 0.0, 0.0), Pose::new(2.0 * R, -2.0 * R, 0.0), R);
        assert!((p.length() - PI * R).abs() < 1e-9, "{p:?}");
        assert_eq!(p.word, Word::Rsl);
    }

    #[test]
    fn short_sidestep_needs_three_arcs() {
        // the goal a little to the left and behind, heading reversed: a CCC word
        let from = Pose::new(0.0, 0.0, 0.0);
        let to = Pose::new(0.0, 0.5 * R, 180.0);
        let p = shortest(from, to, R);
        assert!(matches!(p.word, Word::Rlr | Word::Lrl), "{p:?}");
        assert!(close(p.end(from), to, 1e-6));
    }

    #[test]
    fn time_of_the_lateral_automaton() {
        let t = min_time(Pose::new(0.0, 0.0, 0.0), Pose::new(1000.0, 0.0, 0.0), 50.0, 20.0);
        assert!((t - 20.0).abs() < 1e-9);
        // a full turn back to the start costs nothing: the pose is reached
        let t = min_time(Pose::new(0.0, 0.0, 0.0), Pose::new(0.0, 0.0, 360.0), 50.0, -20.0);
        assert_eq!(t, 0.0);
    }

    fn pose() -> impl Strategy<Value = Pose> {
        (-1500.0..1500.0f64, -1500.0..1500.0f64, -360.0..360.0f64).prop_map(|(x, y, p)| Pose::new(x, y, p))
    }

    fn mirror(p: Pose) -> Pose {
        Pose::new(p.x, -p.y, -p.psi_deg)
    }

    proptest! {
        #[test]
        fn every_word_ends_at_the_target(from in pose(), to in pose(), r in 10.0..500.0f64) {
            let mut found = false;
            for w in Word::ALL {
                if let Some(p) = path(from, to, r, w) {
                    found = true;
                    let e = p.end(from);
                    prop_assert!(close(e, to, 1e-6 * r.max(1.0) + 1e-6), "{w}: {p:?} ends at {e:?}, not {to:?}");
                    for (seg, &l) in w.segments().iter().zip(&p.lengths) {
                        prop_assert!(l >= 0.0 && (*seg == Segment::Straight || l < TAU * r + 1e-9), "{w}: {p:?}");
                    }
                }
            }
            prop_assert!(found);
            let s = shortest(from, to, r);
            prop_assert!(close(s.end(from), to, 1e-6 * r.max(1.0) + 1e-6));
            // never shorter than the straight line, never longer than any word
            prop_assert!(s.length() >= (to.x - from.x).hypot(to.y - from.y) - 1e-9);
            for w in Word::ALL {
                if let Some(p) = path(from, to, r, w) {
                    prop_assert!(s.length() <= p.length() + 1e-9);
                }
            }
        }

        #[test]
        fn words_exist_where_the_circles_allow(from in pose(), to in pose()) {
            // turning circles: centres R to the left or right of each pose
            let centre = |p: Pose, left: bool| {
                let (s, c) = p.psi_deg.to_radians().sin_cos();
                let k = if left { R } else { -R };
                (p.x - k * s, p.y + k * c)
            };
            let dist = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).hypot(a.1 - b.1);
            let eps = 1e-6 * R;
            // CSC between circles of the same direction: the straight part is the centre distance
            let lsl = path(from, to, R, Word::Lsl).expect("LSL always exists");
            prop_assert!((lsl.lengths[1] - dist(centre(from, true), centre(to, true))).abs() < 1e-6);
            let rsr = path(from, to, R, Word::Rsr).expect("RSR always exists");
            prop_assert!((rsr.lengths[1] - dist(centre(from, false), centre(to, false))).abs() < 1e-6);
            // CSC across: centres at least 2R apart, straight part sqrt(D^2 - 4R^2)
            for (w, df) in [(Word::Lsr, dist(centre(from, true), centre(to, false))), (Word::Rsl, dist(centre(from, false), centre(to, true)))] {
                let p = path(from, to, R, w);
                if df > 2.0 * R + eps {
                    let p = p.expect("CSC across exists");
                    prop_assert!((p.lengths[1] - (df * df - 4.0 * R * R).sqrt()).abs() < 1e-6, "{w}: {p:?}");
                } else if df < 2.0 * R - eps {
                    prop_assert!(p.is_none(), "{w}: {p:?} with centres {df} apart");
                }
            }
            // CCC: the outer circles at most 4R apart
            for (w, df) in [(Word::Rlr, dist(centre(from, false), centre(to, false))), (Word::Lrl, dist(centre(from, true), centre(to, true)))] {
                let p = path(from, to, R, w);
                if df < 4.0 * R - eps {
                    prop_assert!(p.is_some(), "{w} missing with centres {df} apart");
                } else if df > 4.0 * R + eps {
                    prop_assert!(p.is_none(), "{w}: {p:?} with centres {df} apart");
                }
            }
        }

        #[test]
        fn mirror_swaps_left_and_right(from in pose(), to in pose()) {
            let a = shortest(from, to, R);
            let b = shortest(mirror(from), mirror(to), R);
            prop_assert!((a.length() - b.length()).abs() < 1e-7, "{a:?} vs {b:?}");
            for w in Word::ALL {
                let pa = path(from, to, R, w).map(|p| p.length());
                let pb = path(mirror(from), mirror(to), R, w.mirror()).map(|p| p.length());
                if let (Some(x), Some(y)) = (pa, pb) {
                    prop_assert!((x - y).abs() < 1e-6, "{w}: {x} vs {y}");
                }
            }
        }

        #[test]
        fn flying_backwards_is_as_long(from in pose(), to in pose()) {
            let rev = |p: Pose| Pose::new(p.x, p.y, p.psi_deg + 180.0);
            let a = shortest(from, to, R);
            let b = shortest(rev(to), rev(from), R);
            prop_assert!((a.length() - b.length()).abs() < 1e-7, "{a:?} vs {b:?}");
            for w in Word::ALL {
                let pa = path(from, to, R, w).map(|p| p.length());
                let pb = path(rev(to), rev(from), R, w.reverse()).map(|p| p.length());
                if let (Some(x), Some(y)) = (pa, pb) {
                    prop_assert!((x - y).abs() < 1e-6, "{w}: {x} vs {y}");
                }
            }
        }

        #[test]
        fn invariant_under_rigid_motion(from in pose(), to in pose(), rot in -180.0..180.0f64, tx in -500.0..500.0f64) {
            let (s, c) = rot.to_radians().sin_cos();
            let mv = |p: Pose| Pose::new(c * p.x - s * p.y + tx, s * p.x + c * p.y - tx, p.psi_deg + rot);
            let a = shortest(from, to, R);
            let b = shortest(mv(from), mv(to), R);
            prop_assert!((a.length() - b.length()).abs() < 1e-6, "{a:?} vs {b:?}");
        }
    }
}

#[cfg(test)]
mod table_4_2 {
    use super::*;

    /// Thesis Table 4.2 ("Kinematic Pln." column, s): LOCAAS at 393.7 ft/s and
    /// 13.269 deg/s (R = 1700 ft), vehicle at the origin heading +x, target
    /// at (dx, dy) approached with heading dpsi (counter-clockwise). Trial 27
    /// is reproduced with dx = +2500 (the table prints -2500; from -2500 no
    /// path is shorter than 33.97 s, so the sign is a typo or another frame).
    const TRIALS: [(u32, f64, f64, f64, f64); 11] = [
        (1, 0.0, 100.0, 200.0, 27.699),
        (4, 135.0, 100.0, 200.0, 44.717),
        (7, -90.0, 100.0, 200.0, 40.223),
        (10, 45.0, 1500.0, 1000.0, 31.628),
        (13, 180.0, 1500.0, 1000.0, 47.884),
        (16, -45.0, 1500.0, 1000.0, 30.721),
        (18, 45.0, 2500.0, 100.0, 33.271),
        (19, 90.0, 2500.0, 100.0, 32.080),
        (22, -135.0, 2500.0, 100.0, 29.395),
        (27, 0.0, 2500.0, 1000.0, 6.980),
        (29, 180.0, -2500.0, -1000.0, 49.500),
    ];

    #[test]
    fn the_kinematic_planner_is_the_shortest_turn_straight_turn_path() {
        let (v, w) = (393.7, 13.269f64);
        let r = v / w.to_radians();
        for (n, dpsi, dx, dy, kin) in TRIALS {
            let to = Pose::new(dx, dy, dpsi);
            let t = shortest_csc(Pose::new(0.0, 0.0, 0.0), to, r).length() / v;
            assert!((t - kin).abs() <= 0.002, "trial {n}: {t:.4} s vs {kin} s");
            // The true optimum is never longer; in trials 4, 7, 13 and 29 a three-arc word is shorter.
            let best = min_time(Pose::new(0.0, 0.0, 0.0), to, v, w);
            assert!(best <= t + 1e-9);
            assert_eq!(best < t - 1.0, [4, 7, 13, 29].contains(&n), "trial {n}: {best:.3} vs {t:.3}");
        }
    }
}
