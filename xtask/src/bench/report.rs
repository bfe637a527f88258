//! The printed table and the JSON records of `cargo xtask bench lateral`.

use std::fmt::Write as _;
use std::path::Path;

use super::lateral::GridRecord;

/// A measurement of another tool quoted from the issue (not run here).
struct Peer {
    tool: &'static str,
    grid: &'static str,
    goal: &'static str,
    wall_s: f64,
    median_pct: f64,
    p95_pct: f64,
}

/// The peer rows of the issue: quoted measurements of other tools, relative
/// errors against the Dubins time to the exact goal pose.
const PEERS: [Peer; 5] = [
    Peer {
        tool: "hj_reachability 0.7 (JAX, WENO high)",
        grid: "161x161x72",
        goal: "10/5",
        wall_s: 264.0,
        median_pct: 13.3,
        p95_pct: 39.1,
    },
    Peer {
        tool: "hj_reachability 0.7 (JAX, WENO high)",
        grid: "161x161x72",
        goal: "50/5",
        wall_s: 227.0,
        median_pct: 1.6,
        p95_pct: 4.3,
    },
    Peer {
        tool: "hj_reachability 0.7 (JAX, WENO high)",
        grid: "81x81x36",
        goal: "100/10",
        wall_s: 10.1,
        median_pct: 0.8,
        p95_pct: 3.1,
    },
    Peer {
        tool: "HFM (Mirebeau, C++, Dubins2, 1 thread)",
        grid: "161x161x72",
        goal: "point",
        wall_s: 9.8,
        median_pct: 2.6,
        p95_pct: 4.4,
    },
    Peer {
        tool: "HFM (Mirebeau, C++, Dubins2, 1 thread)",
        grid: "321x321x96",
        goal: "point",
        wall_s: 72.0,
        median_pct: 0.83,
        p95_pct: 3.0,
    },
];

const HEAD: [&str; 14] = [
    "grid",
    "goal ft/deg",
    "points/trim",
    "sweeps",
    "wall s",
    "peak MiB",
    "file MiB",
    "median %",
    "p95 %",
    "median % set",
    "p95 % set",
    "finite",
    "flown reached",
    "flown median %",
];

fn pct(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| format!("{:.2}", 100.0 * v))
}

fn share(v: f64) -> String {
    format!("{:.1} %", 100.0 * v)
}

fn tol(v: f64) -> String {
    format!("{}", (v * 1e6).round() / 1e6)
}

fn row(r: &GridRecord) -> [String; 14] {
    let (reached, flown_median) = match &r.flown {
        Some(f) => (format!("{} of {}", share(f.reached_share), f.n), pct(f.median_rel_excess)),
        None => ("-".into(), "-".into()),
    };
    [
        r.grid.clone(),
        format!("{}/{}", tol(r.goal_tolerance_ft), tol(r.heading_tolerance_deg)),
        r.points_per_trim.to_string(),
        r.sweeps.to_string(),
        format!("{:.2}", r.wall_s),
        format!("{:.1}", r.peak_rss_mib),
        format!("{:.2}", r.file_bytes as f64 / (1024.0 * 1024.0)),
        pct(r.median_rel_err),
        pct(r.p95_rel_err),
        pct(r.median_rel_err_set_goal),
        pct(r.p95_rel_err_set_goal),
        share(r.finite_share),
        reached,
        flown_median,
    ]
}

fn peer_row(p: &Peer) -> [String; 14] {
    let dash = || "-".to_string();
    [
        format!("[quoted] {}", p.tool),
        p.goal.to_string(),
        p.grid.to_string(),
        dash(),
        format!("{:.1}", p.wall_s),
        dash(),
        dash(),
        format!("{:.2}", p.median_pct),
        format!("{:.2}", p.p95_pct),
        dash(),
        dash(),
        dash(),
        dash(),
        dash(),
    ]
}

fn render(out: &mut String, rows: &[[String; 14]], widths: &[usize; 14]) {
    for r in rows {
        let cells: Vec<String> = r
            .iter()
            .zip(widths)
            .enumerate()
            .map(|(k, (c, &w))| if k == 0 { format!("{c:<w$}") } else { format!("{c:>w$}") })
            .collect();
        let _ = writeln!(out, "{}", cells.join("  ").trim_end());
    }
}

/// The table: one row per measured grid, then the quoted peer rows.
pub fn table(records: &[GridRecord]) -> String {
    let head: [String; 14] = HEAD.map(String::from);
    let ours: Vec<[String; 14]> = records.iter().map(row).collect();
    let peers: Vec<[String; 14]> = PEERS.iter().map(peer_row).collect();
    let mut widths = [0usize; 14];
    for r in std::iter::once(&head).chain(&ours).chain(&peers) {
        for (w, c) in widths.iter_mut().zip(r) {
            *w = (*w).max(c.chars().count());
        }
    }
    let rule = "-".repeat(widths.iter().sum::<usize>() + 2 * (widths.len() - 1));
    let mut out = String::new();
    let _ = writeln!(
        out,
        "lateral value functions vs exact Dubins times ({} start poses, trim 2)",
        records.first().map_or(0, |r| r.poses)
    );
    render(&mut out, std::slice::from_ref(&head), &widths);
    let _ = writeln!(out, "{rule}");
    render(&mut out, &ours, &widths);
    let _ = writeln!(out, "{rule}");
    let _ = writeln!(out, "quoted measurements of other tools from the issue (NOT run here; their machine, errors vs the Dubins time to the goal pose):");
    render(&mut out, &peers, &widths);
    let _ = writeln!(
        out,
        "median/p95 %: |value / dubins_s - 1| over the poses with a finite value; \"set\": against the exact time to the goal set \
         the grid is solved for; finite: share of poses with a finite value; flown: vfguide plan from the first N poses, \
         median of time / dubins_s - 1 over the reached runs"
    );
    out
}

/// Write the records as a JSON array to `path`.
pub fn write_json(path: &Path, records: &[GridRecord]) -> Result<(), String> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: cannot create the folder: {e}", dir.display()))?;
    }
    let text = serde_json::to_string_pretty(records).map_err(|e| format!("JSON: {e}"))?;
    grid::storage::write_bytes_atomic(path, (text + "\n").as_bytes()).map_err(|e| e.to_string())
}
