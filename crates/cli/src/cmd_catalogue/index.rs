//! `vfguide catalogue merge` and `lookup`: reading catalogue indexes, joining
//! the shares of a sharded build, and picking the table for a health mask.

use super::*;

pub(super) fn read_index(path: &Path) -> Result<CatalogueIndex, CliError> {
    let text = read_text(path, "catalogue index")?;
    let index: CatalogueIndex = serde_json::from_str(&text)
        .map_err(|e| input(format!("invalid catalogue index {}:{}:{}: {e}", path.display(), e.line(), e.column())))?;
    if index.format != CATALOGUE_FORMAT {
        return Err(input(format!(
            "invalid catalogue index {}: `format` is {:?}; this reader understands {CATALOGUE_FORMAT:?}",
            path.display(),
            index.format
        )));
    }
    Ok(index)
}

/// The index files of a directory: `catalogue.json` and every
/// `catalogue-shard-I-of-N.json`, in name order.
pub(super) fn indexes_in(dir: &Path) -> Result<Vec<PathBuf>, CliError> {
    let entries = std::fs::read_dir(dir)
        .map_err(|e| input(format!("cannot read the catalogue directory {}: {e}", dir.display())))?;
    let mut out: Vec<PathBuf> = entries
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            let n = file_name_of(p);
            n == "catalogue.json" || (n.starts_with("catalogue-shard-") && n.ends_with(".json"))
        })
        .collect();
    out.sort();
    Ok(out)
}

/// The indexes of every directory of `dirs`, each with its path; a
/// directory without one is an error (a share writes its index when it is
/// complete).
fn read_shares(dirs: &[PathBuf]) -> Result<Vec<(PathBuf, CatalogueIndex)>, CliError> {
    let mut found: Vec<(PathBuf, CatalogueIndex)> = Vec::new();
    for d in dirs {
        let list = indexes_in(d)?;
        if list.is_empty() {
            return Err(input(format!(
                "{}: no catalogue index (catalogue.json or catalogue-shard-I-of-N.json): a share writes its index \
                 when it is complete",
                d.display()
            )));
        }
        for p in list {
            let index = read_index(&p)?;
            found.push((p, index));
        }
    }
    Ok(found)
}

/// Error unless every index of `found` is a share of the first one's
/// catalogue (same key, plan and shard count); the shard count.
fn check_shares_belong(found: &[(PathBuf, CatalogueIndex)]) -> Result<usize, CliError> {
    let (first_path, first) = &found[0];
    let count = first.shard.map_or(1, |s| s.count);
    for (p, ix) in &found[1..] {
        let what = if ix.key != first.key {
            Some(format!(
                "catalogue key {} instead of {} (nominal automaton, grid, goal or solver settings differ: {} / {} / \
                 goal {} vs {} / {} / goal {})",
                ix.key,
                first.key,
                ix.problem.spec_file,
                ix.problem.grid_file,
                ix.problem.goal_trim,
                first.problem.spec_file,
                first.problem.grid_file,
                first.problem.goal_trim
            ))
        } else if ix.plan_key != first.plan_key {
            Some(format!(
                "scenario plan {} instead of {} (--losses or --scenarios differ)",
                ix.plan_key, first.plan_key
            ))
        } else if ix.shard.is_some() && first.shard.is_some() && ix.shard.map(|s| s.count) != Some(count) {
            Some(format!("{} shards instead of {count}", ix.shard.map_or(1, |s| s.count)))
        } else {
            None
        };
        if let Some(w) = what {
            return Err(input(format!("{} does not belong with {}: {w}", p.display(), first_path.display())));
        }
    }
    Ok(count)
}

/// Every built scenario, by `k`, from the first index that holds it: its
/// file and what the index says of it; error when two shares disagree.
fn scenario_sources(found: &[(PathBuf, CatalogueIndex)]) -> Result<BTreeMap<usize, (PathBuf, BuiltFile)>, CliError> {
    let mut source: BTreeMap<usize, (PathBuf, BuiltFile)> = BTreeMap::new();
    for (p, ix) in found {
        let dir = p.parent().map(Path::to_path_buf).unwrap_or_default();
        for e in &ix.scenarios {
            if let Some(b) = &e.built {
                match source.get(&e.k) {
                    Some((_, have)) if have != b => {
                        return Err(input(format!(
                            "{}: scenario {} (`{}`) differs from the one in another share (crc {} vs {})",
                            p.display(),
                            e.k,
                            e.name,
                            b.crc32,
                            have.crc32
                        )))
                    }
                    Some(_) => {}
                    None => {
                        source.insert(e.k, (dir.join(&e.file), b.clone()));
                    }
                }
            }
        }
    }
    Ok(source)
}

/// Say which scenarios of `plan` no share holds, and which shards to build.
fn report_missing(json_out: bool, plan: &[IndexEntry], missing: &[&IndexEntry], count: usize) -> CmdResult {
    let mut shards: Vec<usize> = missing.iter().map(|e| e.k % count).collect();
    shards.dedup();
    shards.sort_unstable();
    shards.dedup();
    let list: Vec<String> =
        missing.iter().map(|e| format!("{} (k = {}, shard {}/{count})", e.file, e.k, e.k % count)).collect();
    let json_missing: Vec<_> = missing.iter().map(|e| json!({"k": e.k, "name": e.name, "file": e.file})).collect();
    if json_out {
        println!("{}", serde_json::to_string_pretty(&json!({"merged": false, "missing": json_missing})).expect("JSON"));
    }
    eprintln!(
        "error: {} of {} scenarios missing: {}; build shard(s) {} of {count} (`--shard I/{count}`) and merge \
         again; nothing was written",
        missing.len(),
        plan.len(),
        list.join(", "),
        shards.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(", ")
    );
    Ok(EXIT_FAILURE)
}

/// Read every scenario's file and check its size and checksum against its
/// index: (source, bytes, destination in `out`), in plan order.
fn checked_payloads(
    plan: &[IndexEntry],
    source: &BTreeMap<usize, (PathBuf, BuiltFile)>,
    out: &Path,
) -> Result<Vec<(PathBuf, Vec<u8>, PathBuf)>, CliError> {
    let mut payloads: Vec<(PathBuf, Vec<u8>, PathBuf)> = Vec::new();
    for e in plan {
        let (src, b) = &source[&e.k];
        let bytes = std::fs::read(src).map_err(|err| input(format!("cannot read {}: {err}", src.display())))?;
        let header = storage::read_header(&bytes).map_err(|err| input(format!("{}: {err}", src.display())))?;
        let crc = format!("{:08x}", header.crc32);
        if bytes.len() as u64 != b.bytes || crc != b.crc32 {
            return Err(input(format!(
                "{}: {} bytes with checksum {crc}, but its index gives {} bytes with checksum {}",
                src.display(),
                bytes.len(),
                b.bytes,
                b.crc32
            )));
        }
        payloads.push((src.clone(), bytes, out.join(&e.file)));
    }
    Ok(payloads)
}

/// Write the payloads that are not already in place; how many were copied.
fn copy_payloads(payloads: &[(PathBuf, Vec<u8>, PathBuf)]) -> Result<usize, CliError> {
    let mut copied = 0;
    for (src, bytes, dst) in payloads {
        let same = match (src.canonicalize(), dst.canonicalize()) {
            (Ok(a), Ok(b)) => a == b,
            _ => false,
        };
        if !same {
            // decodes the .vf before writing: a damaged table is refused
            write_output(dst, bytes).map_err(|e| input(format!("{}: {e}", src.display())))?;
            copied += 1;
        }
    }
    Ok(copied)
}

/// The timings the shares of `found` recorded, joined under `key`.
fn merged_timings(found: &[(PathBuf, CatalogueIndex)], key: &str) -> Timings {
    let mut timings = Timings { format: TIMINGS_FORMAT.into(), key: key.into(), ..Timings::default() };
    for (p, ix) in found {
        let tp = p.with_file_name(timings_name(ix.shard));
        if let Some(t) = std::fs::read(&tp).ok().and_then(|b| serde_json::from_slice::<Timings>(&b).ok()) {
            timings.runs.extend(t.runs);
            timings.scenarios.extend(t.scenarios);
        }
    }
    timings
}

pub(super) fn merge(args: CatalogueMergeArgs) -> CmdResult {
    let t0 = Instant::now();
    let found = read_shares(&args.dirs)?;
    let count = check_shares_belong(&found)?;
    let first = &found[0].1;
    let plan = &first.scenarios;
    let source = scenario_sources(&found)?;
    let missing: Vec<&IndexEntry> = plan.iter().filter(|e| !source.contains_key(&e.k)).collect();
    if !missing.is_empty() {
        return report_missing(args.json, plan, &missing, count);
    }
    // check every file, then copy
    let payloads = checked_payloads(plan, &source, &args.out)?;
    std::fs::create_dir_all(&args.out)
        .map_err(|e| runtime(format!("cannot create the output directory {}: {e}", args.out.display())))?;
    let copied = copy_payloads(&payloads)?;
    let scenarios: Vec<IndexEntry> =
        plan.iter().map(|e| IndexEntry { built: Some(source[&e.k].1.clone()), ..e.clone() }).collect();
    let index = CatalogueIndex {
        shard: None,
        files: scenarios.len(),
        total_bytes: scenarios.iter().filter_map(|e| e.built.as_ref()).map(|b| b.bytes).sum(),
        scenarios,
        ..first.clone()
    };
    write_output(&args.out.join("catalogue.json"), &to_json(&index))?;
    let timings = merged_timings(&found, &index.key);
    write_output(&args.out.join("timings.json"), &to_json(&timings))?;
    let wall_max = timings.runs.iter().map(|r| r.wall_s).fold(0.0, f64::max);
    let solve_sum: f64 = timings.scenarios.values().map(|t| t.solve_s).sum();
    if args.json {
        let v = json!({
            "merged": true,
            "out": args.out.display().to_string(),
            "indexes": found.len(),
            "shards": count,
            "files": index.files,
            "copied": copied,
            "bytes": index.total_bytes,
            "longest_share_wall_s": wall_max,
            "solve_s_sum": solve_sum,
            "merge_wall_s": t0.elapsed().as_secs_f64(),
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("JSON"));
    } else {
        println!(
            "wrote {}: {} indexes of {count} shard(s) merged, {} scenarios ({copied} copied), {} bytes ({}) on disk; \
             longest share {wall_max:.2} s wall, solves {solve_sum:.2} s summed",
            args.out.join("catalogue.json").display(),
            found.len(),
            index.files,
            index.total_bytes,
            mb(index.total_bytes)
        );
    }
    Ok(EXIT_OK)
}

pub(super) fn parse_pair(text: &str, what: &str) -> Result<(TrimId, TrimId), CliError> {
    let bad = || input(format!("{what} {text:?}: expected FROM:TO trim ids, e.g. 2:1"));
    let (a, b) = text.split_once(':').ok_or_else(bad)?;
    Ok((a.trim().parse().map_err(|_| bad())?, b.trim().parse().map_err(|_| bad())?))
}

/// The catalogue's nominal automaton: the one embedded in the table of its
/// nominal scenario (in `dir`; `path` is the index), checked against the
/// index.
fn catalogue_nominal(index: &CatalogueIndex, dir: &Path, path: &Path) -> Result<Automaton, CliError> {
    let nominal_entry = index
        .scenarios
        .iter()
        .find(|e| e.mask.is_nominal())
        .ok_or_else(|| input(format!("{}: the catalogue has no nominal scenario", path.display())))?;
    let nominal_vf = load_vf(&dir.join(&nominal_entry.file))?;
    let nominal = automaton_for_vf(&nominal_vf, None)?;
    if nominal.fingerprint() != index.problem.nominal_fingerprint {
        return Err(input(format!(
            "{}: its automaton (fingerprint {}) is not the catalogue's nominal automaton ({})",
            nominal_vf.origin(),
            nominal.fingerprint(),
            index.problem.nominal_fingerprint
        )));
    }
    Ok(nominal)
}

/// The health mask of `--lost-trim`, `--lost-maneuver` and `--accel-limits`,
/// canonical for `nominal`.
fn parse_mask(args: &CatalogueLookupArgs, nominal: &Automaton) -> Result<HealthMask, CliError> {
    let accel_limits = match &args.accel_limits {
        None => None,
        Some(t) => {
            let bad = || input(format!("--accel-limits {t:?}: expected MIN:MAX in ft/s^2, e.g. -0.5:1"));
            let (a, b) = t.split_once(':').ok_or_else(bad)?;
            Some(AccelLimits {
                accel_min: a.trim().parse().map_err(|_| bad())?,
                accel_max: b.trim().parse().map_err(|_| bad())?,
            })
        }
    };
    HealthMask {
        lost_trims: args.lost_trim.clone(),
        lost_maneuvers: args
            .lost_maneuver
            .iter()
            .map(|m| parse_pair(m, "--lost-maneuver"))
            .collect::<Result<_, _>>()?,
        accel_limits,
    }
    .canonical(nominal)
    .map_err(|e| input(e.to_string()))
}

pub(super) fn lookup(args: CatalogueLookupArgs) -> CmdResult {
    let path = args.dir.join("catalogue.json");
    if !path.exists() {
        let shards = indexes_in(&args.dir).unwrap_or_default();
        return Err(input(format!(
            "{}: no catalogue.json{}",
            args.dir.display(),
            if shards.is_empty() {
                String::new()
            } else {
                "; the directory holds shards: join them with `vfguide catalogue merge`".into()
            }
        )));
    }
    let index = read_index(&path)?;
    let nominal = catalogue_nominal(&index, &args.dir, &path)?;
    let mask = parse_mask(&args, &nominal)?;
    if mask.lost_trims.contains(&index.problem.goal_trim) {
        eprintln!(
            "{mask} loses the goal trim {} of the catalogue: there is no goal to guide to",
            index.problem.goal_trim
        );
        return Ok(EXIT_FAILURE);
    }
    let Some((entry, kind)) = index.pick(&mask) else {
        if args.json {
            println!("{}", serde_json::to_string_pretty(&json!({"file": null, "mask": mask})).expect("JSON"));
        }
        eprintln!(
            "no catalogued scenario covers {mask}: fly the nominal value function on the reconfigured automaton \
             (`vfguide plan --new-spec`, strategy reconfigured or lookahead) or recalculate (`vfguide reconfigure`, \
             `vfguide solve`)"
        );
        return Ok(EXIT_FAILURE);
    };
    let file = args.dir.join(&entry.file);
    // the file must be what the index says
    let vf: ValueFile = load_vf(&file)?;
    let tag = ScenarioTag::read(vf.metadata(), &file.display().to_string())
        .map_err(|e| input(e.to_string()))?
        .ok_or_else(|| input(format!("{}: not a catalogue table", file.display())))?;
    if tag.key != index.key || tag.scenario.mask != entry.mask {
        return Err(input(format!(
            "{}: holds scenario `{}` {} of catalogue {}, but the index lists `{}` {} of catalogue {}",
            file.display(),
            tag.scenario.name,
            tag.scenario.mask,
            tag.key,
            entry.name,
            entry.mask,
            index.key
        )));
    }
    if args.json {
        let v = json!({
            "file": file.display().to_string(),
            "k": entry.k,
            "scenario": entry.name,
            "scenario_mask": entry.mask,
            "mask": mask,
            "match": kind,
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("JSON"));
    } else {
        let how = match kind {
            MatchKind::Exact => "exact".to_string(),
            MatchKind::Conservative { extra } => format!(
                "conservative: the scenario loses {extra} more primitive(s); fly it on the automaton it embeds \
                 (its values are achievable upper bounds)"
            ),
        };
        println!("{} (scenario {} `{}` {}; {how})", file.display(), entry.k, entry.name, entry.mask);
    }
    Ok(EXIT_OK)
}
