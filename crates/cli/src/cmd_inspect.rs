//! `vfguide inspect FILE.vf`.

use std::io::Read;

use grid::storage::{read_header, read_with_bound, ChannelData, HEADER_LEN};
use serde_json::json;

use crate::cli::InspectArgs;
use crate::error::{input, CmdResult};
use guidance::stored::META_SPEC;

use crate::files::vf_error;

pub fn run(args: InspectArgs) -> CmdResult {
    let path = &args.vf;
    let size = std::fs::metadata(path).map_err(|e| input(format!("cannot read {}: {e}", path.display())))?.len();
    let mut head = Vec::with_capacity(HEADER_LEN);
    std::fs::File::open(path)
        .and_then(|f| f.take(HEADER_LEN as u64).read_to_end(&mut head))
        .map_err(|e| input(format!("cannot read {}: {e}", path.display())))?;
    let h = read_header(&head).map_err(|e| input(format!("{}: {e}", path.display())))?;
    // the container only: inspect shows files whose contract keys are damaged too
    let (f, stored) = read_with_bound(path).map_err(|e| vf_error(path, e))?;
    let t = &f.table;
    let md = &f.metadata;
    let nodes = t.grid().len();
    let finite = t.finite_count();
    let total = t.values().len();
    let range = t
        .values()
        .iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc: Option<(f64, f64)>, &v| Some(acc.map_or((v, v), |(a, b)| (a.min(v), b.max(v)))));
    let solver: Vec<(&str, &str)> =
        md.solver.iter().filter(|(k, _)| k != META_SPEC).map(|(k, v)| (k.as_str(), v.as_str())).collect();
    let spec_len = md.solver_setting(META_SPEC).map(str::len);
    if args.json {
        let axes: Vec<_> = t
            .grid()
            .axes()
            .iter()
            .map(|a| json!({"name": a.name(), "points": a.len(), "min": a.min(), "max": a.max(), "period": a.period()}))
            .collect();
        let chans: Vec<_> =
            f.extra.iter().map(|c| json!({"name": c.name, "type": c.data.type_name(), "len": c.data.len()})).collect();
        let v = json!({
            "file": path.display().to_string(),
            "bytes": size,
            "format_version": h.version,
            "precision": format!("{:?}", h.precision()).to_lowercase(),
            "max_abs_error": stored.max_abs_error,
            "crc32": format!("{:#010x}", h.crc32),
            "payload_bytes": h.payload_len,
            "automaton_name": md.automaton_name,
            "automaton_fingerprint": md.automaton_fingerprint,
            "embedded_spec_bytes": spec_len,
            "modes": t.modes(),
            "mode_ids": md.mode_ids,
            "grid": {"axes": axes, "nodes": nodes},
            "units": md.units.iter().map(|(k, v)| (k.clone(), serde_json::Value::from(v.clone()))).collect::<serde_json::Map<_, _>>(),
            "solver": solver.iter().map(|(k, v)| (k.to_string(), serde_json::Value::from(*v))).collect::<serde_json::Map<_, _>>(),
            "created_by": md.created_by,
            "channels": chans,
            "values": total,
            "finite": finite,
            "finite_fraction": if total > 0 { finite as f64 / total as f64 } else { 0.0 },
            "value_range": range.map(|(a, b)| vec![a, b]),
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("JSON"));
        return Ok(0);
    }
    println!("{}: {} bytes", path.display(), size);
    println!(
        "  header: format version {}, {:?} values, payload {} bytes, CRC-32 {:#010x} (verified)",
        h.version,
        h.precision(),
        h.payload_len,
        h.crc32
    );
    if let Some(e) = stored.max_abs_error {
        let unit = md.unit("cost").unwrap_or("cost units");
        println!("  quantised: |stored - solved| <= {e:.3e} {unit} for every finite value (stated in the file)");
    }
    println!("  automaton: `{}`, fingerprint {}", md.automaton_name, md.automaton_fingerprint);
    match spec_len {
        Some(n) => println!("  embedded spec: {n} bytes (plan and plot use it when --spec is omitted)"),
        None => println!("  embedded spec: none"),
    }
    let ids: Vec<String> = (0..t.modes()).map(|m| md.trim_of(m).map_or("?".into(), |i| i.to_string())).collect();
    println!("  modes: {} (trim ids {})", t.modes(), ids.join(", "));
    println!("  grid: {} axes, {} nodes per mode", t.grid().dim(), nodes);
    for (k, a) in t.grid().axes().iter().enumerate() {
        let name = if a.name().is_empty() { format!("axis {k}") } else { a.name().to_string() };
        let period = a.period().map(|p| format!(", period {p}")).unwrap_or_default();
        println!("    {name}: {} points in [{}, {}]{period}", a.len(), a.min(), a.max());
    }
    if !md.units.is_empty() {
        let u: Vec<String> = md.units.iter().map(|(k, v)| format!("{k} {v}")).collect();
        println!("  units: {}", u.join(", "));
    }
    if !solver.is_empty() {
        println!("  solver:");
        for (k, v) in &solver {
            println!("    {k} = {v}");
        }
    }
    if !md.created_by.is_empty() {
        println!("  created by: {}", md.created_by);
    }
    for c in &f.extra {
        let layout = if c.data.len() == nodes { "per node" } else { "per (mode, node)" };
        let extra = match &c.data {
            ChannelData::U64(v) if c.name == "partition" => {
                let distinct: std::collections::HashSet<u64> = v.iter().copied().collect();
                format!(", {} distinct trim sets", distinct.len())
            }
            _ => String::new(),
        };
        println!("  channel `{}`: {} x {} ({layout}{extra})", c.name, c.data.len(), c.data.type_name());
    }
    println!(
        "  values: {total}, finite {finite} ({:.2} %){}",
        100.0 * finite as f64 / total.max(1) as f64,
        range.map(|(a, b)| format!(", finite range [{a}, {b}]")).unwrap_or_default()
    );
    Ok(0)
}
