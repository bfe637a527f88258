//! Degenerate grid specs are clear errors naming the file and the axis
//! (issue 9, numerical hygiene), through the library parser `vfguide solve` uses.

use vfguide_cli::files::parse_grid;

fn spec(axis: &str, extra: &str) -> String {
    format!("format = \"vfguide-grid/1\"\n{extra}\n[[axis]]\n{axis}\n")
}

fn err(text: &str) -> String {
    match parse_grid(text, "g.toml") {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn empty_and_one_point_axes_are_errors_naming_the_axis() {
    for axis in [
        "kind = \"uniform\"\nname = \"x [ft]\"\nmin = -1.0\nmax = 1.0\nn = 1",
        "kind = \"uniform\"\nname = \"x [ft]\"\nmin = -1.0\nmax = 1.0\nn = 0",
        "kind = \"explicit\"\nname = \"x [ft]\"\npoints = []",
        "kind = \"explicit\"\nname = \"x [ft]\"\npoints = [0.0]",
        "kind = \"periodic\"\nname = \"x [ft]\"\nmin = 0.0\nperiod = 360.0\nn = 1",
    ] {
        let e = err(&spec(axis, ""));
        assert!(e.contains("g.toml") && e.contains("x [ft]") && e.contains("at least 2 points"), "{axis}: {e}");
    }
    let e = err("format = \"vfguide-grid/1\"\n");
    assert!(e.contains("g.toml") && e.contains("no [[axis]]"), "{e}");
}

#[test]
fn a_coasting_step_of_zero_is_an_error() {
    let axis = "kind = \"uniform\"\nmin = -1.0\nmax = 1.0\nn = 3";
    for c in ["coast_s = 0.0", "coast_s = -0.0", "coast_s = -1.0", "coast_s = nan", "coast_s = inf"] {
        let e = err(&spec(axis, c));
        assert!(e.contains("g.toml") && e.contains("coast_s") && e.contains("> 0 s"), "{c}: {e}");
    }
}

#[test]
fn an_axis_too_large_to_allocate_is_an_error() {
    let e = err(&spec("kind = \"uniform\"\nname = \"x [ft]\"\nmin = -1.0\nmax = 1.0\nn = 4294967295", ""));
    assert!(e.contains("g.toml") && e.contains("x [ft]") && e.contains("at most"), "{e}");
}

#[test]
fn an_unknown_or_unsupported_read_rule_is_an_error() {
    let axis = "kind = \"uniform\"\nmin = -1.0\nmax = 1.0\nn = 3";
    let e = err(&spec(axis, "reads = \"sharp\""));
    assert!(e.contains("g.toml") && e.contains("`reads` = \"sharp\"") && e.contains("\"blend\" or \"causal\""), "{e}");
    let e = err(&spec(axis, "reads = \"causal\"\ninfinity = \"renormalize\""));
    assert!(e.contains("g.toml") && e.contains("needs `infinity` = \"strict\""), "{e}");
    let ok = parse_grid(&spec(axis, "reads = \"causal\""), "g.toml").unwrap();
    assert_eq!(ok.spec.reads_rule(std::path::Path::new("g.toml")).unwrap(), guidance::Reads::Causal);
}

#[test]
fn an_unknown_goal_arrival_is_an_error() {
    let axis = "kind = \"uniform\"\nmin = -1.0\nmax = 1.0\nn = 3";
    let e = err(&spec(axis, "goal = { arrival = \"center\" }"));
    assert!(e.contains("g.toml") && e.contains("`goal.arrival` = \"center\"") && e.contains("\"set\""), "{e}");
    assert!(e.contains("\"pose\""), "{e}");
    let path = std::path::Path::new("g.toml");
    let ok = parse_grid(&spec(axis, "goal = { arrival = \"pose\" }"), "g.toml").unwrap();
    assert_eq!(ok.spec.arrival_rule(path).unwrap(), guidance::Arrival::Pose);
    let default = parse_grid(&spec(axis, ""), "g.toml").unwrap();
    assert_eq!(default.spec.arrival_rule(path).unwrap(), guidance::Arrival::Set);
}
