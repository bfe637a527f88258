//! `vfguide plot`: figures of value functions, differences, partitions and trajectories.

use std::collections::HashMap;
use std::path::Path;

use automaton::{Automaton, Kinematics};
use grid::ValueTable;
use guidance::ma::label_maneuver;
use guidance::{ModeMap, ValueFile};
use plot::{
    difference_map, heatmap, mode_slices, partition_map, svg_to_png, time_series, trajectories, CategoryField2, Curve,
    DifferenceStyle, Field2, HeatmapStyle, PartitionStyle, Rgb, Series, SlicesStyle, TimeSeriesStyle, TrajectoryStyle,
};
use serde_json::json;

use crate::cli::PlotArgs;
use crate::cmd_check::unknown_trim;
use crate::error::{input, runtime, CliError, CmdResult};
use crate::files::{automaton_for_vf, load_vf, parse_state, read_text, stored_error, write_output};

/// Category of `(trim index, node)` in a partition map.
type CategoryFn<'a> = Box<dyn Fn(usize, usize) -> Option<usize> + 'a>;

/// Most columns/rows sampled from a grid axis in a figure.
const MAX_CELLS: usize = 400;

fn sample_axis(points: &[f64], max: usize) -> Vec<f64> {
    if points.len() <= max {
        return points.to_vec();
    }
    let step = points.len().div_ceil(max);
    let mut v: Vec<f64> = points.iter().step_by(step).copied().collect();
    if v.last() != points.last() {
        v.push(*points.last().expect("non-empty"));
    }
    v
}

/// What is plotted on the two figure axes and how a state is built.
struct Layout {
    kinematics: Kinematics,
    xs: Vec<f64>,
    /// Plane: the second axis; line: unused.
    ys: Vec<f64>,
    /// Values of the further axes.
    rest: Vec<f64>,
    x_label: String,
    y_label: String,
}

impl Layout {
    fn new(a: &Automaton, t: &ValueTable, at: Option<&str>) -> Result<Self, CliError> {
        let axes = t.grid().axes();
        let k = a.kinematics();
        let labels = k.state_labels();
        let xs = sample_axis(axes[0].points(), MAX_CELLS);
        let (ys, y_label) = if axes.len() >= 2 {
            (sample_axis(axes[1].points(), MAX_CELLS / 2), labels.get(1).unwrap_or(&"s2").to_string())
        } else {
            (Vec::new(), "trim velocity [ft/s]".into())
        };
        let given = match at {
            Some(s) => parse_state(s)?,
            None => Vec::new(),
        };
        let extra = axes.len().saturating_sub(2);
        if !given.is_empty() && given.len() != extra {
            return Err(input(format!(
                "--at gives {} values; the grid has {extra} axes beyond the first two",
                given.len()
            )));
        }
        let rest = (0..extra)
            .map(|i| {
                given.get(i).copied().unwrap_or_else(|| {
                    let ax = &axes[2 + i];
                    if ax.locate(0.0).is_some() {
                        0.0
                    } else {
                        ax.min()
                    }
                })
            })
            .collect();
        Ok(Layout { kinematics: k, xs, ys, rest, x_label: labels[0].to_string(), y_label })
    }

    fn state(&self, x: f64, y: f64, out: &mut Vec<f64>) {
        out.clear();
        out.push(x);
        if self.kinematics != Kinematics::Line {
            out.push(y);
            out.extend(&self.rest);
        }
    }

    fn at_suffix(&self) -> String {
        if self.rest.is_empty() {
            String::new()
        } else {
            // the fixed components are the state's third and later ones: psi in the horizontal plane
            let labels = self.kinematics.state_labels();
            let parts: Vec<String> = self
                .rest
                .iter()
                .enumerate()
                .map(|(k, v)| match labels.get(k + 2).and_then(|l| l.split_once(" [")) {
                    Some((name, unit)) => format!("{name} = {v} {}", unit.trim_end_matches(']')),
                    None => v.to_string(),
                })
                .collect();
            format!(" at {}", parts.join(", "))
        }
    }
}

/// Rows of a line map: trims sorted by velocity (or by index if velocities repeat).
fn line_rows(a: &Automaton) -> (Vec<usize>, Vec<f64>, bool) {
    let mut rows: Vec<usize> = (0..a.n_trims()).collect();
    rows.sort_by(|&i, &j| a.trims()[i].velocity.total_cmp(&a.trims()[j].velocity));
    let vs: Vec<f64> = rows.iter().map(|&i| a.trims()[i].velocity).collect();
    if vs.windows(2).all(|w| w[0] < w[1]) {
        (rows, vs, true)
    } else {
        let rows: Vec<usize> = (0..a.n_trims()).collect();
        let ys = (0..a.n_trims()).map(|i| i as f64).collect();
        (rows, ys, false)
    }
}

/// `J(trim index, s)` of a value-function file, read with the infinity rule
/// it was solved with (`vfguide plan` and `query` read it the same way).
fn reader(vf: &ValueFile) -> impl Fn(usize, &[f64]) -> f64 + '_ {
    move |q, s| vf.value(q, s)
}

/// A field of `value(trim index, state)` for the layout: line -> (x, trim velocity); plane -> one trim.
fn field(a: &Automaton, lay: &Layout, trim: Option<usize>, value: &dyn Fn(usize, &[f64]) -> f64) -> Field2 {
    let mut s = Vec::new();
    if lay.kinematics == Kinematics::Line && trim.is_none() {
        let (rows, ys, by_velocity) = line_rows(a);
        let mut v = Vec::with_capacity(rows.len() * lay.xs.len());
        for &q in &rows {
            for &x in &lay.xs {
                lay.state(x, 0.0, &mut s);
                v.push(value(q, &s));
            }
        }
        let y_label = if by_velocity { lay.y_label.clone() } else { "trim index".into() };
        Field2::new(lay.xs.clone(), ys, v).with_labels(a.name(), lay.x_label.clone(), y_label, "J [s]")
    } else {
        let q = trim.expect("plane maps are per trim");
        let mut v = Vec::with_capacity(lay.xs.len() * lay.ys.len());
        for &y in &lay.ys {
            for &x in &lay.xs {
                lay.state(x, y, &mut s);
                v.push(value(q, &s));
            }
        }
        Field2::new(lay.xs.clone(), lay.ys.clone(), v).with_labels(
            format!("{}: trim {}{}", a.name(), a.trims()[q].id, lay.at_suffix()),
            lay.x_label.clone(),
            lay.y_label.clone(),
            "J [s]",
        )
    }
}

/// A trajectory read from `vfguide plan --csv`.
struct Traj {
    points: Vec<(f64, u32, Vec<f64>)>,
}

fn read_traj(path: &Path) -> Result<Traj, CliError> {
    let text = read_text(path, "trajectory CSV")?;
    let mut lines = text.lines();
    let header = lines.next().ok_or_else(|| input(format!("{}: empty trajectory file", path.display())))?;
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    if cols.len() < 4 || cols[0] != "t" || cols[1] != "trim" || cols.last() != Some(&"action") {
        return Err(input(format!(
            "{}: expected the header `t,trim,<state...>,action` written by `vfguide plan --csv`, got {header:?}",
            path.display()
        )));
    }
    let dim = cols.len() - 3;
    let mut points = Vec::new();
    for (i, l) in lines.enumerate() {
        if l.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = l.split(',').collect();
        let bad = || input(format!("{}:{}: bad trajectory row {l:?}", path.display(), i + 2));
        if f.len() != cols.len() {
            return Err(bad());
        }
        let t: f64 = f[0].trim().parse().map_err(|_| bad())?;
        let q: u32 = f[1].trim().parse().map_err(|_| bad())?;
        let s: Vec<f64> =
            f[2..2 + dim].iter().map(|v| v.trim().parse::<f64>()).collect::<Result<_, _>>().map_err(|_| bad())?;
        points.push((t, q, s));
    }
    if points.is_empty() {
        return Err(input(format!("{}: the trajectory has no points", path.display())));
    }
    Ok(Traj { points })
}

fn traj_overlay(a: &Automaton, tr: &Traj, line_map: bool) -> Curve {
    let pts: Vec<(f64, f64)> = tr
        .points
        .iter()
        .map(|(_, q, s)| {
            if line_map {
                (s[0], a.trim(*q).map_or(f64::NAN, |t| t.velocity))
            } else {
                (s[0], *s.get(1).unwrap_or(&0.0))
            }
        })
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    Curve::new("trajectory", pts).color(Rgb(220, 30, 30))
}

fn trim_set_name(a: &Automaton, mask: u64) -> String {
    let ids: Vec<String> =
        (0..a.n_trims().min(64)).filter(|&m| mask >> m & 1 == 1).map(|m| a.trims()[m].id.to_string()).collect();
    if ids.is_empty() {
        "none".into()
    } else {
        format!("trims {}", ids.join(","))
    }
}

fn plot_err(e: plot::PlotError) -> CliError {
    runtime(format!("cannot draw the figure: {e}"))
}

/// Everything a figure is drawn from: the arguments, the value function, its
/// automaton, the layout of the two figure axes, the selected trim and the
/// trajectory to overlay.
struct Plot<'a> {
    args: &'a PlotArgs,
    vf: &'a ValueFile,
    a: &'a Automaton,
    lay: Layout,
    /// `--trim` as a trim index.
    trim: Option<usize>,
    traj: Option<Traj>,
    line: bool,
}

pub fn run(args: PlotArgs) -> CmdResult {
    let ext = args.output.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    if !matches!(ext.as_deref(), Some("svg" | "png")) {
        return Err(input(format!("{}: the output must end in .svg or .png", args.output.display())));
    }
    let vf = load_vf(&args.vf)?;
    let a = automaton_for_vf(&vf, args.spec.as_deref())?;
    let t = vf.table();
    if t.modes() != a.n_trims() || t.grid().dim() != a.kinematics().state_dim() {
        return Err(input(format!(
            "{}: {} modes on a {}-D grid do not fit automaton `{}` ({} trims, {}-D state)",
            args.vf.display(),
            t.modes(),
            t.grid().dim(),
            a.name(),
            a.n_trims(),
            a.kinematics().state_dim()
        )));
    }
    let lay = Layout::new(&a, t, args.at.as_deref())?;
    let trim = match args.trim {
        Some(id) => Some(a.trim_index(id).ok_or_else(|| unknown_trim(&a, "--trim", id))?),
        None => None,
    };
    let traj = match &args.trajectory {
        Some(p) => Some(read_traj(p)?),
        None => None,
    };
    let line = a.kinematics() == Kinematics::Line;
    let plot = Plot { args: &args, vf: &vf, a: &a, lay, trim, traj, line };
    let (kind, svg) = plot.draw()?;
    let bytes = match ext.as_deref() {
        Some("svg") => svg.into_bytes(),
        Some("png") => svg_to_png(&svg, 2.0).map_err(plot_err)?,
        _ => return Err(input(format!("{}: the output must end in .svg or .png", args.output.display()))),
    };
    write_output(&args.output, &bytes)?;
    if args.json {
        println!("{}", json!({"output": args.output.display().to_string(), "figure": kind, "bytes": bytes.len()}));
    } else {
        println!("wrote {} ({kind} figure, {} bytes)", args.output.display(), bytes.len());
    }
    Ok(0)
}

impl Plot<'_> {
    /// The figure the arguments ask for: its kind and SVG text.
    fn draw(&self) -> Result<(&'static str, String), CliError> {
        let args = self.args;
        let want_map = args.trim.is_some() || args.all_trims;
        if let Some(other_path) = &args.diff {
            Ok(("difference", self.difference(other_path)?))
        } else if args.partition || args.policy {
            let kind = if args.partition { "partition" } else { "policy" };
            Ok((kind, self.categories(kind)?))
        } else if want_map || (self.traj.is_none() && self.line) {
            Ok(("value-function", self.value_map()?))
        } else if let Some(tr) = &self.traj {
            Ok(("trajectory", self.trajectory(tr)?))
        } else {
            Err(input(
                "nothing to draw: give --trim ID or --all-trims (or --diff, --partition, --policy, --trajectory)",
            ))
        }
    }

    fn overlay(&self, line_map: bool) -> Vec<Curve> {
        self.traj.as_ref().map(|tr| vec![traj_overlay(self.a, tr, line_map)]).unwrap_or_default()
    }

    /// `--diff`: this value function minus another, read in this automaton's trims.
    fn difference(&self, other_path: &Path) -> Result<String, CliError> {
        let (a, lay, args) = (self.a, &self.lay, self.args);
        let other = load_vf(other_path)?;
        let b = automaton_for_vf(&other, None)?;
        if other.table().grid().dim() != self.vf.table().grid().dim() {
            return Err(input(format!(
                "{} and {} have grids of different dimension",
                args.vf.display(),
                other_path.display()
            )));
        }
        let map = ModeMap::between(&b, a);
        let view = other.view(&map);
        let other_value = |q: usize, s: &[f64]| view.value(q, s);
        if !self.line && self.trim.is_none() {
            return Err(input("--diff on a plane automaton needs --trim ID"));
        }
        let sel = if self.line { None } else { self.trim };
        // read with the infinity rule the table was solved with, as plan and query do
        let fa = field(a, lay, sel, &reader(self.vf));
        let fb = field(a, lay, sel, &other_value);
        let fb = Field2 { title: format!("{} ({})", b.name(), other_path.display()), ..fb };
        let fa = Field2 { title: format!("{} ({})", a.name(), args.vf.display()), ..fa };
        let style = DifferenceStyle { overlays: self.overlay(self.line), ..Default::default() };
        difference_map(&fa, &fb, &style).map_err(plot_err)
    }

    /// `--partition` / `--policy`: a categorical map read at the nodes (no interpolation).
    fn categories(&self, kind: &str) -> Result<String, CliError> {
        let (a, lay, t) = (self.a, &self.lay, self.vf.table());
        if !self.line && self.trim.is_none() {
            return Err(input("--partition / --policy on a plane automaton needs --trim ID"));
        }
        let (cat_of, names) =
            if self.args.partition { self.partition_categories()? } else { self.policy_categories()? };
        let axes = t.grid().axes();
        let step0 = axes[0].len().div_ceil(MAX_CELLS).max(1);
        let xi: Vec<usize> = (0..axes[0].len()).step_by(step0).collect();
        let xs: Vec<f64> = xi.iter().map(|&i| axes[0].points()[i]).collect();
        let (ys, yi, y_label, title): (Vec<f64>, Vec<usize>, String, String) = if self.line {
            let (rows, ys, byv) = line_rows(a);
            (ys, rows, if byv { lay.y_label.clone() } else { "trim index".into() }, format!("{}: {kind}", a.name()))
        } else {
            let step1 = axes[1].len().div_ceil(MAX_CELLS / 2).max(1);
            let yi: Vec<usize> = (0..axes[1].len()).step_by(step1).collect();
            (
                yi.iter().map(|&i| axes[1].points()[i]).collect(),
                yi,
                lay.y_label.clone(),
                format!("{}: {kind}, trim {}", a.name(), self.args.trim.unwrap_or(0)),
            )
        };
        let strides = t.grid().strides();
        let rest_idx: usize =
            lay.rest.iter().enumerate().map(|(i, &v)| axes[2 + i].nearest(v).unwrap_or(0) * strides[2 + i]).sum();
        let mut cats = Vec::with_capacity(xs.len() * ys.len());
        for &r in &yi {
            for &c in &xi {
                let (q, n) = if self.line {
                    (r, c)
                } else {
                    (self.trim.expect("checked"), c * strides[0] + r * strides[1] + rest_idx)
                };
                cats.push(cat_of(q, n));
            }
        }
        let field = CategoryField2 { x: xs, y: ys, categories: cats, title, x_label: lay.x_label.clone(), y_label };
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        let style = PartitionStyle {
            only_present: true,
            none_label: "none (goal or unreachable)".into(),
            overlays: self.overlay(self.line),
            ..Default::default()
        };
        partition_map(&field, &refs, &style).map_err(plot_err)
    }

    /// The categories of `--partition`: distinct trim sets of the `partition`
    /// channel, most frequent first, at most 20.
    fn partition_categories(&self) -> Result<(CategoryFn<'_>, Vec<String>), CliError> {
        let (a, vf) = (self.a, self.vf);
        let nodes = vf.table().grid().len();
        let bits = vf.partition().map_err(stored_error)?.ok_or_else(|| {
            input(format!(
                "{} has no `partition` channel (more than 64 trims, or not written by vfguide solve)",
                self.args.vf.display()
            ))
        })?;
        let per_mode = bits.len() != nodes;
        let get = move |q: usize, n: usize| if per_mode { bits[q * nodes + n] } else { bits[n] };
        let mut freq: HashMap<u64, usize> = HashMap::new();
        let rows: Vec<usize> = if self.line { (0..a.n_trims()).collect() } else { vec![self.trim.expect("checked")] };
        for &q in &rows {
            for n in 0..nodes {
                let m = get(q, n);
                if m != 0 {
                    *freq.entry(m).or_default() += 1;
                }
            }
        }
        let mut sets: Vec<(u64, usize)> = freq.into_iter().collect();
        sets.sort_by(|x, y| y.1.cmp(&x.1).then(x.0.cmp(&y.0)));
        let keep = if sets.len() > 20 { 19 } else { sets.len() };
        let mut names: Vec<String> = sets[..keep].iter().map(|(m, _)| trim_set_name(a, *m)).collect();
        let index: HashMap<u64, usize> = sets[..keep].iter().enumerate().map(|(i, (m, _))| (*m, i)).collect();
        let other = keep;
        if sets.len() > keep {
            names.push(format!("{} other trim sets", sets.len() - keep));
        }
        let cat_of = move |q, n| {
            let m = get(q, n);
            if m == 0 {
                None
            } else {
                Some(*index.get(&m).unwrap_or(&other))
            }
        };
        Ok((Box::new(cat_of), names))
    }

    /// The categories of `--policy`: the trim the optimal primitive leads to.
    fn policy_categories(&self) -> Result<(CategoryFn<'_>, Vec<String>), CliError> {
        let (a, vf) = (self.a, self.vf);
        let nodes = vf.table().grid().len();
        let pol = vf
            .policy()
            .map_err(stored_error)?
            .ok_or_else(|| input(format!("{} has no `policy` channel", self.args.vf.display())))?;
        let names = a.trims().iter().map(|tr| format!("next trim {}", tr.id)).collect();
        let cat_of = move |q: usize, n: usize| {
            let l = pol[q * nodes + n];
            if l == dp::NO_ACTION {
                return None;
            }
            match label_maneuver(l) {
                None => Some(q),
                Some(k) if k < a.maneuvers().len() => Some(a.target_index(k)),
                Some(_) => None,
            }
        };
        Ok((Box::new(cat_of), names))
    }

    /// `--trim` / `--all-trims`: the value function as a curve, a map or slices.
    fn value_map(&self) -> Result<String, CliError> {
        let (a, lay) = (self.a, &self.lay);
        // read with the infinity rule the table was solved with, as plan and query do
        let node_value = reader(self.vf);
        match (self.line, self.trim) {
            (true, Some(q)) => {
                let mut s = Vec::new();
                let pts: Vec<(f64, f64)> = lay
                    .xs
                    .iter()
                    .filter_map(|&x| {
                        lay.state(x, 0.0, &mut s);
                        let j = node_value(q, &s);
                        j.is_finite().then_some((x, j))
                    })
                    .collect();
                if pts.is_empty() {
                    return Err(runtime(format!(
                        "trim {}: J is infinite everywhere; nothing to draw",
                        a.trims()[q].id
                    )));
                }
                let style = TimeSeriesStyle {
                    title: format!("{}: J(x) in trim {} ({} ft/s)", a.name(), a.trims()[q].id, a.trims()[q].velocity),
                    x_label: lay.x_label.clone(),
                    y_label: "J [s]".into(),
                    markers: false,
                    ..Default::default()
                };
                time_series(&[Series::new(format!("trim {}", a.trims()[q].id), pts)], &style).map_err(plot_err)
            }
            (true, None) => {
                let f = field(a, lay, None, &node_value);
                heatmap(&f, &HeatmapStyle { overlays: self.overlay(true), ..Default::default() }).map_err(plot_err)
            }
            (false, Some(q)) => {
                let f = field(a, lay, Some(q), &node_value);
                let style = HeatmapStyle { overlays: self.overlay(false), equal_aspect: true, ..Default::default() };
                heatmap(&f, &style).map_err(plot_err)
            }
            (false, None) if self.args.all_trims => {
                let fields: Vec<Field2> = (0..a.n_trims())
                    .map(|q| {
                        let f = field(a, lay, Some(q), &node_value);
                        Field2 { title: format!("trim {}", a.trims()[q].id), ..f }
                    })
                    .collect();
                let style = SlicesStyle {
                    title: format!("{}{}", a.name(), lay.at_suffix()),
                    value_label: "J [s]".into(),
                    overlays: self.overlay(false),
                    ..Default::default()
                };
                mode_slices(&fields, &style).map_err(plot_err)
            }
            (false, None) => Err(input("give --trim ID or --all-trims")),
        }
    }

    /// `--trajectory` alone: x(t) on a line, the path in the plane.
    fn trajectory(&self, tr: &Traj) -> Result<String, CliError> {
        let (a, lay) = (self.a, &self.lay);
        if self.line {
            let pts: Vec<(f64, f64)> = tr.points.iter().map(|(t, _, s)| (*t, s[0])).collect();
            let style = TimeSeriesStyle {
                title: format!("{}: trajectory", a.name()),
                y_label: lay.x_label.clone(),
                reference: Some(0.0),
                ..Default::default()
            };
            time_series(&[Series::new("x(t)", pts)], &style).map_err(plot_err)
        } else {
            let pts: Vec<(f64, f64)> = tr.points.iter().map(|(_, _, s)| (s[0], s[1])).collect();
            let style = TrajectoryStyle {
                title: format!("{}: trajectory", a.name()),
                x_label: lay.x_label.clone(),
                y_label: lay.y_label.clone(),
                goal: Some((0.0, 0.0)),
                ..Default::default()
            };
            trajectories(&[Series::new("trajectory", pts)], &style).map_err(plot_err)
        }
    }
}

#[cfg(test)]
mod tests {
    use automaton::{Automaton, Kinematics, ManeuverModel, Trim};
    use grid::storage::VfFile;
    use grid::{Axis, Grid, ValueTable};
    use guidance::{CoastRule, Goal, MaProblem, ModeMap, Scenario, SimSettings, Strategy, ValueFile, ValueSource};

    /// A renormalised table has values next to unreached nodes that a strict
    /// read would call infinite; the plot must show what guidance flies. (The
    /// strict read `vfguide plot` used before issue 7 fails the
    /// `plot(0, [1.5]) == 2.0` and bit-equality assertions.)
    #[test]
    fn plot_reads_what_plan_flies() {
        let grid = Grid::new(vec![Axis::uniform(0.0, 2.0, 3).unwrap()]).unwrap();
        let table = ValueTable::new(grid, 2, vec![1.0, 2.0, f64::INFINITY, 3.0, f64::INFINITY, f64::INFINITY]).unwrap();
        let mut file = VfFile::new(table.clone());
        file.metadata.solver.push(("infinity_rule".into(), "Renormalize { min_weight: 1e-6 }".into()));
        let vf = ValueFile::new(file, "r.vf").unwrap();
        let map = ModeMap::identity(2);
        // what `vfguide plan` hands guidance::Scenario: the file's reader (nominal or
        // recalculated), seen through the mode map for a reconfigured automaton
        let (view, direct) = (vf.view(&map), vf.reader());
        // and what the strategy runner itself reads, on a two-trim line automaton
        let model = ManeuverModel::ConstantAcceleration { accel_min: -1.0, accel_max: 1.0 };
        let a = Automaton::fully_connected("two", Kinematics::Line, model, vec![Trim::new(1, 0.0), Trim::new(2, 1.0)])
            .unwrap();
        let goal = Goal { trims: vec![0], position_tolerance: 0.0, heading_tolerance_deg: 0.0 };
        let problem = MaProblem::new(&a, vf.table().grid(), goal, CoastRule::ToNextNode, 0.0);
        let scenario = Scenario::nominal_only(&problem, vf.reader(), SimSettings::default());
        let plot = super::reader(&vf);
        let mut renormalised = 0;
        for m in 0..2 {
            for k in 0..=40 {
                let s = [k as f64 * 0.05];
                let j = plot(m, &s);
                assert_eq!(j.to_bits(), view.value(m, &s).to_bits(), "mode {m} at {s:?}");
                assert_eq!(j.to_bits(), direct.value(m, &s).to_bits(), "mode {m} at {s:?}");
                for strategy in [Strategy::Nominal, Strategy::Reconfigured] {
                    let flown = scenario.value(strategy, m, &s).unwrap();
                    assert_eq!(j.to_bits(), flown.to_bits(), "{} mode {m} at {s:?}", strategy.name());
                }
                if j.is_finite() && table.interpolate(m, &s).is_infinite() {
                    renormalised += 1;
                }
            }
        }
        // the comparison covers cells a strict read would leave empty
        assert!(renormalised >= 10, "{renormalised}");
        assert_eq!(plot(0, &[1.5]), 2.0);
        assert_eq!(plot(1, &[0.5]), 3.0);

        // without a recorded rule the file is read strictly, by both
        let strict = ValueFile::new(VfFile::new(table.clone()), "s.vf").unwrap();
        let view = strict.view(&map);
        assert_eq!(super::reader(&strict)(0, &[1.5]), f64::INFINITY);
        assert_eq!(view.value(0, &[1.5]), f64::INFINITY);
    }
}
