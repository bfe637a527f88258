//! `cargo xtask fuzz [--cases N] [--target NAME]... [--seed S]`: fuzz every
//! input path of vfguide on stable Rust (docs/RELIABILITY.md).
//!
//! Each input is a mutation of a valid file ([`mutate`]) given to a target
//! ([`targets`]) inside `catch_unwind`, with the allocation watch armed
//! ([`alloc`]). A finding is a panic, an allocation above the target's bound
//! (a request the input's size does not pay for), or a wrong answer (an
//! error that does not name the file, an accepted spec that does not
//! round-trip...). Each finding is saved as `target/fuzz/<target>/crash-N`
//! (the input bytes) with `crash-N.txt` (what happened). The run prints, per
//! target, the inputs run, the findings and the wall time, and fails if any.

pub mod alloc;
pub mod mutate;
pub mod targets;

use std::panic::{self, AssertUnwindSafe};
use std::path::PathBuf;
use std::time::Instant;

use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

use self::targets::{Kind, Target, Verdict};

/// The outcome of one input.
#[derive(Debug, Clone, PartialEq)]
pub enum Finding {
    /// The call panicked, with this message.
    Panic(String),
    /// The call allocated this many bytes in one request (bound given).
    Alloc {
        /// Largest single request, bytes.
        bytes: usize,
        /// The target's bound for this input, bytes.
        bound: usize,
    },
    /// The call answered wrongly.
    Wrong(String),
}

impl std::fmt::Display for Finding {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Finding::Panic(m) => write!(f, "panic: {m}"),
            Finding::Alloc { bytes, bound } => write!(f, "allocation of {bytes} bytes (bound {bound} bytes)"),
            Finding::Wrong(m) => write!(f, "wrong answer: {m}"),
        }
    }
}

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "(non-string panic payload)".into()
    }
}

/// Run one input through `t`: `Ok(true)` when accepted, `Ok(false)` when
/// rejected with a proper error (naming the file or item), else the finding.
pub fn run_one(t: &Target, input: &[u8], crash: &alloc::CrashPath) -> Result<bool, Finding> {
    let (r, largest) = alloc::watch(input, crash, || panic::catch_unwind(AssertUnwindSafe(|| (t.run)(input))));
    match r {
        Err(p) => Err(Finding::Panic(panic_message(&*p))),
        Ok(v) => {
            let bound = (t.alloc_bound)(input.len());
            if largest > bound {
                return Err(Finding::Alloc { bytes: largest, bound });
            }
            match v {
                Ok(()) => Ok(true),
                Err(Verdict::Rejected) => Ok(false),
                Err(Verdict::Bad(m)) => Err(Finding::Wrong(m)),
            }
        }
    }
}

/// The inputs of a target: a generator over its seeds.
pub struct Inputs {
    seeds: Vec<Vec<u8>>,
    kind: Kind,
    runner: TestRunner,
    text: proptest::strategy::BoxedStrategy<(mutate::Ix, Vec<mutate::TextOp>)>,
    bin: proptest::strategy::BoxedStrategy<(mutate::Ix, Vec<mutate::BinOp>, bool)>,
    sent: usize,
}

impl Inputs {
    /// A deterministic generator for `t` from `seed`.
    pub fn new(t: &Target, seed: u64) -> Self {
        let mut key = [0u8; 32];
        key[..8].copy_from_slice(&seed.to_le_bytes());
        key[8..8 + t.name.len().min(24)].copy_from_slice(&t.name.as_bytes()[..t.name.len().min(24)]);
        let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &key);
        Self {
            seeds: (t.seeds)(),
            kind: t.kind,
            runner: TestRunner::new_with_rng(Config::default(), rng),
            text: mutate::text_input().boxed(),
            bin: mutate::bin_input().boxed(),
            sent: 0,
        }
    }

    /// Number of seeds.
    pub fn n_seeds(&self) -> usize {
        self.seeds.len()
    }

    /// The next input: the seeds themselves first, then mutations.
    pub fn next_input(&mut self) -> Vec<u8> {
        self.sent += 1;
        if self.sent <= self.seeds.len() {
            return self.seeds[self.sent - 1].clone();
        }
        match self.kind {
            Kind::Text => {
                let (i, ops) = self.text.new_tree(&mut self.runner).expect("strategy").current();
                let seed = &self.seeds[i.at(self.seeds.len())];
                mutate::apply_text(seed, &self.seeds, &ops)
            }
            Kind::Binary => {
                let (i, ops, repair) = self.bin.new_tree(&mut self.runner).expect("strategy").current();
                mutate::apply_bin(&self.seeds[i.at(self.seeds.len())], &ops, repair)
            }
        }
    }
}

/// Result of fuzzing one target.
#[derive(Debug, Clone)]
pub struct Report {
    /// Target name.
    pub name: &'static str,
    /// Inputs run.
    pub inputs: u64,
    /// Inputs accepted (the rest were rejected with an error or are findings).
    pub accepted: u64,
    /// The findings: input and what happened.
    pub findings: Vec<(Vec<u8>, Finding)>,
    /// Wall time, s.
    pub wall_s: f64,
}

/// Fuzz `t` with `cases` inputs; stop early after `max_findings`; with
/// `progress`, a line on stderr every 30 s.
pub fn fuzz_target(
    t: &Target,
    cases: u64,
    seed: u64,
    max_findings: usize,
    crash: &alloc::CrashPath,
    progress: bool,
) -> Report {
    let start = Instant::now();
    let mut inputs = Inputs::new(t, seed);
    assert!(inputs.n_seeds() > 0, "fuzz target {} has no seeds", t.name);
    let mut findings = Vec::new();
    let mut n = 0;
    let mut accepted = 0;
    let mut last = Instant::now();
    while n < cases {
        let input = inputs.next_input();
        n += 1;
        if progress && n % 1024 == 0 && last.elapsed().as_secs() >= 30 {
            last = Instant::now();
            eprintln!(
                "[fuzz] {}: {n} inputs, {} findings, {:.0} s",
                t.name,
                findings.len(),
                start.elapsed().as_secs_f64()
            );
        }
        match run_one(t, &input, crash) {
            Ok(true) => accepted += 1,
            Ok(false) => {}
            Err(f) => {
                findings.push((input, f));
                if findings.len() >= max_findings {
                    break;
                }
            }
        }
    }
    Report { name: t.name, inputs: n, accepted, findings, wall_s: start.elapsed().as_secs_f64() }
}

/// The command: fuzz the selected targets, save and print findings.
pub fn run(cases: u64, only: &[String], seed: u64) -> Result<bool, String> {
    let all = targets::all();
    for o in only {
        if !all.iter().any(|t| t.name == o) {
            let names: Vec<&str> = all.iter().map(|t| t.name).collect();
            return Err(format!("unknown fuzz target `{o}`; targets: {}", names.join(", ")));
        }
    }
    // quiet panics: they are reported as findings
    panic::set_hook(Box::new(|_| {}));
    let out_root = crate::project_root().join("target/fuzz");
    let mut ok = true;
    println!(
        "{:<8} {:>12} {:>10} {:>9} {:>10} {:>12}",
        "target", "inputs", "accepted", "findings", "wall [s]", "inputs/s"
    );
    for t in all.iter().filter(|t| only.is_empty() || only.iter().any(|o| o == t.name)) {
        let dir = out_root.join(t.name);
        std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        // findings of an earlier run would be mistaken for this one's
        for e in std::fs::read_dir(&dir).map_err(|e| format!("cannot list {}: {e}", dir.display()))?.flatten() {
            if e.file_name().to_string_lossy().starts_with("crash-") {
                let _ = std::fs::remove_file(e.path());
            }
        }
        let crash = alloc::CrashPath::new(&dir.join("crash-over-cap"));
        let r = fuzz_target(t, cases, seed, 20, &crash, true);
        println!(
            "{:<8} {:>12} {:>10} {:>9} {:>10.1} {:>12.0}",
            r.name,
            r.inputs,
            r.accepted,
            r.findings.len(),
            r.wall_s,
            r.inputs as f64 / r.wall_s.max(1e-9)
        );
        println!("    {}", t.what);
        for (k, (input, f)) in r.findings.iter().enumerate() {
            ok = false;
            let path: PathBuf = dir.join(format!("crash-{k}"));
            grid::storage::write_bytes_atomic(&path, input).map_err(|e| e.to_string())?;
            let note = format!("{f}\n");
            grid::storage::write_bytes_atomic(&dir.join(format!("crash-{k}.txt")), note.as_bytes())
                .map_err(|e| e.to_string())?;
            let mut line = f.to_string();
            line.truncate(300);
            println!("    {}: {line}", path.display());
        }
    }
    let _ = panic::take_hook();
    Ok(ok)
}

#[cfg(test)]
mod tests {
    //! A small share of the fuzzing in `cargo test`: a few hundred mutated
    //! inputs per target, fast in debug.
    use super::*;

    const CASES: u64 = 300;

    fn small(name: &str) {
        let t = targets::all().into_iter().find(|t| t.name == name).expect("target");
        let dir = std::env::temp_dir();
        let crash = alloc::CrashPath::new(&dir.join(format!("vfguide-fuzz-test-{name}-over-cap")));
        let r = fuzz_target(&t, CASES, 0x5eed, 5, &crash, false);
        assert_eq!(r.inputs, CASES);
        let shown: Vec<String> =
            r.findings.iter().map(|(i, f)| format!("{f}\ninput:\n{}", String::from_utf8_lossy(i))).collect();
        assert!(r.findings.is_empty(), "{} findings:\n{}", r.findings.len(), shown.join("\n---\n"));
    }

    #[test]
    fn fuzz_spec() {
        small("spec");
    }
    #[test]
    fn fuzz_grid() {
        small("grid");
    }
    #[test]
    fn fuzz_model() {
        small("model");
    }
    #[test]
    fn fuzz_query() {
        small("query");
    }
    #[test]
    fn fuzz_edits() {
        small("edits");
    }
    #[test]
    fn fuzz_vf() {
        small("vf");
    }

    fn varint(mut v: u64, out: &mut Vec<u8>) {
        loop {
            let b = (v & 0x7f) as u8;
            v >>= 7;
            if v == 0 {
                out.push(b);
                return;
            }
            out.push(b | 0x80);
        }
    }

    /// A `.vf` with a valid header and checksum whose payload claims `2^40`
    /// axis points (or values) but holds a few bytes.
    fn huge_claim(values: bool) -> Vec<u8> {
        let mut p = vec![0u8; 6]; // default metadata: empty strings and lists
        varint(1, &mut p); // one axis
        varint(0, &mut p); // unnamed
        if values {
            varint(2, &mut p);
            p.extend_from_slice(&0f64.to_le_bytes());
            p.extend_from_slice(&1f64.to_le_bytes());
            p.extend_from_slice(&[0, 1]); // no period; uniform: Some(
            p.extend_from_slice(&0f64.to_le_bytes());
            p.extend_from_slice(&1f64.to_le_bytes());
            varint(1, &mut p); // modes
            varint(0, &mut p); // StoredValues::F32
            varint(1 << 40, &mut p);
        } else {
            varint(1 << 40, &mut p);
        }
        p.extend_from_slice(&[0x3f; 16]);
        let h = grid::storage::VfHeader {
            version: 1,
            flags: if values { 1 } else { 0 },
            crc32: mutate::crc32(&p),
            payload_len: p.len() as u64,
        };
        let mut f = h.to_bytes().to_vec();
        f.extend_from_slice(&p);
        f
    }

    /// A version-2 `.vf` with u16 values whose offsets (`which = 0`), steps
    /// (1), raw code bytes (2) or delta code bytes (3) claim `2^40` entries
    /// but hold a few bytes.
    fn huge_u16_claim(which: usize) -> Vec<u8> {
        let mut p = vec![0u8; 6];
        varint(1, &mut p); // one axis
        varint(0, &mut p);
        varint(2, &mut p);
        p.extend_from_slice(&0f64.to_le_bytes());
        p.extend_from_slice(&1f64.to_le_bytes());
        p.extend_from_slice(&[0, 1]);
        p.extend_from_slice(&0f64.to_le_bytes());
        p.extend_from_slice(&1f64.to_le_bytes());
        varint(1, &mut p); // modes
        varint(2, &mut p); // StoredValues::U16
        for k in 0..2 {
            varint(if which == k { 1 << 40 } else { 1 }, &mut p);
            p.extend_from_slice(&0.5f64.to_le_bytes());
        }
        p.extend_from_slice(&0.25f64.to_le_bytes()); // stated bound
        varint(if which == 3 { 1 } else { 0 }, &mut p); // Codes::Raw or Codes::Delta
        varint(if which >= 2 { 1 << 40 } else { 4 }, &mut p);
        p.extend_from_slice(&[0x3f; 16]);
        let h = grid::storage::VfHeader {
            version: 2,
            flags: grid::storage::FLAG_U16,
            crc32: mutate::crc32(&p),
            payload_len: p.len() as u64,
        };
        let mut f = h.to_bytes().to_vec();
        f.extend_from_slice(&p);
        f
    }

    #[test]
    fn the_vf_seeds_hold_every_precision_and_both_u16_code_forms() {
        use grid::storage::{Codes, Precision, StoredValues, VfPayload, HEADER_LEN};
        let (mut raw, mut delta, mut precisions) = (0, 0, Vec::new());
        for b in targets::vf_seed_bytes() {
            precisions.push(grid::storage::read_header(&b).unwrap().precision());
            let p: VfPayload = postcard::from_bytes(&b[HEADER_LEN..]).unwrap();
            match p.table.values {
                StoredValues::U16(q) if matches!(q.codes, Codes::Raw(_)) => raw += 1,
                StoredValues::U16(_) => delta += 1,
                _ => {}
            }
        }
        assert_eq!((raw, delta), (3, 3));
        for want in [Precision::F32, Precision::F64, Precision::U16] {
            assert!(precisions.contains(&want), "{want:?}");
        }
    }

    #[test]
    fn a_u16_vf_claiming_2_pow_40_entries_is_rejected_without_allocating_them() {
        let t = targets::all().into_iter().find(|t| t.name == "vf").unwrap();
        let crash = alloc::CrashPath::new(&std::env::temp_dir().join("vfguide-fuzz-huge-u16"));
        for which in 0..4 {
            let bytes = huge_u16_claim(which);
            let e = grid::storage::decode(&bytes).unwrap_err();
            assert!(matches!(e, grid::storage::StorageError::Decode(_)), "{which}: {e}");
            assert_eq!(run_one(&t, &bytes, &crash), Ok(false), "which = {which}");
        }
    }

    #[test]
    fn a_vf_claiming_2_pow_40_points_is_rejected_without_allocating_them() {
        let t = targets::all().into_iter().find(|t| t.name == "vf").unwrap();
        let crash = alloc::CrashPath::new(&std::env::temp_dir().join("vfguide-fuzz-huge"));
        for values in [false, true] {
            let bytes = huge_claim(values);
            let e = grid::storage::decode(&bytes).unwrap_err();
            assert!(matches!(e, grid::storage::StorageError::Decode(_)), "{e}");
            // rejected with an error naming the file, and no request beyond 1 MiB + 64 bytes/byte
            assert_eq!(run_one(&t, &bytes, &crash), Ok(false), "values = {values}");
        }
    }

    /// Regression: the first lookup on a logarithmic axis of 10^6 points
    /// built a 229 MB bucket index (found by `cargo xtask fuzz --cases 1000000`).
    #[test]
    fn a_large_logarithmic_axis_allocates_within_bound() {
        let t = targets::all().into_iter().find(|t| t.name == "grid").unwrap();
        let crash = alloc::CrashPath::new(&std::env::temp_dir().join("vfguide-fuzz-log-axis"));
        let spec = b"format = \"vfguide-grid/1\"\ninfinity = \"strict\"\n\n[[axis]]\nkind = \"logarithmic\"\n\
                     name = \"r [ft]\"\nmin = 3\nmax = 1000.0\nn = 1000000\n";
        assert_eq!(run_one(&t, spec, &crash), Ok(true));
    }

    #[test]
    fn seeds_are_accepted() {
        // every seed is a valid input: the targets accept it (a target whose
        // seeds are all rejected would fuzz only the first parse error)
        for t in targets::all() {
            for (k, s) in (t.seeds)().iter().enumerate() {
                let r = (t.run)(s);
                let accepted = t.name == "query" || r.is_ok();
                assert!(accepted, "target {} seed {k} is rejected: {r:?}", t.name);
            }
        }
    }

    #[test]
    fn a_panicking_target_is_a_finding() {
        fn boom(_: &[u8]) -> Result<(), Verdict> {
            panic!("boom")
        }
        fn big(_: &[u8]) -> Result<(), Verdict> {
            let v = vec![0u8; 50 << 20];
            std::hint::black_box(&v);
            Ok(())
        }
        let mut t = targets::all().remove(0);
        let crash = alloc::CrashPath::new(&std::env::temp_dir().join("vfguide-fuzz-selftest"));
        let prev = panic::take_hook();
        panic::set_hook(Box::new(|_| {}));
        t.run = boom;
        let f = run_one(&t, b"x", &crash).err();
        panic::set_hook(prev);
        assert_eq!(f, Some(Finding::Panic("boom".into())));
        t.run = big;
        t.alloc_bound = |_| 1 << 20;
        assert!(matches!(run_one(&t, b"x", &crash).err(), Some(Finding::Alloc { bytes, .. }) if bytes >= 50 << 20));
    }
}
