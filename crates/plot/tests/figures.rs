//! Every figure renders valid SVG for normal and awkward data, and bad input is an error.

use resvg::usvg;
use vfguide_plot::*;

fn lin(a: f64, b: f64, n: usize) -> Vec<f64> {
    if n == 1 {
        return vec![a];
    }
    (0..n).map(|i| a + (b - a) * i as f64 / (n - 1) as f64).collect()
}

/// Minimum time of the double integrator with |u| <= 1.
fn min_time(x1: f64, x2: f64) -> f64 {
    if x1 > -x2 * x2.abs() / 2.0 {
        x2 + 2.0 * (x1 + x2 * x2 / 2.0).sqrt()
    } else {
        -x2 + 2.0 * (-x1 + x2 * x2 / 2.0).sqrt()
    }
}

fn field(nx: usize, ny: usize, cap: f64) -> Field2 {
    Field2::from_fn(lin(-5.0, 5.0, nx), lin(-3.0, 3.0, ny), |a, b| {
        let t = min_time(a, b);
        if t > cap {
            f64::INFINITY
        } else {
            t
        }
    })
    .with_labels("J", "x1 (m)", "x2 (m/s)", "J (s)")
}

fn non_uniform() -> Field2 {
    let x = vec![-5.0, -4.9, -3.0, -0.1, 0.0, 0.05, 2.0, 5.0];
    let y = vec![-3.0, -2.99, 0.0, 0.5, 3.0];
    Field2::from_fn(x, y, min_time).with_labels("non-uniform", "x1 (m)", "x2 (m/s)", "J (s)")
}

#[track_caller]
fn assert_svg(svg: &str) {
    assert!(svg.starts_with("<svg"), "does not start with <svg: {}", &svg[..svg.len().min(80)]);
    assert!(svg.trim_end().ends_with("</svg>"));
    usvg::Tree::from_str(svg, &usvg::Options::default()).expect("SVG parses");
}

#[test]
fn heatmap_variants() {
    let s = heatmap(&field(41, 31, f64::INFINITY), &HeatmapStyle::default()).unwrap();
    assert_svg(&s);
    assert!(!s.contains("unreachable"), "no infinity, no legend entry");
    let s = heatmap(
        &field(41, 31, 6.0),
        &HeatmapStyle { overlays: vec![Curve::double_integrator_switching_curve(-3.0, 3.0)], ..Default::default() },
    )
    .unwrap();
    assert_svg(&s);
    assert!(s.contains("unreachable (J = inf)"));
    assert!(s.contains("switching curve"));
    assert!(s.contains("J (s)"));
    for (nx, ny) in [(1, 30), (30, 1), (1, 1), (2, 2)] {
        assert_svg(&heatmap(&field(nx, ny, 6.0), &HeatmapStyle::default()).unwrap());
    }
    assert_svg(&heatmap(&non_uniform(), &HeatmapStyle { equal_aspect: true, ..Default::default() }).unwrap());
    // all infinite, and a constant field
    let all_inf = Field2::new(lin(0.0, 1.0, 3), lin(0.0, 1.0, 2), vec![f64::INFINITY; 6]);
    assert_svg(&heatmap(&all_inf, &HeatmapStyle::default()).unwrap());
    let constant = Field2::new(lin(0.0, 1.0, 3), lin(0.0, 1.0, 2), vec![2.0; 6]);
    assert_svg(&heatmap(&constant, &HeatmapStyle::default()).unwrap());
    let neg_inf = Field2::new(vec![0.0, 1.0], vec![0.0], vec![f64::NEG_INFINITY, 1.0]);
    assert_svg(&heatmap(&neg_inf, &HeatmapStyle::default()).unwrap());
}

#[test]
fn field_errors() {
    let mut f = field(5, 4, 6.0);
    f.values.pop();
    assert!(matches!(heatmap(&f, &HeatmapStyle::default()), Err(PlotError::LengthMismatch { .. })));
    let mut f = field(5, 4, 6.0);
    f.values[7] = f64::NAN;
    assert_eq!(heatmap(&f, &HeatmapStyle::default()), Err(PlotError::NaN { what: "field values".into(), index: 7 }));
    let mut f = field(5, 4, 6.0);
    f.x[2] = f64::NAN;
    assert!(matches!(heatmap(&f, &HeatmapStyle::default()), Err(PlotError::NaN { .. })));
    let mut f = field(5, 4, 6.0);
    f.y.swap(0, 1);
    assert!(matches!(heatmap(&f, &HeatmapStyle::default()), Err(PlotError::BadAxis { .. })));
    let mut f = field(5, 4, 6.0);
    f.x[4] = f64::INFINITY;
    assert!(matches!(heatmap(&f, &HeatmapStyle::default()), Err(PlotError::BadAxis { .. })));
    let f = Field2::new(vec![], vec![1.0], vec![]);
    assert!(matches!(heatmap(&f, &HeatmapStyle::default()), Err(PlotError::Empty(_))));
    let f = field(5, 4, 6.0);
    assert!(heatmap(&f, &HeatmapStyle { range: Some((f64::NAN, 1.0)), ..Default::default() }).is_err());
    assert!(heatmap(&f, &HeatmapStyle { range: Some((2.0, 1.0)), ..Default::default() }).is_err());
    assert!(matches!(heatmap(&f, &HeatmapStyle { width: 10, ..Default::default() }), Err(PlotError::Invalid(_))));
    let bad_overlay = Curve::new("bad", vec![(0.0, 0.0), (f64::NAN, 1.0)]);
    assert!(matches!(
        heatmap(&f, &HeatmapStyle { overlays: vec![bad_overlay], ..Default::default() }),
        Err(PlotError::NaN { .. })
    ));
}

#[test]
fn difference_variants_and_errors() {
    let a = field(31, 21, 6.0);
    let b = Field2 { values: a.values.iter().map(|v| v * 1.2).collect(), ..a.clone() };
    assert_svg(&difference_map(&a, &b, &DifferenceStyle::default()).unwrap());
    // a few cells flip reachability both ways
    let mut b2 = b.clone();
    let finite = b2.values.iter().position(|v| v.is_finite()).unwrap();
    let inf = a.values.iter().position(|v| v.is_infinite()).unwrap();
    b2.values[finite] = f64::INFINITY;
    b2.values[inf] = 3.0;
    let s = difference_map(&a, &b2, &DifferenceStyle::default()).unwrap();
    assert_svg(&s);
    assert!(s.contains("became unreachable") && s.contains("became reachable") && s.contains("unreachable in both"));
    // identical fields: zero difference is fine
    assert_svg(&difference_map(&a, &a, &DifferenceStyle::default()).unwrap());
    // single row, non-uniform
    let r = field(20, 1, 6.0);
    assert_svg(&difference_map(&r, &r, &DifferenceStyle::default()).unwrap());
    let n = non_uniform();
    assert_svg(&difference_map(&n, &n, &DifferenceStyle { limit: Some(1.0), ..Default::default() }).unwrap());
    // errors
    let other = field(30, 21, 6.0);
    assert!(matches!(difference_map(&a, &other, &DifferenceStyle::default()), Err(PlotError::GridMismatch(_))));
    let mut shifted = a.clone();
    shifted.x[3] += 0.01;
    assert!(matches!(difference_map(&a, &shifted, &DifferenceStyle::default()), Err(PlotError::GridMismatch(_))));
    let mut nan = a.clone();
    nan.values[0] = f64::NAN;
    assert!(matches!(difference_map(&a, &nan, &DifferenceStyle::default()), Err(PlotError::NaN { .. })));
    assert!(difference_map(&a, &b, &DifferenceStyle { limit: Some(0.0), ..Default::default() }).is_err());
}

#[test]
fn contour_variants_and_errors() {
    let f = field(41, 31, f64::INFINITY);
    let g = VectorField::negative_gradient(&f).unwrap();
    let s = contour_with_vectors(&f, &[1.0, 2.0, 4.0, 6.0], Some(&g), &ContourStyle::default()).unwrap();
    assert_svg(&s);
    assert!(s.contains("contours of J (s)"));
    // infinities: skipped cells, shading, legend
    let f = field(41, 31, 5.0);
    let g = VectorField::negative_gradient(&f).unwrap();
    let s = contour_with_vectors(&f, &[], Some(&g), &ContourStyle { normalize_arrows: false, ..Default::default() })
        .unwrap();
    assert_svg(&s);
    assert!(s.contains("unreachable"));
    for (nx, ny) in [(1, 20), (20, 1), (1, 1)] {
        let f = field(nx, ny, 6.0);
        let g = VectorField::negative_gradient(&f).unwrap();
        assert_svg(&contour_with_vectors(&f, &[1.0], Some(&g), &ContourStyle::default()).unwrap());
        assert!(contour_lines(&f, 1.0).unwrap().is_empty());
    }
    let n = non_uniform();
    assert_svg(&contour_with_vectors(&n, &[2.0, 3.0], None, &ContourStyle::default()).unwrap());
    // errors
    assert!(matches!(
        contour_with_vectors(&n, &[f64::NAN], None, &ContourStyle::default()),
        Err(PlotError::Invalid(_))
    ));
    let mut bad = VectorField::negative_gradient(&n).unwrap();
    bad.u.pop();
    assert!(matches!(
        contour_with_vectors(&n, &[2.0], Some(&bad), &ContourStyle::default()),
        Err(PlotError::LengthMismatch { .. })
    ));
    let mut nan = n.clone();
    nan.values[3] = f64::NAN;
    assert!(contour_with_vectors(&nan, &[2.0], None, &ContourStyle::default()).is_err());
    assert!(contour_lines(&nan, 2.0).is_err());
}

#[test]
fn contour_lines_lie_on_the_level_on_non_uniform_grids() {
    // a plane is interpolated exactly, whatever the spacing
    let x = vec![-2.0, -1.9, -0.5, 0.0, 0.3, 1.7, 2.0];
    let y = vec![-1.0, -0.2, 0.1, 1.0];
    let f = Field2::from_fn(x, y, |a, b| a + 2.0 * b);
    let lines = contour_lines(&f, 0.5).unwrap();
    assert_eq!(lines.len(), 1);
    assert!(lines[0].len() >= 3);
    for &(a, b) in &lines[0] {
        assert!((a + 2.0 * b - 0.5).abs() < 1e-12);
    }
    // cells touching infinity carry no contour
    let mut g = f.clone();
    for v in g.values.iter_mut() {
        if *v > 1.0 {
            *v = f64::INFINITY;
        }
    }
    for line in contour_lines(&g, 0.9).unwrap() {
        for &(a, b) in &line {
            assert!((a + 2.0 * b - 0.9).abs() < 1e-12);
        }
    }
}

#[test]
fn negative_gradient_of_a_plane() {
    let f = Field2::from_fn(lin(0.0, 1.0, 5), vec![0.0, 0.1, 0.5, 1.0], |a, b| 3.0 * a - b);
    let g = VectorField::negative_gradient(&f).unwrap();
    for (u, v) in g.u.iter().zip(&g.v) {
        assert!((u + 3.0).abs() < 1e-12 && (v - 1.0).abs() < 1e-12);
    }
}

fn runs() -> Vec<Series> {
    let arc = |r: f64| (0..50).map(|i| (r * (i as f64 * 0.05).cos(), r * (i as f64 * 0.05).sin())).collect::<Vec<_>>();
    vec![Series::new("nominal", arc(1.0)), Series::new("reconfigured", arc(2.0)), Series::new("recalculated", arc(3.0))]
}

#[test]
fn trajectory_variants_and_errors() {
    let s = trajectories(
        &runs(),
        &TrajectoryStyle {
            title: "t".into(),
            x_label: "x (ft)".into(),
            y_label: "y (ft)".into(),
            goal: Some((0.0, 0.0)),
            tolerance: Some(0.2),
            overlays: vec![Curve::new("boundary", vec![(-5.0, 0.0), (5.0, 0.0)])],
            ..Default::default()
        },
    )
    .unwrap();
    assert_svg(&s);
    for name in ["nominal", "reconfigured", "recalculated", "goal", "tolerance", "boundary"] {
        assert!(s.contains(name), "{name} missing");
    }
    // colours as in the thesis: blue, black, red
    assert!(s.contains("#0053D6") && s.contains("#000000") && s.contains("#D62728"), "series colours");
    // one point, a vertical line, no equal aspect
    let one = vec![Series::new("p", vec![(1.0, 1.0)])];
    assert_svg(&trajectories(&one, &TrajectoryStyle::default()).unwrap());
    let vertical = vec![Series::new("v", vec![(0.0, 0.0), (0.0, 10.0)])];
    assert_svg(&trajectories(&vertical, &TrajectoryStyle { equal_aspect: false, ..Default::default() }).unwrap());
    assert_svg(&trajectories(&vertical, &TrajectoryStyle::default()).unwrap());
    // errors
    assert!(matches!(trajectories(&[], &TrajectoryStyle::default()), Err(PlotError::Empty(_))));
    assert!(matches!(trajectories(&[Series::new("e", vec![])], &TrajectoryStyle::default()), Err(PlotError::Empty(_))));
    let nan = vec![Series::new("n", vec![(0.0, 0.0), (f64::NAN, 1.0)])];
    assert!(matches!(trajectories(&nan, &TrajectoryStyle::default()), Err(PlotError::NaN { .. })));
    let inf = vec![Series::new("n", vec![(0.0, f64::INFINITY)])];
    assert!(trajectories(&inf, &TrajectoryStyle::default()).is_err());
    assert!(trajectories(&runs(), &TrajectoryStyle { tolerance: Some(-1.0), ..Default::default() }).is_err());
    assert!(trajectories(&runs(), &TrajectoryStyle { goal: Some((f64::NAN, 0.0)), ..Default::default() }).is_err());
}

#[test]
fn time_series_variants_and_errors() {
    let ts = vec![
        Series::new("nominal", (0..100).map(|i| (i as f64 * 0.1, 5.0 - i as f64 * 0.05)).collect()),
        Series::new("recalculated", (0..60).map(|i| (i as f64 * 0.2, 5.0 - i as f64 * 0.08)).collect()),
    ];
    let style =
        TimeSeriesStyle { y_label: "x (m)".into(), reference: Some(0.0), tolerance: Some(0.1), ..Default::default() };
    let s = time_series(&ts, &style).unwrap();
    assert_svg(&s);
    assert!(s.contains("t (s)") && s.contains("goal"));
    assert_svg(&time_series(&[Series::new("c", vec![(0.0, 1.0), (1.0, 1.0)])], &TimeSeriesStyle::default()).unwrap());
    assert!(time_series(&[], &style).is_err());
    assert!(time_series(&ts, &TimeSeriesStyle { reference: Some(f64::NAN), ..Default::default() }).is_err());
}

#[test]
fn partition_variants_and_errors() {
    let x = lin(-1.0, 1.0, 30);
    let y = vec![-1.0, -0.9, 0.0, 0.2, 1.0];
    let cats: Vec<Option<usize>> =
        (0..x.len() * y.len()).map(|k| if k % 7 == 0 { None } else { Some(k % 3) }).collect();
    let f = CategoryField2 {
        x: x.clone(),
        y: y.clone(),
        categories: cats,
        title: "policy".into(),
        x_label: "x (m)".into(),
        y_label: "v (m/s)".into(),
    };
    let s = partition_map(&f, &["trim 0", "trim 1", "trim 2", "trim 3"], &PartitionStyle::default()).unwrap();
    assert_svg(&s);
    assert!(s.contains("trim 3") && s.contains("none (unreachable)"));
    let s = partition_map(
        &f,
        &["trim 0", "trim 1", "trim 2", "trim 3"],
        &PartitionStyle { only_present: true, ..Default::default() },
    )
    .unwrap();
    assert!(!s.contains("trim 3"));
    let single = CategoryField2 { x: vec![0.0], y: vec![0.0], categories: vec![Some(0)], ..Default::default() };
    assert_svg(&partition_map(&single, &["only"], &PartitionStyle::default()).unwrap());
    // errors
    assert!(matches!(partition_map(&f, &["a", "b"], &PartitionStyle::default()), Err(PlotError::Invalid(_))));
    let short = CategoryField2 { categories: vec![Some(0)], ..f.clone() };
    assert!(matches!(partition_map(&short, &["a"], &PartitionStyle::default()), Err(PlotError::LengthMismatch { .. })));
}

#[test]
fn mode_slices_variants_and_errors() {
    let fields: Vec<Field2> =
        (0..4).map(|i| Field2 { title: format!("trim {i}"), ..field(21, 15, 4.0 + i as f64) }).collect();
    let s = mode_slices(&fields, &SlicesStyle { title: "per trim".into(), ..Default::default() }).unwrap();
    assert_svg(&s);
    assert!(s.contains("trim 3") && s.contains("unreachable"));
    assert_svg(&mode_slices(&fields[..1], &SlicesStyle::default()).unwrap());
    assert_svg(
        &mode_slices(&[field(1, 10, 5.0), non_uniform()], &SlicesStyle { columns: Some(1), ..Default::default() })
            .unwrap(),
    );
    assert!(matches!(mode_slices(&[], &SlicesStyle::default()), Err(PlotError::Empty(_))));
    let mut bad = fields.clone();
    bad[2].values.push(1.0);
    assert!(matches!(mode_slices(&bad, &SlicesStyle::default()), Err(PlotError::LengthMismatch { .. })));
    assert!(mode_slices(&fields, &SlicesStyle { columns: Some(0), ..Default::default() }).is_err());
}

#[test]
fn png_has_text() {
    let svg = heatmap(&field(11, 9, 6.0), &HeatmapStyle::default()).unwrap();
    let png = svg_to_png(&svg, 1.0).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    // a figure with only a title: the text must leave ink
    let one = vec![Series::new("s", vec![(0.0, 0.0)])];
    let svg = trajectories(&one, &TrajectoryStyle { title: "TITLE".into(), ..Default::default() }).unwrap();
    let png = svg_to_png(&svg, 1.0).unwrap();
    let pix = resvg::tiny_skia::Pixmap::decode_png(&png).unwrap();
    let w = pix.width() as usize;
    // the title band (top 40 px, away from the frame) has dark pixels only if text rendered
    let dark = pix.pixels()[..40 * w].iter().filter(|p| p.red() < 100).count();
    assert!(dark > 30, "title text did not render ({dark} dark pixels)");
    assert!(svg_to_png("not svg", 1.0).is_err());
    assert!(svg_to_png(&svg, 0.0).is_err());
}

mod props {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        #[test]
        fn figures_never_panic(nx in 1usize..6, ny in 1usize..6, seed in proptest::collection::vec(-3.0f64..3.0, 36), infs in proptest::collection::vec(any::<bool>(), 36)) {
            let x: Vec<f64> = (0..nx).map(|i| i as f64 * i as f64 + i as f64).collect();
            let y: Vec<f64> = (0..ny).map(|i| i as f64 * 0.5).collect();
            let values: Vec<f64> = (0..nx * ny).map(|k| if infs[k] { f64::INFINITY } else { seed[k] }).collect();
            let f = Field2::new(x, y, values);
            prop_assert!(heatmap(&f, &HeatmapStyle::default()).is_ok());
            prop_assert!(difference_map(&f, &f, &DifferenceStyle::default()).is_ok());
            let g = VectorField::negative_gradient(&f).unwrap();
            prop_assert!(contour_with_vectors(&f, &[], Some(&g), &ContourStyle::default()).is_ok());
            prop_assert!(contour_with_vectors(&f, &[0.0, 1.0], Some(&g), &ContourStyle::default()).is_ok());
        }
    }
}
