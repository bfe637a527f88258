//! Synthesises the automaton of a linear-model file and prints a summary:
//! `cargo run --release -p vfguide-synth --example synth_model -- MODEL.toml`.
use std::time::Instant;

fn main() {
    let path = std::env::args().nth(1).expect("usage: synth_model MODEL.toml");
    let text = std::fs::read_to_string(&path).expect("read");
    let model = vfguide_synth::parse_model(&text, &path).unwrap_or_else(|e| panic!("{e}"));
    let t = Instant::now();
    let s = vfguide_synth::synthesize_automaton(&model, &|| {}).unwrap_or_else(|e| panic!("{e}"));
    println!("{} pairs in {:.2} s", s.pairs.len(), t.elapsed().as_secs_f64());
    for p in &s.pairs {
        match &p.maneuver {
            Some(m) => println!(
                "{:>2} -> {:>2}: {:6.2} s  dx {:8.1} dz {:7.1}",
                p.from, p.to, m.duration_s, m.displacement[0], m.displacement[1]
            ),
            None => println!("{:>2} -> {:>2}: unreachable", p.from, p.to),
        }
    }
}
