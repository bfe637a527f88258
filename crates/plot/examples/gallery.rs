//! Renders every figure type with synthetic double-integrator data into
//! `/tmp/gallery/*.svg` and `*.png` (or the directory given as the first argument).
//!
//! `cargo run -p vfguide-plot --example gallery [-- DIR]`

use std::path::{Path, PathBuf};

use vfguide_plot::*;

/// Closed-form minimum time to the origin of `x1'' = u`, `|u| <= a`.
fn min_time(x1: f64, x2: f64, a: f64) -> f64 {
    let (x1, x2) = (x1 / a, x2 / a);
    if x1 > -x2 * x2.abs() / 2.0 {
        x2 + 2.0 * (x1 + x2 * x2 / 2.0).sqrt()
    } else {
        -x2 + 2.0 * (-x1 + x2 * x2 / 2.0).sqrt()
    }
}

/// Bang-bang feedback with switching curve for `a_policy`, actuator limit `a_act`.
fn simulate(x0: (f64, f64), a_policy: f64, a_act: f64, t_max: f64) -> Vec<(f64, f64, f64)> {
    let dt = 0.002;
    let (mut x1, mut x2, mut t) = (x0.0, x0.1, 0.0);
    let mut out = vec![(t, x1, x2)];
    let mut step = 0usize;
    while t < t_max && (x1 * x1 + x2 * x2).sqrt() > 0.02 {
        let s = x1 + x2 * x2.abs() / (2.0 * a_policy);
        let u = if s > 0.0 { -a_act } else { a_act };
        x1 += x2 * dt + 0.5 * u * dt * dt;
        x2 += u * dt;
        t += dt;
        step += 1;
        if step == 10 {
            step = 0;
            out.push((t, x1, x2));
        }
    }
    out.push((t, x1, x2));
    out
}

fn write(dir: &Path, name: &str, svg: Result<String, PlotError>) -> Result<(), Box<dyn std::error::Error>> {
    let svg = svg?;
    std::fs::write(dir.join(format!("{name}.svg")), &svg)?;
    let png = svg_to_png(&svg, 1.5)?;
    std::fs::write(dir.join(format!("{name}.png")), png)?;
    println!("{name}: {} KiB SVG", svg.len() / 1024);
    Ok(())
}

type Res = Result<(), Box<dyn std::error::Error>>;

fn lin(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n).map(|i| a + (b - a) * i as f64 / (n - 1) as f64).collect()
}

/// Horizon of the synthetic value functions, s: beyond it J is infinite.
const HORIZON: f64 = 10.0;

/// `J(x1, x2)` for thrust limit `a`, infinite beyond [`HORIZON`].
fn jf(a: f64) -> impl Fn(f64, f64) -> f64 {
    move |p: f64, q: f64| {
        let t = min_time(p, q, a);
        if t <= HORIZON {
            t
        } else {
            f64::INFINITY
        }
    }
}

fn main() -> Res {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "/tmp/gallery".into()));
    std::fs::create_dir_all(&dir)?;
    // non-uniform x1 grid, denser near the origin
    let x1: Vec<f64> = lin(-1.0, 1.0, 97).into_iter().map(|s: f64| 6.0 * s.signum() * s.abs().powf(1.4)).collect();
    let x2 = lin(-4.0, 4.0, 81);
    let switching = Curve::double_integrator_switching_curve(-4.0, 4.0);
    value_maps(&dir, &x1, &x2, &switching)?;
    runs(&dir, &switching)?;
    partition(&dir, &x1, &x2)?;
    slices(&dir)
}

/// The heatmap, the difference map and the contours with `-grad J`.
fn value_maps(dir: &Path, x1: &[f64], x2: &[f64], switching: &Curve) -> Res {
    let nominal = Field2::from_fn(x1.to_vec(), x2.to_vec(), jf(1.0)).with_labels(
        "Minimum time to the origin, |u| \u{2264} 1 (horizon 10 s)",
        "position x\u{2081} (m)",
        "velocity x\u{2082} (m/s)",
        "J (s)",
    );
    let failed = Field2::from_fn(x1.to_vec(), x2.to_vec(), jf(0.6)).with_labels(
        "|u| \u{2264} 0.6",
        "position x\u{2081} (m)",
        "velocity x\u{2082} (m/s)",
        "J (s)",
    );
    write(
        dir,
        "heatmap",
        heatmap(&nominal, &HeatmapStyle { overlays: vec![switching.clone()], ..Default::default() }),
    )?;
    let nominal_titled = Field2 { title: "|u| \u{2264} 1".into(), ..nominal.clone() };
    write(
        dir,
        "difference",
        difference_map(
            &nominal_titled,
            &failed,
            &DifferenceStyle {
                title: "Change of J when the thrust limit drops from 1 to 0.6".into(),
                overlays: vec![switching.clone().color(Rgb::BLACK)],
                ..Default::default()
            },
        ),
    )?;
    let coarse = Field2::from_fn(lin(-6.0, 6.0, 61), lin(-4.0, 4.0, 41), jf(1.0)).with_labels(
        "Level sets of J and the descent direction \u{2212}\u{2207}J",
        "position x\u{2081} (m)",
        "velocity x\u{2082} (m/s)",
        "J (s)",
    );
    let grad = VectorField::negative_gradient(&coarse)?;
    let levels: Vec<f64> = (1..=11).map(|k| k as f64).collect();
    write(
        dir,
        "contour",
        contour_with_vectors(
            &coarse,
            &levels,
            Some(&grad),
            &ContourStyle { overlays: vec![switching.clone().color(Rgb::BLACK)], ..Default::default() },
        ),
    )?;

    Ok(())
}

/// Trajectories and time series of the nominal, reconfigured and recalculated runs.
fn runs(dir: &Path, switching: &Curve) -> Res {
    let runs = [
        ("nominal (|u| \u{2264} 1)", simulate((5.0, 3.0), 1.0, 1.0, 30.0)),
        ("reconfigured (nominal VF, |u| \u{2264} 0.6)", simulate((5.0, 3.0), 1.0, 0.6, 30.0)),
        ("recalculated (new VF, |u| \u{2264} 0.6)", simulate((5.0, 3.0), 0.6, 0.6, 30.0)),
    ];
    let planar: Vec<Series> =
        runs.iter().map(|(n, r)| Series::new(*n, r.iter().map(|&(_, a, b)| (a, b)).collect())).collect();
    write(
        dir,
        "trajectories",
        trajectories(
            &planar,
            &TrajectoryStyle {
                title: "Phase-plane trajectories from (5, 3)".into(),
                x_label: "position x\u{2081} (m)".into(),
                y_label: "velocity x\u{2082} (m/s)".into(),
                goal: Some((0.0, 0.0)),
                tolerance: Some(0.25),
                overlays: vec![Curve { label: Some("switching curve".into()), ..switching.clone().color(Rgb::GREY) }],
                ..Default::default()
            },
        ),
    )?;
    let timed: Vec<Series> =
        runs.iter().map(|(n, r)| Series::new(*n, r.iter().map(|&(t, a, _)| (t, a)).collect())).collect();
    write(
        dir,
        "time_series",
        time_series(
            &timed,
            &TimeSeriesStyle {
                title: "Position against time".into(),
                y_label: "position x\u{2081} (m)".into(),
                reference: Some(0.0),
                tolerance: Some(0.25),
                ..Default::default()
            },
        ),
    )?;

    Ok(())
}

/// Which primitive the policy uses where.
fn partition(dir: &Path, x1: &[f64], x2: &[f64]) -> Res {
    let cats: Vec<Option<usize>> = x2
        .iter()
        .flat_map(|&q| x1.iter().map(move |&p| (p, q)))
        .map(|(p, q)| {
            if min_time(p, q, 1.0) > HORIZON {
                None
            } else {
                let s = p + q * q.abs() / 2.0;
                Some(if s.abs() < 0.15 {
                    2
                } else if s > 0.0 {
                    1
                } else {
                    0
                })
            }
        })
        .collect();
    let part = CategoryField2 {
        x: x1.to_vec(),
        y: x2.to_vec(),
        categories: cats,
        title: "Primitive used by the optimal policy".into(),
        x_label: "position x\u{2081} (m)".into(),
        y_label: "velocity x\u{2082} (m/s)".into(),
    };
    write(
        dir,
        "partition",
        partition_map(
            &part,
            &["accelerate (u = +1)", "decelerate (u = \u{2212}1)", "near switching curve"],
            &PartitionStyle::default(),
        ),
    )?;

    Ok(())
}

/// One heatmap per thrust limit on one colour scale.
fn slices(dir: &Path) -> Res {
    let slices: Vec<Field2> = [1.0, 0.8, 0.6, 0.4]
        .iter()
        .map(|&a| {
            Field2::from_fn(lin(-6.0, 6.0, 61), lin(-4.0, 4.0, 41), jf(a)).with_labels(
                format!("|u| \u{2264} {a}"),
                "x\u{2081} (m)",
                "x\u{2082} (m/s)",
                "J (s)",
            )
        })
        .collect();
    write(
        dir,
        "mode_slices",
        mode_slices(
            &slices,
            &SlicesStyle {
                title: "Value function per thrust limit (one colour scale)".into(),
                columns: Some(2),
                ..Default::default()
            },
        ),
    )?;
    Ok(())
}
