//! `models::dubins` against an independent implementation: the
//! `dubins_paths` crate (crates.io, 3.3; by its README a Rust port of
//! A. Walker's `Dubins-Curves` C code), on 2,000 seeded random pose pairs.
//!
//! Conventions: `dubins_paths` takes `(x, y, theta)` with `theta` in RADIANS,
//! measured counter-clockwise from `+x` (a straight segment moves by
//! `(cos theta, sin theta)`, a left arc increases `theta`), and a turn
//! radius `rho`. `models::dubins` measures the heading in DEGREES,
//! counter-clockwise from `+x`, left turns increasing it: the same frame, so
//! the only conversion is deg -> rad. Both give path lengths in the units of
//! the positions (ft here).

use dubins_paths::f64::{DubinsPath, PosRot};
use vfguide_models::dubins::{shortest, Pose};

/// The turn radius of the lateral automaton: 50 ft/s at 20 deg/s.
const R: f64 = 143.239_448_782_705_8;

/// splitmix64 (seeded, no dependency).
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)`.
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }

    fn pose(&mut self, half_width: f64) -> Pose {
        Pose::new(
            self.uniform(-half_width, half_width),
            self.uniform(-half_width, half_width),
            self.uniform(-360.0, 360.0),
        )
    }
}

fn reference(from: Pose, to: Pose, radius: f64) -> f64 {
    let q = |p: Pose| PosRot::from_floats(p.x, p.y, p.psi_deg.to_radians());
    DubinsPath::shortest_from(q(from), q(to), radius).expect("a Dubins path always exists").length()
}

fn check(rng: &mut Rng, pairs: usize, half_width: f64, radius: f64) -> f64 {
    let mut worst: f64 = 0.0;
    for i in 0..pairs {
        let (from, to) = (rng.pose(half_width), rng.pose(half_width));
        let ours = shortest(from, to, radius).length();
        let theirs = reference(from, to, radius);
        let rel = (ours - theirs).abs() / theirs.max(radius);
        assert!(
            rel <= 1e-6,
            "pair {i}: from {from:?} to {to:?} (R = {radius}): models::dubins {ours} ft, dubins_paths {theirs} ft"
        );
        worst = worst.max(rel);
    }
    worst
}

#[test]
fn shortest_lengths_agree_with_dubins_paths() {
    let mut rng = Rng(0xd0b1_25c4_055c_4ec4);
    // 1,500 pairs at the lateral automaton's radius over +-2000 ft (about 14 R)
    let far = check(&mut rng, 1500, 2000.0, R);
    // 500 pairs within +-2 R: the three-arc words (RLR, LRL) win often here
    let near = check(&mut rng, 500, 2.0 * R, R);
    eprintln!("largest relative difference: {far:.2e} (far), {near:.2e} (near)");
}

#[test]
fn the_three_arc_words_are_exercised() {
    // the near sample is only a cross-check of the CCC words if they win there
    let mut rng = Rng(7);
    let ccc = (0..500)
        .filter(|_| {
            let (from, to) = (rng.pose(2.0 * R), rng.pose(2.0 * R));
            let w = shortest(from, to, R).word;
            matches!(w, vfguide_models::dubins::Word::Rlr | vfguide_models::dubins::Word::Lrl)
        })
        .count();
    assert!(ccc >= 25, "only {ccc} of 500 near pairs take a three-arc word");
}
