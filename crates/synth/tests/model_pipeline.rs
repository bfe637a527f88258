//! From a linear-model file to an automaton (`synthesize_automaton`),
//! checked against references that do not come from the crate:
//!
//! * double integrator `|u| <= 1`: the minimum-time maneuver between two
//!   velocities is constant acceleration, so the synthesised automaton must
//!   equal the one the `constant-acceleration` maneuver model derives in
//!   closed form (duration `|dv|`, displacement `(v'^2 - v^2) / 2`);
//! * the longitudinal example (`examples/longitudinal-model.toml`): the
//!   model is symmetric under `gamma -> -gamma`, so mirrored maneuvers have
//!   the same duration and `dx` and opposite `dz`; level speed changes do not
//!   climb; displacements agree with an independent RK4 integration of the
//!   continuous model under the maneuver's held inputs; one step fewer is
//!   infeasible (minimum time).

use automaton::{Kinematics, ManeuverModel, Trim};
use nalgebra::{DMatrix, DVector};
use vfguide_synth::{feasible, parse_model, synthesize_automaton, LinearModel, ProblemSpec};

fn read(rel: &str) -> String {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    std::fs::read_to_string(root.join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

const DI: &str = r#"
format = "vfguide-linear-model/1"
name = "di"
kinematics = "line"
time = "continuous"
dt = 0.1
A = [[0.0, 1.0], [0.0, 0.0]]
B = [[0.0], [1.0]]
[position]
state = "x1"
[bounds]
state_min = [-1e6, -10.0]
state_max = [1e6, 10.0]
input_min = [-1.0]
input_max = [1.0]
[cost]
max_duration_s = 20.0
[[trim]]
id = 1
state = [0.0, -2.0]
input = [0.0]
[[trim]]
id = 2
state = [0.0, 0.0]
input = [0.0]
[[trim]]
id = 3
state = [0.0, 1.5]
input = [0.0]
[[trim]]
id = 4
state = [0.0, 4.0]
input = [0.0]
"#;

#[test]
fn double_integrator_matches_constant_acceleration() {
    let model = parse_model(DI, "di").unwrap();
    // Trim velocities come from the model (rate of the position state).
    let v: Vec<f64> = model.trims.iter().map(|t| t.velocity).collect();
    assert_eq!(v, vec![-2.0, 0.0, 1.5, 4.0]);
    let s = synthesize_automaton(&model, &|| {}).unwrap();
    assert_eq!(s.automaton.maneuvers().len(), 12);
    let ca = ManeuverModel::ConstantAcceleration { accel_min: -1.0, accel_max: 1.0 };
    for m in s.automaton.maneuvers() {
        let (a, b) = (s.automaton.trim(m.from).unwrap(), s.automaton.trim(m.to).unwrap());
        let exact = ca.derive(Kinematics::Line, &Trim::new(a.id, a.velocity), &Trim::new(b.id, b.velocity)).unwrap();
        assert!((m.duration_s - exact.duration_s).abs() < 1e-9, "{m:?} vs {exact:?}");
        assert!((m.displacement[0] - exact.displacement[0]).abs() < 1e-5, "{m:?} vs {exact:?}");
        assert!((m.cost - m.duration_s).abs() < 1e-12, "cost = duration for a minimum-time model");
    }
}

fn longitudinal() -> LinearModel {
    parse_model(&read("examples/longitudinal-model.toml"), "examples/longitudinal-model.toml").unwrap()
}

#[test]
fn longitudinal_example_is_symmetric_and_level_changes_do_not_climb() {
    let model = longitudinal();
    let s = synthesize_automaton(&model, &|| {}).unwrap();
    let a = &s.automaton;
    assert_eq!(a.n_trims(), 9);
    assert_eq!(s.unreachable().count(), 0, "every Table A.5 pair is reachable within 40 s");
    let mirror = |id: u32| {
        let t = a.trim(id).unwrap();
        a.trims().iter().find(|u| u.velocity == t.velocity && u.flight_path_deg == -t.flight_path_deg).map(|u| u.id)
    };
    let mut mirrored = 0;
    for m in a.maneuvers() {
        let (Some(f), Some(t)) = (mirror(m.from), mirror(m.to)) else { continue };
        let Some(k) = a.maneuver_between(f, t) else { continue };
        let n = &a.maneuvers()[k];
        mirrored += 1;
        assert!((m.duration_s - n.duration_s).abs() < 1e-9, "{m:?} / {n:?}");
        assert!((m.displacement[0] - n.displacement[0]).abs() < 1e-3, "{m:?} / {n:?}");
        assert!((m.displacement[1] + n.displacement[1]).abs() < 1e-3, "{m:?} / {n:?}");
        let (tf, tt) = (a.trim(m.from).unwrap(), a.trim(m.to).unwrap());
        if tf.flight_path_deg == 0.0 && tt.flight_path_deg == 0.0 {
            assert!(m.displacement[1].abs() < 1e-3, "level speed change climbs: {m:?}");
        }
        // The forward distance is bounded by the speed bounds (250 .. 550 ft/s, |gamma| <= 15 deg).
        let cos = 15f64.to_radians().cos();
        assert!(m.displacement[0] <= 550.0 * m.duration_s + 1e-6, "{m:?}");
        assert!(m.displacement[0] >= 250.0 * cos * m.duration_s, "{m:?}");
    }
    assert!(mirrored >= 60, "{mirrored} mirrored pairs checked");
}

/// RK4 of the continuous model with the LP's input held over each step.
fn rk4_displacement(model: &LinearModel, states0: &[f64], inputs: &[Vec<f64>]) -> [f64; 2] {
    let (a, b) = (model.a_continuous.as_ref().unwrap(), model.b_continuous.as_ref().unwrap());
    let n = a.nrows();
    // Augmented state: model states, then x and z.
    let f = |x: &DVector<f64>, u: &DVector<f64>| {
        let s = x.rows(0, n).into_owned();
        let ds = a * &s + b * u;
        let (v, g) = (s[0], s[2].to_radians());
        let mut out = DVector::zeros(n + 2);
        out.rows_mut(0, n).copy_from(&ds);
        out[n] = v * g.cos();
        out[n + 1] = v * g.sin();
        out
    };
    let mut x = DVector::zeros(n + 2);
    x.rows_mut(0, n).copy_from(&DVector::from_column_slice(states0));
    let sub = 50;
    let h = model.dt / sub as f64;
    for u in inputs {
        let u = DVector::from_column_slice(u);
        for _ in 0..sub {
            let k1 = f(&x, &u);
            let k2 = f(&(&x + &k1 * (h / 2.0)), &u);
            let k3 = f(&(&x + &k2 * (h / 2.0)), &u);
            let k4 = f(&(&x + &k3 * h), &u);
            x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        }
    }
    [x[n], x[n + 1]]
}

#[test]
fn longitudinal_displacements_match_rk4_and_times_are_minimal() {
    let model = longitudinal();
    assert_eq!(model.state_names, ["v", "v_dot", "gamma", "gamma_dot"]);
    let s = synthesize_automaton(&model, &|| {}).unwrap();
    for p in s.pairs.iter().step_by(7) {
        let (lp, m) = (p.lp.as_ref().unwrap(), p.maneuver.as_ref().unwrap());
        let d = rk4_displacement(&model, &lp.trajectory.states[0], &lp.trajectory.inputs);
        for k in 0..2 {
            assert!(
                (d[k] - m.displacement[k]).abs() < 1e-6 * (1.0 + d[k].abs()) + 1e-5,
                "{} -> {}: rk4 {d:?} vs {:?}",
                p.from,
                p.to,
                m.displacement
            );
        }
        // Bounds hold along the trajectory.
        for x in &lp.trajectory.states {
            for i in 0..4 {
                assert!(x[i] >= model.state_min[i] - 1e-6 && x[i] <= model.state_max[i] + 1e-6, "{x:?}");
            }
        }
        // One step fewer is infeasible.
        let (from, to) =
            (model.trims.iter().find(|t| t.id == p.from).unwrap(), model.trims.iter().find(|t| t.id == p.to).unwrap());
        let mut spec =
            ProblemSpec::new(DMatrix::clone(&model.a), model.b.clone(), from.state.clone(), to.state.clone(), model.dt);
        spec.x_min = model.state_min.clone();
        spec.x_max = model.state_max.clone();
        spec.u_min = model.input_min.clone();
        spec.u_max = model.input_max.clone();
        let problem = spec.check().unwrap();
        assert!(feasible(&problem, lp.steps).unwrap().is_some());
        assert!(feasible(&problem, lp.steps - 1).unwrap().is_none(), "{} -> {}: N - 1 feasible", p.from, p.to);
    }
}

#[test]
fn model_errors_name_the_item_and_what_is_valid() {
    let cases: &[(&str, &str, &str)] = &[
        ("format = \"vfguide-linear-model/1\"", "format = \"vfguide-linear-model/2\"", "this reader understands"),
        ("kinematics = \"line\"", "kinematics = \"plane\"", "valid: \"line\""),
        ("state = \"x1\"", "state = \"pos\"", "is not a state; valid: x1, x2"),
        ("dt = 0.1", "dt = 0.0", "`dt` = 0"),
        ("input = [0.0]\n[[trim]]\nid = 3", "input = [0.0]\n[[trim]]\nid = 2", "id used twice"),
        ("state = [0.0, 4.0]", "state = [0.0, 11.0]", "outside the bounds"),
        ("id = 1\n", "id = 1\nvelocity = -1.0\n", "velocity = -1 contradicts the model, which gives -2"),
        ("max_duration_s = 20.0", "max_duration_s = 20.0\nfuel = -1.0", "`cost.fuel` = -1"),
        ("[[trim]]\nid = 4", "[[trim]]\nid = 4\nto = [9]", "`to` names 9"),
        // found by `cargo xtask fuzz` (model target, seed 23): nalgebra's matrix exponential
        // panicked on these instead of an error
        (
            "A = [[0.0, 1.0], [0.0, 0.0]]",
            "A = [[0.0, 1.0], [0.0, -1e308]]",
            "`A` times `dt` = 0.1 s has one-norm 1.000e307",
        ),
        ("B = [[0.0], [1.0]]", "B = [[0.0], [2e5]]", "`B` times `dt` = 0.1 s has one-norm 2.000e4"),
        (
            "A = [[0.0, 1.0], [0.0, 0.0]]",
            "A = [[0.0, 1.0], [0.0, 8000.0]]",
            "the zero-order hold of `A` over `dt` = 0.1 s overflows",
        ),
    ];
    for (from, to, expect) in cases {
        assert!(DI.contains(from), "case {from:?} does not apply");
        let text = DI.replacen(from, to, 1);
        let e = parse_model(&text, "m.toml").unwrap_err().to_string();
        assert!(e.starts_with("invalid linear model m.toml") && e.contains(expect), "{to:?}: {e}");
    }
    // TOML-level errors carry the line.
    let e = parse_model(&DI.replace("[position]\nstate", "[position]\nstat"), "m.toml").unwrap_err();
    assert_eq!(e.line, Some(10), "{e}");
}
