//! Figures of the case studies (SVG and PNG), thesis Figs. 3-2 ... 3-24 and 4-2 in spirit.

use std::path::Path;

use automaton::Automaton;
use dp::Solution;
use grid::ValueTable;
use guidance::{Goal, ModeMap, Run, ValueView};
use plot::{
    CategoryField2, ContourStyle, Curve, DifferenceStyle, Field2, HeatmapStyle, LineDash, PartitionStyle, Rgb, Series,
    TrajectoryStyle, VectorField,
};

use super::{write, StudyError};

pub(super) fn save(dir: &Path, name: &str, svg: Result<String, plot::PlotError>) -> Result<(), StudyError> {
    let figure = |e: &dyn std::fmt::Display| StudyError::Figure { name: name.into(), what: e.to_string() };
    let svg = svg.map_err(|e| figure(&e))?;
    write(&dir.join(format!("{name}.svg")), &svg)?;
    // PNG is a convenience (needs system fonts); the SVG is the figure
    match plot::svg_to_png(&svg, 1.0) {
        Ok(png) => grid::storage::write_bytes_atomic(&dir.join(format!("{name}.png")), &png).map_err(|e| figure(&e)),
        Err(e) => {
            eprintln!("[casestudy] warning: {name}.png not written: {e}");
            Ok(())
        }
    }
}

fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n).map(|i| a + (b - a) * i as f64 / (n - 1) as f64).collect()
}

const STRATEGY_COLORS: [Rgb; 4] = [Rgb::BLUE, Rgb::BLACK, Rgb::RED, Rgb::GREEN];

/// A 2-D value table resampled on a display grid, read with the infinity
/// rule of the DP that computed it.
fn ct_field(t: &ValueTable, rule: dp::InfinityRule, title: &str) -> Field2 {
    let x = linspace(-12.0, 12.0, 193);
    let y = linspace(-6.0, 6.0, 97);
    Field2::from_fn(x, y, |a, b| guidance::view::read(t, rule, 0, &[a, b])).with_labels(
        title,
        "x1 position [ft]",
        "x2 velocity [ft/s]",
        "J [s]",
    )
}

fn phase_series(runs: &[(&str, &Run)]) -> Vec<Series> {
    runs.iter()
        .enumerate()
        .map(|(i, (name, r))| {
            let pts: Vec<(f64, f64)> = r.samples.iter().map(|s| (s.state[0], s.state[1])).collect();
            let mut s = Series::new(format!("{name} ({})", fmt_time(r)), pts).color(STRATEGY_COLORS[i % 4]);
            if i == 3 {
                s = s.dash(LineDash::Dashed);
            }
            s
        })
        .collect()
}

fn fmt_time(r: &Run) -> String {
    r.time_to_goal().map_or("no solution".into(), |t| format!("{t:.2} s"))
}

fn switching(amin: f64, amax: f64) -> Curve {
    let pts = linspace(-6.0, 6.0, 241)
        .into_iter()
        .map(|v| (if v >= 0.0 { v * v / (2.0 * amin) } else { v * v / (2.0 * amax) }, v))
        .filter(|(x, _)| x.abs() <= 12.0)
        .collect();
    Curve::new("switching curve", pts).color(Rgb::WHITE).dash(LineDash::Dashed)
}

#[allow(clippy::too_many_arguments)]
pub fn ct_figures(
    dir: &Path,
    coarse: &ValueTable,
    fine: &ValueTable,
    test1: &ValueTable,
    test2: &ValueTable,
    grids: &[(&str, &Run)],
    delayed: &[(&str, &Run)],
    runs1: &[(&str, &Run)],
    runs2: &[(&str, &Run)],
    rule: dp::InfinityRule,
) -> Result<(), StudyError> {
    let hm = |overlays: Vec<Curve>| HeatmapStyle { overlays, ..Default::default() };
    let fc = ct_field(coarse, rule, "Continuous double integrator: value function, coarse grid (Fig. 3-2)");
    save(dir, "di-ct-vf-coarse", plot::heatmap(&fc, &hm(vec![switching(-1.0, 1.0)])))?;
    let vf = VectorField::negative_gradient(&fc)
        .map_err(|e| StudyError::Figure { name: "di-ct-contour".into(), what: e.to_string() })?;
    let mut fcc = fc.clone();
    fcc.title = "Contours of J and -grad J (Fig. 3-3)".into();
    let sc = switching(-1.0, 1.0).color(Rgb::BLACK);
    save(
        dir,
        "di-ct-contour",
        plot::contour_with_vectors(
            &fcc,
            &[1.0, 2.0, 3.0, 4.0, 6.0, 8.0, 10.0, 12.0],
            Some(&vf),
            &ContourStyle { overlays: vec![sc], ..Default::default() },
        ),
    )?;
    let ff = ct_field(fine, rule, "Value function, fine grid (Fig. 3-7)");
    save(dir, "di-ct-vf-fine", plot::heatmap(&ff, &hm(vec![switching(-1.0, 1.0)])))?;
    let ds = |title: &str| DifferenceStyle {
        title: title.into(),
        value_label: "J difference [s]".into(),
        ..Default::default()
    };
    save(
        dir,
        "di-ct-diff-fine-coarse",
        plot::difference_map(&fc, &ff, &ds("Fine minus coarse grid value function (Fig. 3-7)")),
    )?;
    let ts = |title: &str| TrajectoryStyle {
        title: title.into(),
        x_label: "x1 position [ft]".into(),
        y_label: "x2 velocity [ft/s]".into(),
        goal: Some((0.0, 0.0)),
        tolerance: Some(0.1),
        equal_aspect: false,
        overlays: vec![switching(-1.0, 1.0).color(Rgb::GREY)],
        ..Default::default()
    };
    save(
        dir,
        "di-ct-traj-grids-lqr",
        plot::trajectories(
            &phase_series(grids),
            &ts("From (5 ft, 3 ft/s): coarse, fine and LQR (Figs. 3-5, 3-6, 3-8)"),
        ),
    )?;
    save(
        dir,
        "di-ct-traj-delayed",
        plot::trajectories(&phase_series(delayed), &ts("Delayed command near the switching curve (Fig. 3-9)")),
    )?;
    let f1 = ct_field(test1, rule, "Test 1 (v >= -2 ft/s): recalculated value function (Fig. 3-12)");
    save(dir, "di-ct-test1-vf", plot::heatmap(&f1, &hm(vec![])))?;
    save(
        dir,
        "di-ct-test1-diff",
        plot::difference_map(&ff, &f1, &ds("Test 1: recalculated minus nominal, fine grid (Fig. 3-12)")),
    )?;
    save(dir, "di-ct-test1-traj", plot::trajectories(&phase_series(runs1), &ts("Test 1 trajectories (Fig. 3-13)")))?;
    let f2 = ct_field(test2, rule, "Test 2 (-0.25 / 0.5 ft/s^2): recalculated value function (Fig. 3-14)");
    save(dir, "di-ct-test2-vf", plot::heatmap(&f2, &hm(vec![switching(-0.25, 0.5)])))?;
    save(
        dir,
        "di-ct-test2-diff",
        plot::difference_map(&ff, &f2, &ds("Test 2: recalculated minus nominal, fine grid (Fig. 3-14)")),
    )?;
    let mut t2 = ts("Test 2 trajectories (Fig. 3-15)");
    t2.overlays =
        vec![switching(-1.0, 1.0).color(Rgb::GREY), switching(-0.25, 0.5).color(Rgb::GREY).dash(LineDash::Dotted)];
    save(dir, "di-ct-test2-traj", plot::trajectories(&phase_series(runs2), &t2))
}

/// Value of every trim of `a` (rows, by velocity) over x, read through `view`.
fn ma_field(a: &Automaton, view: &dyn Fn(usize, f64) -> f64, title: &str) -> Field2 {
    let x = linspace(-20.0, 20.0, 401);
    let mut order: Vec<usize> = (0..a.n_trims()).collect();
    order.sort_by(|&i, &j| a.trims()[i].velocity.total_cmp(&a.trims()[j].velocity));
    // rows are trims by id (Appendix A numbers trims in order of velocity)
    let y: Vec<f64> = order.iter().map(|&i| a.trims()[i].id as f64).collect();
    let mut values = Vec::with_capacity(x.len() * y.len());
    for &q in &order {
        for &xv in &x {
            values.push(view(q, xv));
        }
    }
    Field2::new(x, y, values).with_labels(title, "position x [ft]", "trim id (ids increase with velocity)", "J [s]")
}

/// Phase-plane path of an MA run: maneuvers as constant-acceleration arcs, then coasting.
fn ma_path(a: &Automaton, run: &Run) -> Vec<(f64, f64)> {
    let mut pts = Vec::new();
    for (i, s) in run.samples.iter().enumerate() {
        let q = s.mode;
        let v0 = a.trims()[q].velocity;
        let x0 = s.state[0];
        pts.push((x0, v0));
        if let Some(k) = guidance::ma::label_maneuver(s.label) {
            let m = &a.maneuvers()[k];
            let v1 = a.trims()[a.target_index(k)].velocity;
            let acc = if m.duration_s > 0.0 { (v1 - v0) / m.duration_s } else { 0.0 };
            for j in 1..=20 {
                let v = v0 + (v1 - v0) * j as f64 / 20.0;
                let x = if acc != 0.0 { x0 + (v * v - v0 * v0) / (2.0 * acc) } else { x0 };
                pts.push((x, v));
            }
            // coast at v1 until the next sample
            if let Some(next) = run.samples.get(i + 1) {
                pts.push((next.state[0], v1));
            }
        }
    }
    pts
}

pub fn ma_figures(
    dir: &Path,
    nominal: &Automaton,
    nominal_goal: &Goal,
    nominal_sol: &Solution,
    recalcs: &[(String, Automaton, Solution)],
    traj_sets: &[(String, Automaton, Vec<Run>)],
    rule: dp::InfinityRule,
) -> Result<(), StudyError> {
    let nv = &nominal_sol.values;
    // every table read with the infinity rule of the DP that computed it
    let fnom = ma_field(
        nominal,
        &|q, x| guidance::view::read(nv, rule, q, &[x]),
        "MA double integrator: nominal value function (Fig. 3-16)",
    );
    save(dir, "di-ma-vf-nominal", plot::heatmap(&fnom, &HeatmapStyle::default()))?;
    // partition: next trim of the nominal policy (Fig. 4-2 in spirit)
    {
        let part = guidance::partition::next_trim(
            &guidance::MaProblem::new(
                nominal,
                nominal_sol.values.grid(),
                nominal_goal.clone(),
                guidance::CoastRule::ToNextNode,
                0.0,
            ),
            nominal_sol,
        );
        let n = nominal_sol.values.grid().len();
        let pts = nominal_sol.values.grid().axes()[0].points();
        let step = 10;
        let x: Vec<f64> = pts.iter().step_by(step).copied().collect();
        let y: Vec<f64> = nominal.trims().iter().map(|t| t.id as f64).collect();
        let mut cats = Vec::new();
        for q in 0..nominal.n_trims() {
            for i in (0..n).step_by(step) {
                let c = part[q * n + i];
                cats.push(if c == u32::MAX { None } else { Some(c as usize) });
            }
        }
        let names: Vec<String> =
            nominal.trims().iter().map(|t| format!("trim {} ({} ft/s)", t.id, t.velocity)).collect();
        let names_ref: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
        let field = CategoryField2 {
            x,
            y,
            categories: cats,
            title: "Nominal MA policy: next trim from each grid point (Fig. 4-2 in spirit)".into(),
            x_label: "position x [ft]".into(),
            y_label: "trim id (ids increase with velocity)".into(),
        };
        save(
            dir,
            "di-ma-partition",
            plot::partition_map(&field, &names_ref, &PartitionStyle { only_present: true, ..Default::default() }),
        )?;
    }
    let figs = [("3-18", "3-19"), ("3-20", "3-21"), ("3-22", "3-23")];
    for (i, (case, rcfg, sol)) in recalcs.iter().enumerate() {
        let rv = &sol.values;
        let map = ModeMap::between(nominal, rcfg);
        let view = ValueView::new(nv, &map).with_rule(rule);
        let fn_r = ma_field(rcfg, &|q, x| view.value(q, &[x]), "nominal");
        let fr = ma_field(
            rcfg,
            &|q, x| guidance::view::read(rv, rule, q, &[x]),
            &format!("{case}: recalculated value function (Fig. {})", figs[i].0),
        );
        save(dir, &format!("di-{case}-vf"), plot::heatmap(&fr, &HeatmapStyle::default()))?;
        save(
            dir,
            &format!("di-{case}-diff"),
            plot::difference_map(
                &fn_r,
                &fr,
                &DifferenceStyle {
                    title: format!("{case}: recalculated minus nominal (Fig. {})", figs[i].0),
                    value_label: "J difference [s]".into(),
                    ..Default::default()
                },
            ),
        )?;
    }
    for (i, (case, rcfg, runs)) in traj_sets.iter().enumerate() {
        let names = ["nominal", "reconfigured", "recalculated", "look-ahead"];
        let series: Vec<Series> = runs
            .iter()
            .enumerate()
            .map(|(k, r)| {
                let a = if k == 0 { nominal } else { rcfg };
                let mut s =
                    Series::new(format!("{} ({})", names[k], fmt_time(r)), ma_path(a, r)).color(STRATEGY_COLORS[k]);
                if k == 3 {
                    s = s.dash(LineDash::Dashed);
                }
                s
            })
            .collect();
        let style = TrajectoryStyle {
            title: format!("{case}: trajectories (Fig. {}{})", figs[i].1, if i == 2 { ", 3-24" } else { "" }),
            x_label: "position x [ft]".into(),
            y_label: "velocity (trim) [ft/s]".into(),
            goal: Some((0.0, 0.0)),
            tolerance: None,
            equal_aspect: false,
            ..Default::default()
        };
        save(dir, &format!("di-{case}-traj"), plot::trajectories(&series, &style))?;
    }
    Ok(())
}

/// Names of the strategies flown by the plane studies, in the order of their runs.
pub const PLANE_STRATEGIES: [&str; 5] =
    ["nominal", "reconfigured", "recalculated", "look-ahead", "partition look-ahead"];

/// One series per run of a plane study (nominal, reconfigured, recalculated, look-ahead,
/// partition look-ahead): the first two state components shifted by `offset` (the waypoint, so
/// the plot is in the start's frame), labelled with the time to the goal.
pub fn plane_series(runs: &[Run], offset: [f64; 2]) -> Vec<Series> {
    let colors = [Rgb::BLUE, Rgb::BLACK, Rgb::RED, Rgb::GREEN, Rgb::from_hex(0xE6_7E_22)];
    runs.iter()
        .enumerate()
        .map(|(k, r)| {
            let pts: Vec<(f64, f64)> =
                r.samples.iter().map(|s| (s.state[0] + offset[0], s.state[1] + offset[1])).collect();
            let time = r.time_to_goal().map_or("no solution".to_string(), |x| format!("{x:.2} s"));
            let mut s = Series::new(format!("{} ({time})", PLANE_STRATEGIES[k % 5]), pts).color(colors[k % 5]);
            if k >= 3 {
                s = s.dash(LineDash::Dashed);
            }
            s
        })
        .collect()
}

/// The path of a horizontal-plane run, shifted by `offset`: every coasting step integrated
/// (sampled every 0.25 s at most), so that a long coasting decision on an arc is drawn as the
/// arc, not its chord; maneuvers are drawn as chords.
pub fn horizontal_path(a: &Automaton, run: &Run, offset: [f64; 2]) -> Vec<(f64, f64)> {
    let k = a.kinematics();
    let mut pts = Vec::new();
    let mut out = [0.0; 3];
    for (i, s) in run.samples.iter().enumerate() {
        pts.push((s.state[0] + offset[0], s.state[1] + offset[1]));
        let Some(next) = run.samples.get(i + 1) else { break };
        let dt = next.t - s.t;
        if s.label == guidance::COAST && dt > 0.0 && s.state.len() == 3 {
            let n = (dt / 0.25).ceil() as usize;
            for j in 1..n {
                guidance::ma::coast(k, &a.trims()[s.mode], &s.state, dt * j as f64 / n as f64, &mut out);
                pts.push((out[0] + offset[0], out[1] + offset[1]));
            }
        }
    }
    pts
}

/// [`plane_series`] for horizontal-plane runs, each with the automaton it flew, drawn with
/// [`horizontal_path`].
pub fn horizontal_series(runs: &[(&Automaton, &Run)], offset: [f64; 2]) -> Vec<Series> {
    let colors = [Rgb::BLUE, Rgb::BLACK, Rgb::RED, Rgb::GREEN, Rgb::from_hex(0xE6_7E_22)];
    runs.iter()
        .enumerate()
        .map(|(k, (a, r))| {
            let time = r.time_to_goal().map_or("no solution".to_string(), |x| format!("{x:.2} s"));
            let mut s = Series::new(format!("{} ({time})", PLANE_STRATEGIES[k % 5]), horizontal_path(a, r, offset))
                .color(colors[k % 5]);
            if k >= 3 {
                s = s.dash(LineDash::Dashed);
            }
            s
        })
        .collect()
}
