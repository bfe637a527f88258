//! Interpolation and storage benchmarks.
//!
//! Each interpolation bench evaluates a fixed batch of seeded pseudo-random
//! queries (xorshift64*, reproducible across runs), so the reported
//! throughput is queries per second. Run quickly with
//! `cargo bench -p vfguide-grid -- --quick`.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use vfguide_grid::storage::{decode, encode, Precision, VfFile};
use vfguide_grid::{Axis, Grid, ValueTable};

const QUERIES: usize = 4096;

/// xorshift64* pseudo-random numbers: tiny, deterministic, no dependency.
struct XorShift(u64);

impl XorShift {
    fn new(seed: u64) -> Self {
        Self(seed.max(1))
    }

    fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    /// Uniform in `[0, 1)`.
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// Smooth test function values at every node.
fn sample(grid: &Grid) -> Vec<f64> {
    (0..grid.len())
        .map(|n| {
            let x = grid.coords(n);
            x.iter().enumerate().map(|(k, v)| (v * (k + 1) as f64 * 0.01).sin()).sum::<f64>() + 10.0
        })
        .collect()
}

/// Queries uniformly inside the domain (periodic axes: over two periods).
fn queries(grid: &Grid, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = XorShift::new(seed);
    (0..QUERIES)
        .map(|_| {
            grid.axes()
                .iter()
                .map(|a| match a.period() {
                    Some(p) => rng.range(a.min() - p, a.min() + p),
                    None => rng.range(a.min(), a.max()),
                })
                .collect()
        })
        .collect()
}

fn bench_grid(c: &mut Criterion, group: &str, cases: Vec<(&str, Grid)>) {
    let mut g = c.benchmark_group(group);
    g.throughput(Throughput::Elements(QUERIES as u64));
    for (name, grid) in cases {
        let values = sample(&grid);
        let qs = queries(&grid, 0x5eed_0001);
        g.bench_function(BenchmarkId::new("interpolate", name), |b| {
            b.iter(|| {
                let mut acc = 0.0;
                for q in &qs {
                    acc += grid.interpolate(black_box(&values), black_box(q));
                }
                acc
            })
        });
        g.bench_function(BenchmarkId::new("with_gradient", name), |b| {
            b.iter(|| {
                let mut acc = 0.0;
                for q in &qs {
                    let (v, d) = grid.interpolate_with_gradient(black_box(&values), black_box(q));
                    acc += v + d[0];
                }
                acc
            })
        });
    }
    g.finish();
}

fn interp_1d(c: &mut Criterion) {
    let uniform = Axis::uniform(-2000.0, 2000.0, 4001).unwrap();
    // same span, non-uniform breakpoints: binary search instead of O(1) lookup
    let explicit =
        Axis::explicit((0..4001).map(|i| -2000.0 + i as f64 + 0.3 * ((i as f64) * 0.7).sin()).collect()).unwrap();
    bench_grid(
        c,
        "interp-1d-4001",
        vec![("uniform", Grid::new(vec![uniform]).unwrap()), ("explicit", Grid::new(vec![explicit]).unwrap())],
    );
}

fn interp_2d(c: &mut Criterion) {
    let grid =
        Grid::new(vec![Axis::uniform(-1000.0, 1000.0, 201).unwrap(), Axis::uniform(-600.0, 600.0, 121).unwrap()])
            .unwrap();
    bench_grid(c, "interp-2d-201x121", vec![("uniform", grid)]);
}

fn grid_3d() -> Grid {
    Grid::new(vec![
        Axis::uniform(0.0, 5000.0, 100).unwrap(),
        Axis::explicit((0..100).map(|i| -180.0 + 3.6 * i as f64 + 0.5 * (i as f64).sin()).collect()).unwrap(),
        Axis::periodic(0.0, 360.0, 100).unwrap(),
    ])
    .unwrap()
}

fn interp_3d(c: &mut Criterion) {
    bench_grid(c, "interp-3d-100^3-periodic", vec![("uniform-explicit-periodic", grid_3d())]);
}

fn storage(c: &mut Criterion) {
    let grid = grid_3d();
    let values = sample(&grid);
    let file = VfFile::new(ValueTable::new(grid, 1, values).unwrap());
    let mut g = c.benchmark_group("storage-1M-values");
    g.sample_size(10);
    g.throughput(Throughput::Elements(file.table.values().len() as u64));
    for p in [Precision::F32, Precision::F64] {
        let bytes = encode(&file, p);
        g.bench_function(BenchmarkId::new("encode", format!("{p:?}")), |b| b.iter(|| encode(black_box(&file), p)));
        g.bench_function(BenchmarkId::new("decode", format!("{p:?}")), |b| b.iter(|| decode(black_box(&bytes))));
    }
    g.finish();
}

criterion_group!(benches, interp_1d, interp_2d, interp_3d, storage);
criterion_main!(benches);
