//! Tick positions and number formatting.

/// A "nice" step (1, 2, 2.5 or 5 times a power of ten) giving about `target` intervals.
pub(crate) fn nice_step(span: f64, target: usize) -> f64 {
    let target = target.max(1) as f64;
    let raw = (span / target).abs();
    if !raw.is_finite() || raw <= 0.0 {
        return 1.0;
    }
    let mag = 10f64.powf(raw.log10().floor());
    let norm = raw / mag;
    let m = if norm <= 1.0 {
        1.0
    } else if norm <= 2.0 {
        2.0
    } else if norm <= 2.5 {
        2.5
    } else if norm <= 5.0 {
        5.0
    } else {
        10.0
    };
    m * mag
}

/// Ticks inside `[lo, hi]` with a nice step for about `target` intervals.
pub(crate) fn ticks(lo: f64, hi: f64, target: usize) -> (Vec<f64>, f64) {
    let step = nice_step(hi - lo, target);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    let mut v = Vec::new();
    if last >= first && last - first < 10_000 {
        for k in first..=last {
            let t = k as f64 * step;
            v.push(if t.abs() < step * 1e-9 { 0.0 } else { t });
        }
    }
    (v, step)
}

/// Decimals needed to show multiples of `step` exactly.
fn decimals(step: f64) -> usize {
    if !(step.is_finite() && step > 0.0) {
        return 2;
    }
    let mut d = 0usize;
    let mut s = step;
    while d < 8 && (s - s.round()).abs() > 1e-6 * s.max(1e-300) {
        s *= 10.0;
        d += 1;
    }
    d
}

/// Format a tick value that is a multiple of `step`, with a typographic minus sign.
pub(crate) fn fmt_tick(v: f64, step: f64) -> String {
    let big = v.abs().max(step.abs());
    let s = if big >= 1e6 || (step.abs() < 1e-4 && step != 0.0) {
        let e = format!("{:.2e}", v);
        tidy_exp(&e)
    } else {
        let v = if v.abs() < step.abs() * 1e-6 { 0.0 } else { v };
        format!("{:.*}", decimals(step), v)
    };
    s.replace('-', "\u{2212}")
}

/// Format a general value with about 4 significant digits.
pub(crate) fn fmt_value(v: f64) -> String {
    if v.is_infinite() {
        return if v > 0.0 { "inf".into() } else { "\u{2212}inf".into() };
    }
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    let s = if !(1e-3..1e6).contains(&a) {
        tidy_exp(&format!("{:.2e}", v))
    } else {
        let digits = (3 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{:.*}", digits, v);
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    s.replace('-', "\u{2212}")
}

fn tidy_exp(e: &str) -> String {
    // "1.50e-5" -> "1.5e-5"
    match e.split_once('e') {
        Some((m, x)) => {
            let m = if m.contains('.') { m.trim_end_matches('0').trim_end_matches('.') } else { m };
            format!("{m}e{x}")
        }
        None => e.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_ticks() {
        let (t, s) = ticks(-5.0, 5.0, 10);
        assert_eq!(s, 1.0);
        assert_eq!(t.len(), 11);
        assert_eq!(fmt_tick(0.30000000000000004, 0.1), "0.3");
        assert_eq!(fmt_tick(-2.0, 0.5), "\u{2212}2.0");
        assert_eq!(fmt_value(9.16515), "9.165");
        assert_eq!(fmt_value(12.0), "12");
    }
}
