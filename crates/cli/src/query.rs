//! The query-line parser of `vfguide query`: one JSON object per line,
//! `{"trim": N, "state": [x, ...]}`.
//!
//! A hand-written parser for the common shape (keys in any order, any JSON
//! whitespace) and serde_json as the fallback for anything else (escaped
//! keys...), so a line costs no allocation on the fast path. It lives in the
//! library so that `cargo xtask fuzz` can call it: any byte string is a
//! [`Query`] or an error message, never a panic.

use std::collections::HashMap;
use std::io::{self, BufRead, Write};

use grid::MAX_DIMS;
use guidance::ValueFile;

/// A parsed query.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Query {
    /// Trim id.
    pub trim: i64,
    /// State components.
    pub state: [f64; MAX_DIMS],
    /// Number of components.
    pub dim: usize,
}

/// Why a line is not a query.
#[derive(Debug, Clone, PartialEq)]
pub enum ParseError {
    /// The fast parser gave up; try the general JSON parser.
    Fallback,
    /// A definite error message.
    Msg(String),
}

struct Cursor<'a> {
    b: &'a [u8],
    i: usize,
}

impl Cursor<'_> {
    #[inline]
    fn ws(&mut self) {
        while self.i < self.b.len() && matches!(self.b[self.i], b' ' | b'\t' | b'\r' | b'\n') {
            self.i += 1;
        }
    }
    #[inline]
    fn eat(&mut self, c: u8) -> bool {
        self.ws();
        if self.i < self.b.len() && self.b[self.i] == c {
            self.i += 1;
            true
        } else {
            false
        }
    }
    #[inline]
    fn number(&mut self) -> Option<&[u8]> {
        self.ws();
        let s = self.i;
        while self.i < self.b.len() && matches!(self.b[self.i], b'0'..=b'9' | b'-' | b'+' | b'.' | b'e' | b'E') {
            self.i += 1;
        }
        (self.i > s).then(|| &self.b[s..self.i])
    }
    #[inline]
    fn key(&mut self) -> Option<(usize, usize)> {
        if !self.eat(b'"') {
            return None;
        }
        let s = self.i;
        while self.i < self.b.len() && self.b[self.i] != b'"' {
            if self.b[self.i] == b'\\' {
                return None; // escaped key: leave it to serde_json
            }
            self.i += 1;
        }
        if self.i >= self.b.len() {
            return None;
        }
        let k = (s, self.i);
        self.i += 1;
        Some(k)
    }
}

#[inline]
fn parse_f64(tok: &[u8]) -> Option<f64> {
    // JSON numbers are ASCII; std's parser is exact (Eisel-Lemire)
    let s = std::str::from_utf8(tok).ok()?;
    if s.starts_with('+') || s.contains("inf") || s.contains("nan") {
        return None;
    }
    s.parse::<f64>().ok()
}

/// Fast path: `{"trim": N, "state": [x, ...]}` with keys in any order.
pub fn parse_fast(line: &[u8]) -> Result<Query, ParseError> {
    let mut c = Cursor { b: line, i: 0 };
    if !c.eat(b'{') {
        return Err(ParseError::Fallback);
    }
    let mut trim = None;
    let mut state = [0.0; MAX_DIMS];
    let mut dim = None;
    loop {
        let Some((ks, ke)) = c.key() else { return Err(ParseError::Fallback) };
        let key = &line[ks..ke];
        if !c.eat(b':') {
            return Err(ParseError::Fallback);
        }
        match key {
            b"trim" => {
                let tok = c.number().ok_or(ParseError::Fallback)?;
                let s = std::str::from_utf8(tok).map_err(|_| ParseError::Fallback)?;
                trim = Some(s.parse::<i64>().map_err(|_| ParseError::Fallback)?);
            }
            b"state" => {
                if !c.eat(b'[') {
                    return Err(ParseError::Fallback);
                }
                let mut n = 0;
                if !c.eat(b']') {
                    loop {
                        let tok = c.number().ok_or(ParseError::Fallback)?;
                        let v = parse_f64(tok).ok_or(ParseError::Fallback)?;
                        if n == MAX_DIMS {
                            return Err(ParseError::Msg(format!("state has more than {MAX_DIMS} components")));
                        }
                        state[n] = v;
                        n += 1;
                        if c.eat(b',') {
                            continue;
                        }
                        if c.eat(b']') {
                            break;
                        }
                        return Err(ParseError::Fallback);
                    }
                }
                dim = Some(n);
            }
            _ => return Err(ParseError::Fallback),
        }
        if c.eat(b',') {
            continue;
        }
        if c.eat(b'}') {
            break;
        }
        return Err(ParseError::Fallback);
    }
    c.ws();
    if c.i != line.len() {
        return Err(ParseError::Fallback);
    }
    match (trim, dim) {
        (Some(trim), Some(dim)) => Ok(Query { trim, state, dim }),
        _ => Err(ParseError::Fallback),
    }
}

/// General path with serde_json, producing precise error messages.
pub fn parse_slow(line: &[u8]) -> Result<Query, String> {
    let v: serde_json::Value = serde_json::from_slice(line).map_err(|e| format!("invalid JSON: {e}"))?;
    let obj = v.as_object().ok_or("expected an object {\"trim\": ID, \"state\": [...]}")?;
    for k in obj.keys() {
        if k != "trim" && k != "state" {
            return Err(format!("unknown key {k:?}; a query has exactly \"trim\" and \"state\""));
        }
    }
    let trim = obj.get("trim").ok_or("missing \"trim\" (the trim id)")?;
    let trim = trim.as_i64().ok_or_else(|| format!("\"trim\" must be an integer trim id, got {trim}"))?;
    let st = obj.get("state").ok_or("missing \"state\" (a list of numbers)")?;
    let arr = st.as_array().ok_or_else(|| format!("\"state\" must be a list of numbers, got {st}"))?;
    if arr.len() > MAX_DIMS {
        return Err(format!("state has {} components; at most {MAX_DIMS}", arr.len()));
    }
    let mut state = [0.0; MAX_DIMS];
    for (i, x) in arr.iter().enumerate() {
        state[i] = x.as_f64().ok_or_else(|| format!("state component {i} is not a number: {x}"))?;
    }
    Ok(Query { trim, state, dim: arr.len() })
}

/// Parse one line: fast path first, then serde_json.
pub fn parse_line(line: &[u8]) -> Result<Query, String> {
    match parse_fast(line) {
        Ok(q) => Ok(q),
        Err(ParseError::Msg(m)) => Err(m),
        Err(ParseError::Fallback) => parse_slow(line),
    }
}

/// Trim id -> table mode lookup.
struct Modes {
    dense: Vec<u32>,
    sparse: HashMap<i64, usize>,
}

impl Modes {
    fn new(vf: &ValueFile) -> Self {
        let m = vf.table().modes();
        let ids: Vec<Option<u32>> = (0..m).map(|k| vf.metadata().trim_of(k)).collect();
        let max = ids.iter().flatten().copied().max().unwrap_or(0) as usize;
        if max < 1 << 16 {
            let mut dense = vec![u32::MAX; max + 1];
            for (k, id) in ids.iter().enumerate() {
                if let Some(id) = id {
                    dense[*id as usize] = k as u32;
                }
            }
            Modes { dense, sparse: HashMap::new() }
        } else {
            let sparse = ids.iter().enumerate().filter_map(|(k, id)| id.map(|i| (i as i64, k))).collect();
            Modes { dense: Vec::new(), sparse }
        }
    }
    #[inline]
    fn get(&self, id: i64) -> Option<usize> {
        if !self.dense.is_empty() {
            let i = usize::try_from(id).ok()?;
            let m = *self.dense.get(i)?;
            return (m != u32::MAX).then_some(m as usize);
        }
        self.sparse.get(&id).copied()
    }
}

fn json_escape(s: &str) -> String {
    serde_json::to_string(s).expect("string")
}

/// Answer every line of `input` on `out`: one `{"cost": J}`, `{"cost":
/// null}` (with a `note` outside the grid) or `{"error": ...}` line per
/// non-blank input line. Returns the number of queries read.
///
/// # Errors
/// Only I/O errors of `input` or `out`; a bad line is an `error` line.
pub fn answer<R: BufRead, W: Write>(vf: &ValueFile, mut input: R, out: &mut W) -> io::Result<usize> {
    let table = vf.table();
    let grid = table.grid();
    let dim = grid.dim();
    let modes = Modes::new(vf);
    let known: Vec<String> =
        (0..table.modes()).filter_map(|m| vf.metadata().trim_of(m)).map(|i| i.to_string()).collect();
    let known = known.join(", ");
    let names: Vec<String> = grid
        .axes()
        .iter()
        .enumerate()
        .map(|(k, a)| if a.name().is_empty() { format!("s[{k}]") } else { a.name().to_string() })
        .collect();
    let mut line = Vec::with_capacity(256);
    let mut count = 0;
    loop {
        line.clear();
        if input.read_until(b'\n', &mut line)? == 0 {
            break;
        }
        let body = line.trim_ascii();
        if body.is_empty() {
            continue;
        }
        count += 1;
        let q = match parse_line(body) {
            Ok(q) => q,
            Err(e) => {
                writeln!(out, "{{\"error\": {}}}", json_escape(&e))?;
                continue;
            }
        };
        let Some(mode) = modes.get(q.trim) else {
            let e = format!("unknown trim {}; the value function has trims {known}", q.trim);
            writeln!(out, "{{\"error\": {}}}", json_escape(&e))?;
            continue;
        };
        if q.dim != dim {
            let e = format!("state has {} components; this value function needs {dim} ({})", q.dim, names.join(", "));
            writeln!(out, "{{\"error\": {}}}", json_escape(&e))?;
            continue;
        }
        let s = &q.state[..dim];
        // read as the DP did (and as `vfguide plan` and `plot` do)
        let j = vf.value(mode, s);
        if j.is_finite() {
            writeln!(out, "{{\"cost\": {j}}}")?;
        } else if grid.contains(s) {
            out.write_all(b"{\"cost\": null}\n")?;
        } else {
            let k = (0..dim).find(|&k| grid.axes()[k].locate(s[k]).is_none()).unwrap_or(0);
            let a = &grid.axes()[k];
            let note = format!("state outside the grid: {} = {} is not in [{}, {}]", names[k], s[k], a.min(), a.max());
            writeln!(out, "{{\"cost\": null, \"note\": {}}}", json_escape(&note))?;
        }
    }
    Ok(count)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_parser_accepts_common_shapes() {
        let q = parse_fast(br#"{"trim": 12, "state": [-5.5]}"#).unwrap();
        assert_eq!((q.trim, q.dim, q.state[0]), (12, 1, -5.5));
        let q = parse_fast(br#" { "state" : [1e3, 2, -3.25E-1] , "trim":3 } "#).unwrap();
        assert_eq!((q.trim, q.dim), (3, 3));
        assert_eq!(&q.state[..3], &[1000.0, 2.0, -0.325]);
    }

    #[test]
    fn bad_lines_give_messages() {
        assert!(parse_line(b"{\"trim\": 1}").unwrap_err().contains("missing \"state\""));
        assert!(parse_line(b"not json").unwrap_err().contains("invalid JSON"));
        assert!(parse_line(br#"{"trim": 1, "state": [1], "x": 2}"#).unwrap_err().contains("unknown key"));
        assert!(parse_line(br#"{"trim": "a", "state": [1]}"#).unwrap_err().contains("integer"));
        assert!(parse_line(br#"{"trim": 1, "state": ["a"]}"#).unwrap_err().contains("not a number"));
        // escaped key goes through serde_json and is accepted
        assert_eq!(parse_line(br#"{"tr\u0069m": 1, "state": [2]}"#).unwrap().trim, 1);
    }
}
