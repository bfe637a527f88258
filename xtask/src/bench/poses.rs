//! The fixed start-pose set of the lateral benchmark and its exact references.
//!
//! `fixtures/bench/lateral-poses.csv` holds [`COUNT`] start poses of the
//! Dubins car of `examples/lateral-nominal.toml` (V = 50 ft/s, 20 deg/s,
//! R = 143.24 ft) relative to the goal pose (the origin, heading East = 0
//! deg). They are drawn by [`generate`] from a splitmix64 stream seeded with
//! [`SEED`]: for each pose three uniforms in `[0, 1)` give the distance from
//! the goal (uniform in `[4 R, 25 R]`), the bearing of the position seen
//! from the goal (uniform in `[0, 360)` deg) and the heading (uniform in
//! `[0, 360)` deg). Positions and headings are rounded to 1e-6 (the printed
//! precision) before the references are computed, so the file is
//! self-consistent.
//!
//! Columns: `x_ft, y_ft, psi_deg` (x East, y North, heading counter-clockwise
//! from East), `dubins_s` = the exact minimum time to the goal POSE (0, 0, 0)
//! ([`models::dubins::min_time`]) and `set_goal_s` = the exact minimum time
//! to the goal SET of the default tolerances [`DEFAULT_GOAL`] (position
//! within 10 ft, heading within 5 deg), see [`set_goal_time`].

use std::path::Path;

use models::dubins::{min_time, Pose};
use rayon::prelude::*;

/// Speed of the lateral automaton, ft/s.
pub const SPEED: f64 = 50.0;
/// Turn rate of its turning trims, deg/s.
pub const TURN_RATE_DEG_S: f64 = 20.0;
/// Number of poses in the set.
pub const COUNT: usize = 1000;
/// Seed of the splitmix64 stream the poses are drawn from.
pub const SEED: u64 = 0x1a7e_2a1b_e4c4_0001;
/// Least and largest distance from the goal, in turn radii.
pub const DISTANCE_RADII: (f64, f64) = (4.0, 25.0);
/// The CSV header.
pub const HEADER: &str = "x_ft,y_ft,psi_deg,dubins_s,set_goal_s";
/// The committed pose set, relative to the workspace root.
pub const FILE: &str = "fixtures/bench/lateral-poses.csv";

/// Turn radius of the lateral automaton, ft (143.24).
pub fn radius() -> f64 {
    SPEED / TURN_RATE_DEG_S.to_radians()
}

/// Sebastiano Vigna's splitmix64: a tiny, well-mixed 64-bit generator.
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// A uniform number in `[0, 1)` (53 random bits).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// A goal set: the position within `position_ft` of the origin and the
/// heading within `heading_deg` of 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalSet {
    /// Position tolerance, ft.
    pub position_ft: f64,
    /// Heading tolerance, deg.
    pub heading_deg: f64,
}

/// The goal set of the `set_goal_s` column: 10 ft, 5 deg.
pub const DEFAULT_GOAL: GoalSet = GoalSet { position_ft: 10.0, heading_deg: 5.0 };

/// How densely [`set_goal_time`] samples the goal set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampling {
    /// Positions on an `n x n` lattice over the square `[-r, r]^2`, those
    /// inside the disc kept.
    pub lattice: usize,
    /// Positions on the boundary circle, equally spaced from bearing 0.
    pub circle: usize,
    /// Largest heading step, deg: headings equally spaced over `[-h, h]`,
    /// both ends included.
    pub heading_step_deg: f64,
}

/// The sampling of the benchmark: 13 x 13 lattice, 360 boundary points
/// (every deg of bearing), headings every 0.5 deg.
pub const SAMPLING: Sampling = Sampling { lattice: 13, circle: 360, heading_step_deg: 0.5 };

/// A finer sampling (about 2x the lattice, 4x the circle and the headings)
/// that the unit tests compare with [`SAMPLING`].
#[cfg(test)]
pub const REFINED: Sampling = Sampling { lattice: 25, circle: 1440, heading_step_deg: 0.125 };

/// The sampled goal poses of `goal`.
pub fn goal_poses(goal: GoalSet, s: Sampling) -> Vec<Pose> {
    let r = goal.position_ft;
    let mut xy = vec![(0.0, 0.0)];
    if r > 0.0 {
        let n = s.lattice.max(2);
        for i in 0..n {
            for j in 0..n {
                let x = -r + 2.0 * r * i as f64 / (n - 1) as f64;
                let y = -r + 2.0 * r * j as f64 / (n - 1) as f64;
                if x.hypot(y) <= r * (1.0 + 1e-12) && (x, y) != (0.0, 0.0) {
                    xy.push((x, y));
                }
            }
        }
        for k in 0..s.circle {
            let b = std::f64::consts::TAU * k as f64 / s.circle as f64;
            xy.push((r * b.cos(), r * b.sin()));
        }
    }
    let h = goal.heading_deg;
    let steps = if h > 0.0 { (2.0 * h / s.heading_step_deg).ceil().max(1.0) as usize } else { 0 };
    let headings: Vec<f64> =
        if steps == 0 { vec![0.0] } else { (0..=steps).map(|k| -h + 2.0 * h * k as f64 / steps as f64).collect() };
    xy.iter().flat_map(|&(x, y)| headings.iter().map(move |&p| Pose::new(x, y, p))).collect()
}

/// Exact minimum time to the goal pose (0, 0, 0), s.
pub fn pose_time(from: Pose) -> f64 {
    min_time(from, Pose::new(0.0, 0.0, 0.0), SPEED, TURN_RATE_DEG_S)
}

/// Minimum time to the goal set from `from`, s: the least Dubins time over
/// the sampled goal poses `targets` ([`goal_poses`]). An upper bound of the
/// exact optimum that the sampling makes tight to well under 0.01 s (see
/// the tests).
pub fn set_goal_time(from: Pose, targets: &[Pose]) -> f64 {
    targets.iter().map(|&t| min_time(from, t, SPEED, TURN_RATE_DEG_S)).fold(f64::INFINITY, f64::min)
}

/// Minimum times to `goal` from every pose (in parallel).
pub fn set_goal_times(from: &[Pose], goal: GoalSet) -> Vec<f64> {
    let targets = goal_poses(goal, SAMPLING);
    from.par_iter().map(|&p| set_goal_time(p, &targets)).collect()
}

/// One row of the pose set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BenchPose {
    /// The start pose relative to the goal pose.
    pub pose: Pose,
    /// Exact minimum time to the goal pose, s.
    pub dubins_s: f64,
    /// Exact minimum time to the [`DEFAULT_GOAL`] set, s.
    pub set_goal_s: f64,
}

fn round6(v: f64) -> f64 {
    (v * 1e6).round() / 1e6
}

/// The start poses of the set (without references).
pub fn start_poses() -> Vec<Pose> {
    let r = radius();
    let (lo, hi) = DISTANCE_RADII;
    let mut rng = SplitMix64::new(SEED);
    (0..COUNT)
        .map(|_| {
            let d = r * (lo + (hi - lo) * rng.next_f64());
            let bearing = (360.0 * rng.next_f64()).to_radians();
            let psi = round6(360.0 * rng.next_f64()) % 360.0;
            Pose::new(round6(d * bearing.cos()), round6(d * bearing.sin()), psi)
        })
        .collect()
}

/// The pose set with its exact references.
pub fn generate() -> Vec<BenchPose> {
    let poses = start_poses();
    let set = set_goal_times(&poses, DEFAULT_GOAL);
    poses.iter().zip(set).map(|(&pose, set_goal_s)| BenchPose { pose, dubins_s: pose_time(pose), set_goal_s }).collect()
}

/// The CSV text of a pose set.
pub fn to_csv(rows: &[BenchPose]) -> String {
    let mut s = String::with_capacity(64 * (rows.len() + 1));
    s.push_str(HEADER);
    s.push('\n');
    for r in rows {
        let p = r.pose;
        s.push_str(&format!("{:.6},{:.6},{:.6},{:.6},{:.6}\n", p.x, p.y, p.psi_deg, r.dubins_s, r.set_goal_s));
    }
    s
}

/// Parse the CSV text of a pose set; `name` labels the errors.
pub fn parse_csv(text: &str, name: &str) -> Result<Vec<BenchPose>, String> {
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, h)) if h.trim() == HEADER => {}
        other => {
            let got = other.map(|(_, h)| h).unwrap_or("an empty file");
            return Err(format!("{name}: line 1 must be the header `{HEADER}`, got `{got}`"));
        }
    }
    let mut rows = Vec::new();
    for (i, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let v: Result<Vec<f64>, _> = line.split(',').map(|c| c.trim().parse::<f64>()).collect();
        let v = v.map_err(|e| format!("{name}:{}: not a number ({e}): `{line}`", i + 1))?;
        if v.len() != 5 {
            return Err(format!("{name}:{}: expected 5 columns ({HEADER}), got {}", i + 1, v.len()));
        }
        rows.push(BenchPose { pose: Pose::new(v[0], v[1], v[2]), dubins_s: v[3], set_goal_s: v[4] });
    }
    Ok(rows)
}

/// The first difference between the committed set and the generator's, if
/// any (beyond the printed precision).
pub fn first_difference(committed: &[BenchPose], generated: &[BenchPose]) -> Option<String> {
    if committed.len() != generated.len() {
        return Some(format!("{} rows, the generator makes {}", committed.len(), generated.len()));
    }
    let close = |a: f64, b: f64, tol: f64| (a - b).abs() <= tol * (1.0 + b.abs());
    for (i, (c, g)) in committed.iter().zip(generated).enumerate() {
        let same = close(c.pose.x, g.pose.x, 2e-6)
            && close(c.pose.y, g.pose.y, 2e-6)
            && close(c.pose.psi_deg, g.pose.psi_deg, 2e-6)
            && close(c.dubins_s, g.dubins_s, 1e-5)
            && close(c.set_goal_s, g.set_goal_s, 1e-5);
        if !same {
            let g = to_csv(&[*g]);
            let c = to_csv(&[*c]);
            let (g, c) = (g.lines().nth(1).unwrap_or(""), c.lines().nth(1).unwrap_or(""));
            return Some(format!("row {} (line {}) is `{c}`, the generator makes `{g}`", i + 1, i + 2));
        }
    }
    None
}

/// Write the generator's set to `path`.
pub fn write(path: &Path) -> Result<Vec<BenchPose>, String> {
    let rows = generate();
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: cannot create the folder: {e}", dir.display()))?;
    }
    grid::storage::write_bytes_atomic(path, to_csv(&rows).as_bytes()).map_err(|e| e.to_string())?;
    Ok(rows)
}

/// Read the committed set at `path` and check it against the generator.
pub fn load_checked(path: &Path) -> Result<Vec<BenchPose>, String> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| {
        format!("{name}: cannot read the pose set ({e}); `cargo xtask bench lateral --regen-poses` writes it")
    })?;
    let committed = parse_csv(&text, &name)?;
    match first_difference(&committed, &generate()) {
        None => Ok(committed),
        Some(d) => Err(format!(
            "{name} is not the generator's pose set: {d}; rewrite it with `cargo xtask bench lateral --regen-poses`"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_reference_values() {
        // first outputs for seed 1234567 (Vigna's reference implementation)
        let mut g = SplitMix64::new(1_234_567);
        assert_eq!(g.next_u64(), 6_457_827_717_110_365_317);
        assert_eq!(g.next_u64(), 3_203_168_211_198_807_973);
        let mut g = SplitMix64::new(7);
        assert!((0..1000).map(|_| g.next_f64()).all(|u| (0.0..1.0).contains(&u)));
    }

    #[test]
    fn poses_are_deterministic_and_in_range() {
        let a = start_poses();
        assert_eq!(a, start_poses());
        assert_eq!(a.len(), COUNT);
        let r = radius();
        for p in &a {
            let d = p.x.hypot(p.y);
            assert!(d >= 4.0 * r - 1e-5 && d <= 25.0 * r + 1e-5, "{p:?} at {d} ft");
            assert!((0.0..360.0).contains(&p.psi_deg), "{p:?}");
        }
        // spread over the range, not bunched
        let near = a.iter().filter(|p| p.x.hypot(p.y) < 14.5 * r).count();
        assert!((400..600).contains(&near), "{near} of {COUNT} in the nearer half");
    }

    #[test]
    fn csv_round_trip_and_difference() {
        let p: Vec<BenchPose> = start_poses()[..5]
            .iter()
            .map(|&pose| BenchPose { pose, dubins_s: pose_time(pose), set_goal_s: pose_time(pose) - 0.1 })
            .collect();
        let back = parse_csv(&to_csv(&p), "x.csv").unwrap();
        assert_eq!(first_difference(&back, &p), None);
        let mut bad = back.clone();
        bad[3].dubins_s += 0.01;
        assert!(first_difference(&bad, &p).unwrap().contains("row 4"));
        assert!(parse_csv("a,b\n", "x.csv").unwrap_err().contains("header"));
        assert!(parse_csv(&format!("{HEADER}\n1,2,3\n"), "x.csv").unwrap_err().contains("x.csv:2"));
    }

    #[test]
    fn set_goal_is_below_the_pose_and_above_the_distance() {
        let targets = goal_poses(DEFAULT_GOAL, SAMPLING);
        for &p in &start_poses()[..20] {
            let t = set_goal_time(p, &targets);
            assert!(t <= pose_time(p) + 1e-12);
            assert!(t >= (p.x.hypot(p.y) - 10.0) / SPEED - 1e-9);
        }
    }

    /// Refining the sampling (2x lattice, 4x circle and headings) lowers the
    /// minimum by less than 0.01 s, for the default goal and the coarse
    /// example's 50 ft / 10 deg.
    #[test]
    fn sampling_is_fine_enough() {
        for goal in [DEFAULT_GOAL, GoalSet { position_ft: 50.0, heading_deg: 10.0 }] {
            let coarse = goal_poses(goal, SAMPLING);
            let fine = goal_poses(goal, REFINED);
            for &p in start_poses().iter().step_by(250) {
                let (a, b) = (set_goal_time(p, &coarse), set_goal_time(p, &fine));
                assert!(b <= a + 1e-12 && a - b < 0.01, "{goal:?} from {p:?}: {a} vs refined {b}");
            }
        }
    }

    /// The refinement over many poses (release: `cargo test --release -p xtask -- --ignored`).
    #[test]
    #[ignore]
    fn sampling_survey() {
        for goal in [DEFAULT_GOAL, GoalSet { position_ft: 50.0, heading_deg: 10.0 }] {
            let coarse = goal_poses(goal, SAMPLING);
            let fine = goal_poses(goal, REFINED);
            let d: Vec<f64> = start_poses()
                .par_iter()
                .step_by(5)
                .map(|&p| set_goal_time(p, &coarse) - set_goal_time(p, &fine))
                .collect();
            let max = d.iter().copied().fold(0.0, f64::max);
            let min = d.iter().copied().fold(0.0, f64::min);
            let mean = d.iter().sum::<f64>() / d.len() as f64;
            eprintln!("{goal:?}: {} poses, coarse - refined: max {max:.5} s, min {min:.2e}, mean {mean:.5}", d.len());
            assert!(max < 0.01 && min > -1e-12);
        }
    }

    #[test]
    fn point_goal_is_the_pose_time() {
        let g = GoalSet { position_ft: 0.0, heading_deg: 0.0 };
        let p = start_poses()[0];
        assert_eq!(goal_poses(g, SAMPLING).len(), 1);
        assert_eq!(set_goal_time(p, &goal_poses(g, SAMPLING)), pose_time(p));
    }
}
