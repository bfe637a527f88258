//! Developer overrides: environment variables that change what a case study
//! computes (grids, DP settings, solver sweeps). This is the one list of them.
//!
//! They exist to explore settings without editing code. A run with any of
//! them set is not the committed study: `cargo xtask casestudy --bless`
//! refuses to run, and `results.json` records every override in effect
//! (`"overrides": {"NAME": "value"}`, empty when none). Variables that only
//! print diagnostics (`VFG_DEBUG`, `VFG_DEBUG_PLANE`) are not overrides and
//! are listed in [`DIAGNOSTICS`].

use std::collections::BTreeMap;

/// One override.
#[derive(Debug, Clone, Copy)]
pub struct Override {
    /// Environment variable.
    pub name: &'static str,
    /// What it changes.
    pub what: &'static str,
}

/// Longitudinal study: `min_weight,period_s` (the infinity rule, 1 = strict,
/// and the guidance decision period, s).
pub const VFG_LONG: &str = "VFG_LONG";
/// Double integrator, continuous model, coarse grid:
/// `inner1,max1,inner2,max2,ratio,step` (ft, ft, ft/s, ft/s, -, s).
pub const VFG_CT_COARSE: &str = "VFG_CT_COARSE";
/// As [`VFG_CT_COARSE`] for the fine grid.
pub const VFG_CT_FINE: &str = "VFG_CT_FINE";

/// Every override.
pub const OVERRIDES: &[Override] = &[
    Override { name: VFG_LONG, what: "longitudinal study: infinity rule min_weight and decision period, s" },
    Override { name: VFG_CT_COARSE, what: "double integrator: coarse continuous-model grid and DP step" },
    Override { name: VFG_CT_FINE, what: "double integrator: fine continuous-model grid and DP step" },
    Override {
        name: guidance::plane::PE_SWEEPS_ENV,
        what: "horizontal-plane kernel: policy-evaluation sweeps between Bellman sweeps",
    },
];

/// Variables that only print diagnostics (they change no number).
pub const DIAGNOSTICS: &[&str] = &["VFG_DEBUG", "VFG_DEBUG_PLANE"];

/// The value of override `name` if set. Study code reads overrides only
/// through here, so an override cannot be missing from [`OVERRIDES`].
///
/// # Panics
/// If `name` is not in [`OVERRIDES`] (a programming error, caught by tests).
pub fn var(name: &str) -> Option<String> {
    assert!(OVERRIDES.iter().any(|o| o.name == name), "{name} is not listed in xtask/src/overrides.rs");
    std::env::var(name).ok()
}

/// The overrides set in `env` (name -> value), sorted by name.
pub fn active_in(env: impl IntoIterator<Item = (String, String)>) -> BTreeMap<String, String> {
    env.into_iter().filter(|(k, _)| OVERRIDES.iter().any(|o| o.name == k)).collect()
}

/// The diagnostic variables set in this process's environment (they change
/// no number and are not recorded).
pub fn diagnostics() -> Vec<&'static str> {
    DIAGNOSTICS.iter().copied().filter(|d| std::env::var_os(d).is_some()).collect()
}

/// The overrides set in this process's environment.
pub fn active() -> BTreeMap<String, String> {
    active_in(std::env::vars_os().filter_map(|(k, v)| Some((k.into_string().ok()?, v.to_string_lossy().into_owned()))))
}

/// Error unless no override is set: `--bless` must record the committed
/// studies, not a developer's variation of them.
pub fn refuse_bless(active: &BTreeMap<String, String>) -> Result<(), String> {
    if active.is_empty() {
        return Ok(());
    }
    let what = |k: &str| OVERRIDES.iter().find(|o| o.name == k).map_or("", |o| o.what);
    let set: Vec<String> = active.iter().map(|(k, v)| format!("{k}={v:?}: {}", what(k))).collect();
    Err(format!(
        "refusing to --bless while developer overrides are set ({}): the fixtures must record the committed \
         studies; unset them (e.g. `env -u {} cargo xtask casestudy --bless`)",
        set.join(", "),
        active.keys().next().map(String::as_str).unwrap_or_default()
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
        pairs.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect()
    }

    #[test]
    fn bless_is_refused_while_an_override_is_set() {
        let a = active_in(env(&[("VFG_LONG", "1,0.5"), ("PATH", "/bin"), ("VFG_DEBUG", "1")]));
        assert_eq!(a.len(), 1);
        let e = refuse_bless(&a).unwrap_err();
        assert!(e.contains("VFG_LONG=\"1,0.5\"") && e.contains("refusing to --bless"), "{e}");
        // diagnostics only are fine
        assert!(refuse_bless(&active_in(env(&[("VFG_DEBUG", "1"), ("VFG_DEBUG_PLANE", "")]))).is_ok());
        let all = active_in(env(&[("VFG_CT_FINE", "x"), ("VFG_PLANE_PE", "3"), ("VFG_CT_COARSE", "y")]));
        assert_eq!(all.keys().collect::<Vec<_>>(), ["VFG_CT_COARSE", "VFG_CT_FINE", "VFG_PLANE_PE"]);
    }

    /// Every `VFG_` variable named in the sources is listed here, as an
    /// override or as a diagnostic: the list cannot fall behind the code.
    #[test]
    fn every_vfg_variable_in_the_sources_is_listed() {
        let root = crate::project_root();
        let mut found = std::collections::BTreeSet::new();
        let mut stack = vec![root.join("xtask/src"), root.join("crates")];
        while let Some(d) = stack.pop() {
            for e in std::fs::read_dir(&d).unwrap().flatten() {
                let p = e.path();
                if p.is_dir() {
                    stack.push(p);
                } else if p.extension().is_some_and(|x| x == "rs") {
                    let text = std::fs::read_to_string(&p).unwrap();
                    for (i, _) in text.match_indices("\"VFG_") {
                        let name: String =
                            text[i + 1..].chars().take_while(|c| c.is_ascii_uppercase() || *c == '_').collect();
                        if name != "VFG_" {
                            found.insert(name);
                        }
                    }
                }
            }
        }
        assert!(found.contains("VFG_LONG") && found.contains("VFG_PLANE_PE"), "{found:?}");
        for name in &found {
            let listed = OVERRIDES.iter().any(|o| o.name == name) || DIAGNOSTICS.contains(&name.as_str());
            assert!(listed, "{name} is read in the sources but not listed in xtask/src/overrides.rs");
        }
    }

    #[test]
    #[should_panic(expected = "not listed")]
    fn an_unlisted_override_cannot_be_read() {
        let _ = var(&format!("VFG_{}", "SOMETHING_ELSE"));
    }
}
