//! Running `vfguide` as a child process: build, solve (timed, peak memory),
//! query and plan.

use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use crate::project_root;

/// What a finished child left.
pub struct Finished {
    /// Exit code (`None`: killed by a signal).
    pub code: Option<i32>,
    /// Everything it printed on stdout.
    pub stdout: String,
    /// Everything it printed on stderr.
    pub stderr: String,
    /// Wall-clock time from spawn to exit, s.
    pub wall_s: f64,
    /// Peak resident set size of the child, KiB (`wait4` rusage).
    pub max_rss_kib: u64,
}

impl Finished {
    /// `what` failed: its exit status and stderr.
    pub fn failure(&self, what: &str) -> String {
        let status = match self.code {
            Some(c) => format!("exit code {c}"),
            None => "killed by a signal".to_string(),
        };
        format!("{what} failed ({status}); its stderr:\n{}", self.stderr.trim_end())
    }
}

fn describe(cmd: &Command) -> String {
    let args: Vec<String> = cmd.get_args().map(|a| a.to_string_lossy().into_owned()).collect();
    format!("{} {}", cmd.get_program().to_string_lossy(), args.join(" "))
}

/// Run `cmd` to its end with stdin closed, reaping it with `wait4` so that
/// its own peak memory (not the largest of all children so far, as
/// `getrusage(RUSAGE_CHILDREN)` would give) is measured.
pub fn run_measured(mut cmd: Command) -> Result<Finished, String> {
    let name = describe(&cmd);
    cmd.stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped());
    let t0 = Instant::now();
    let mut child = cmd.spawn().map_err(|e| format!("cannot start `{name}`: {e}"))?;
    let pid = child.id() as libc::pid_t;
    let mut err = child.stderr.take().expect("piped stderr");
    let err_thread = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = err.read_to_string(&mut s);
        s
    });
    let mut stdout = String::new();
    let mut out = child.stdout.take().expect("piped stdout");
    let _ = out.read_to_string(&mut stdout);
    let stderr = err_thread.join().unwrap_or_default();
    let mut status: libc::c_int = 0;
    // SAFETY: an all-zero rusage is a valid value; wait4 fills it in.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: pid is our own unreaped child, the pointers are to live locals.
    let r = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    let wall_s = t0.elapsed().as_secs_f64();
    if r != pid {
        return Err(format!("waiting for `{name}` failed: {}", std::io::Error::last_os_error()));
    }
    let code = libc::WIFEXITED(status).then(|| libc::WEXITSTATUS(status));
    Ok(Finished { code, stdout, stderr, wall_s, max_rss_kib: usage.ru_maxrss.max(0) as u64 })
}

/// The `vfguide` release binary, built first unless `no_build`.
pub fn vfguide(no_build: bool) -> Result<PathBuf, String> {
    let root = project_root();
    let target = std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| root.join("target"));
    let bin = target.join("release").join(format!("vfguide{}", std::env::consts::EXE_SUFFIX));
    if !no_build {
        let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
        let mut cmd = Command::new(cargo);
        cmd.current_dir(&root).args(["build", "--release", "-p", "vfguide-cli"]);
        eprintln!("building vfguide: cargo build --release -p vfguide-cli");
        let f = run_measured(cmd)?;
        if f.code != Some(0) {
            return Err(f.failure("cargo build --release -p vfguide-cli"));
        }
    }
    if !bin.is_file() {
        return Err(format!(
            "{}: no vfguide binary (build it with cargo build --release -p vfguide-cli)",
            bin.display()
        ));
    }
    Ok(bin)
}

/// `vfguide query vf`: the value at each `(trim, [x, y, psi])`, `None`
/// where it is not finite (unreachable or outside the grid).
pub fn query(bin: &Path, vf: &Path, trim: u32, states: &[[f64; 3]]) -> Result<Vec<Option<f64>>, String> {
    let what = format!("vfguide query {}", vf.display());
    let mut child = Command::new(bin)
        .arg("query")
        .arg(vf)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start `{what}`: {e}"))?;
    let mut stdin = child.stdin.take().expect("piped stdin");
    let input: String =
        states.iter().map(|s| format!("{{\"trim\": {trim}, \"state\": [{}, {}, {}]}}\n", s[0], s[1], s[2])).collect();
    let writer = std::thread::spawn(move || stdin.write_all(input.as_bytes()));
    let out = BufReader::new(child.stdout.take().expect("piped stdout"));
    let mut costs = Vec::with_capacity(states.len());
    let mut bad = None;
    for (i, line) in out.lines().enumerate() {
        let line = line.map_err(|e| format!("{what}: reading its output: {e}"))?;
        match parse_cost(&line) {
            Ok(c) => costs.push(c),
            Err(e) if bad.is_none() => bad = Some(format!("{what}: answer {} (state {:?}): {e}", i + 1, states.get(i))),
            Err(_) => {}
        }
    }
    let _ = writer.join();
    let f = child.wait_with_output().map_err(|e| format!("{what}: {e}"))?;
    if !f.status.success() {
        return Err(format!("{what} failed ({}); its stderr:\n{}", f.status, String::from_utf8_lossy(&f.stderr)));
    }
    if let Some(b) = bad {
        return Err(b);
    }
    if costs.len() != states.len() {
        return Err(format!("{what}: {} answers to {} queries", costs.len(), states.len()));
    }
    Ok(costs)
}

fn parse_cost(line: &str) -> Result<Option<f64>, String> {
    let v: serde_json::Value = serde_json::from_str(line).map_err(|e| format!("not JSON ({e}): `{line}`"))?;
    if let Some(e) = v.get("error") {
        return Err(format!("error {e}"));
    }
    match v.get("cost") {
        Some(serde_json::Value::Null) => Ok(None),
        Some(c) => c.as_f64().map(Some).ok_or_else(|| format!("cost is not a number: `{line}`")),
        None => Err(format!("no \"cost\": `{line}`")),
    }
}

/// One flown run.
#[derive(Debug, Clone)]
pub struct Flight {
    /// `reached`, `no-solution` or `time-limit`.
    pub outcome: String,
    /// Time to the goal, s (reached runs).
    pub time_s: Option<f64>,
    /// The last state of the trajectory.
    pub final_state: Vec<f64>,
}

/// `vfguide plan --vf vf --from x,y,psi --trim trim --json`.
pub fn plan(bin: &Path, vf: &Path, trim: u32, s: [f64; 3]) -> Result<Flight, String> {
    let mut cmd = Command::new(bin);
    cmd.arg("plan").arg("--vf").arg(vf).arg("--from").arg(format!("{},{},{}", s[0], s[1], s[2]));
    cmd.args(["--trim", &trim.to_string(), "--json"]);
    let what = describe(&cmd);
    let f = run_measured(cmd)?;
    if !matches!(f.code, Some(0 | 1)) {
        return Err(f.failure(&format!("`{what}`")));
    }
    let v: serde_json::Value =
        serde_json::from_str(&f.stdout).map_err(|e| format!("`{what}`: its output is not JSON: {e}"))?;
    let outcome = v["outcome"].as_str().ok_or_else(|| format!("`{what}`: no \"outcome\" in its output"))?;
    let final_state = v["samples"]
        .as_array()
        .and_then(|s| s.last())
        .and_then(|p| p["state"].as_array())
        .map(|st| st.iter().filter_map(|x| x.as_f64()).collect())
        .unwrap_or_default();
    Ok(Flight { outcome: outcome.to_string(), time_s: v["time_s"].as_f64(), final_state })
}
