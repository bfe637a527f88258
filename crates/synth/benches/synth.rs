//! LP maneuver synthesis: one maneuver (bisection + L1 stage) and the whole
//! longitudinal automaton of `examples/longitudinal-model.toml` (70 pairs,
//! rayon). `cargo bench -p vfguide-synth --bench synth`.

use criterion::{criterion_group, criterion_main, Criterion};
use vfguide_synth::{parse_model, synthesize, synthesize_automaton, ProblemSpec};

fn model() -> vfguide_synth::LinearModel {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/longitudinal-model.toml");
    let text = std::fs::read_to_string(&path).expect("example model");
    parse_model(&text, "longitudinal-model.toml").expect("valid")
}

fn bench(c: &mut Criterion) {
    let m = model();
    // trim 4 (300 ft/s level) -> trim 6 (500 ft/s level): the longest maneuver, 13 s = 65 steps
    let (from, to) = (&m.trims[3], &m.trims[5]);
    let mut spec = ProblemSpec::new(m.a.clone(), m.b.clone(), from.state.clone(), to.state.clone(), m.dt);
    spec.x_min = m.state_min.clone();
    spec.x_max = m.state_max.clone();
    spec.u_min = m.input_min.clone();
    spec.u_max = m.input_max.clone();
    spec.u_to = Some(to.input.clone());
    spec.u_ref = Some(to.input.clone());
    spec.weights = Some(m.input_weights.clone());
    let problem = spec.check().expect("valid problem");
    let n_max = (m.max_duration_s / m.dt).floor() as usize;
    c.bench_function("synth/one maneuver 4->6 (bisection + L1)", |b| {
        b.iter(|| synthesize(&problem, n_max).expect("solves").expect("reachable"))
    });
    let mut g = c.benchmark_group("synth");
    g.sample_size(10);
    g.bench_function("longitudinal automaton, 70 maneuvers", |b| {
        b.iter(|| synthesize_automaton(&m, &|| {}).expect("synthesises"))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
