//! `vfguide query FILE.vf`: JSON lines in, `{"cost": x}` lines out.
//!
//! Built for throughput: one reused input buffer, the line parser of
//! `vfguide_cli::query` (a hand-written fast path, serde_json as the
//! fallback), a buffered writer and no allocation per line on the fast path.

use std::io::{self, BufReader, BufWriter, Write};

use crate::cli::QueryArgs;
use crate::error::{runtime, CmdResult};
use crate::files::load_vf;
use vfguide_cli::query::answer;

/// Run `vfguide query`.
pub fn run(args: QueryArgs) -> CmdResult {
    let vf = load_vf(&args.vf)?;
    let stdin = io::stdin();
    let input = BufReader::with_capacity(1 << 16, stdin.lock());
    let stdout = io::stdout();
    let mut out = BufWriter::with_capacity(1 << 16, stdout.lock());
    let r = answer(&vf, input, &mut out).and_then(|_| out.flush());
    match r {
        Ok(()) => Ok(0),
        Err(e) if e.kind() == io::ErrorKind::BrokenPipe => Ok(0),
        Err(e) => Err(runtime(format!("query I/O failed: {e}"))),
    }
}
