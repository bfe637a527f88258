//! Degenerate automata are clear errors naming the item, never panics or
//! silently wrong problems (issue 9, numerical hygiene).

use vfguide_automaton::{apply_edits, parse_spec, Edit, Maneuver};

const PLANE: &str = r#"
format = "vfguide-automaton/1"
name = "plane"
kinematics = "KIN"
[[trim]]
id = 1
velocity = V1
[[trim]]
id = 2
velocity = 50.0
[[maneuver]]
from = 1
to = 2
duration_s = DUR
displacement = DISP
heading_change_deg = HDG
[[maneuver]]
from = 2
to = 1
duration_s = 1.0
displacement = DISP1
"#;

fn plane(kin: &str, v1: &str, dur: &str, disp: &str, hdg: &str) -> String {
    let d1 = if kin == "line" { "[1.0]" } else { "[1.0, 0.0]" };
    PLANE
        .replace("KIN", kin)
        .replace("V1", v1)
        .replace("DUR", dur)
        .replace("DISP1", d1)
        .replace("DISP", disp)
        .replace("HDG", hdg)
}

#[test]
fn a_zero_velocity_trim_in_a_plane_is_an_error_naming_the_trim() {
    for kin in ["vertical-plane", "horizontal-plane"] {
        for v in ["0.0", "-0.0", "-50.0"] {
            let e = parse_spec(&plane(kin, v, "1.0", "[1.0, 0.0]", "0.0"), "p.toml").unwrap_err().to_string();
            assert!(e.contains("p.toml") && e.contains("trim 1") && e.contains("velocity"), "{kin}, {v}: {e}");
            assert!(e.contains("> 0 ft/s"), "{e}");
        }
        assert!(parse_spec(&plane(kin, "50.0", "1.0", "[1.0, 0.0]", "0.0"), "p.toml").is_ok());
    }
    // on a line a trim at rest is the double integrator's goal trim
    assert!(parse_spec(&plane("line", "0.0", "1.0", "[1.0]", "0.0"), "l.toml").is_ok());
}

#[test]
fn a_zero_length_maneuver_that_moves_is_an_error_naming_the_maneuver() {
    for (kin, disp, hdg) in [
        ("line", "[3.0]", "0.0"),
        ("vertical-plane", "[0.0, 2.0]", "0.0"),
        ("horizontal-plane", "[5.0, 0.0]", "0.0"),
        ("horizontal-plane", "[0.0, 0.0]", "90.0"),
    ] {
        let e = parse_spec(&plane(kin, "50.0", "0.0", disp, hdg), "z.toml").unwrap_err().to_string();
        assert!(e.contains("z.toml") && e.contains("maneuver 1 -> 2") && e.contains("0 s"), "{kin}: {e}");
    }
    // a zero-time switch (no displacement, no heading change) is fine: the
    // lateral automata are built from them
    assert!(parse_spec(&plane("horizontal-plane", "50.0", "0.0", "[0.0, 0.0]", "0.0"), "s.toml").is_ok());
}

#[test]
fn an_edit_cannot_add_a_zero_length_maneuver_that_moves() {
    let a = parse_spec(&plane("line", "10.0", "1.0", "[1.0]", "0.0"), "l.toml").unwrap();
    let a = apply_edits(&a, &[Edit::RemoveManeuver { from: 1, to: 2 }]).unwrap();
    let m = Maneuver {
        from: 1,
        to: 2,
        duration_s: 0.0,
        cost: 0.0,
        displacement: vec![4.0],
        heading_change_deg: 0.0,
        derived: false,
    };
    let e = apply_edits(&a, &[Edit::AddManeuver(m)]).unwrap_err().to_string();
    assert!(e.contains("maneuver 1 -> 2") && e.contains("displacement of 4 ft"), "{e}");
}
