use super::data::{MAX_DRAWN_POINTS, decimate, padded};
use super::ticks::Ticks;
use super::*;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

/// A fresh directory under the system temporary directory, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let unique = format!(
            "vdc-plot-{name}-{}-{}",
            std::process::id(),
            COUNTER.fetch_add(1, Ordering::Relaxed)
        );
        let dir = std::env::temp_dir().join(unique);
        let _ = std::fs::remove_dir_all(&dir);
        Self(dir)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn read_outputs(dir: &Path, stem: &str) -> (Vec<u8>, String) {
    let png = std::fs::read(dir.join(format!("{stem}.png"))).expect("PNG written");
    let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).expect("SVG written");
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"), "PNG signature");
    assert!(!svg.is_empty());
    (png, svg)
}

fn sine(n: usize, dt: f64, phase: f64) -> (Vec<f64>, Vec<f64>) {
    let t: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
    let y = t.iter().map(|&t| (2.0 * t + phase).sin()).collect();
    (t, y)
}

#[test]
fn writes_png_and_svg_with_legend() {
    let tmp = TempDir::new("basic");
    let (t, desired) = sine(20_000, 0.001, 0.0);
    let (_, actual) = sine(20_000, 0.001, 0.1);
    let charts: Vec<Chart<'_>> = (1..=3)
        .map(|_| {
            Chart::new(
                "Joint tracking",
                "t [s]",
                "q [rad]",
                vec![
                    Series::dashed("q desired", &t, &desired),
                    Series::solid("q actual", &t, &actual),
                ],
            )
        })
        .collect();
    write_figure(&tmp.0, "tracking", &charts).expect("figure written");
    let (png, svg) = read_outputs(&tmp.0, "tracking");
    assert!(png.len() > 1000);
    assert!(svg.contains("q desired"));
    assert!(svg.contains("q actual"));
    assert!(svg.contains("Joint tracking"));
    assert!(svg.contains("t [s]"));
}

#[test]
fn equal_aspect_path() {
    let tmp = TempDir::new("path");
    let s: Vec<f64> = (0..=500)
        .map(|i| i as f64 / 500.0 * std::f64::consts::TAU)
        .collect();
    let x: Vec<f64> = s.iter().map(|s| 0.4 + 0.1 * s.cos()).collect();
    let y: Vec<f64> = s.iter().map(|s| 0.2 * s.sin()).collect();
    let chart = Chart::new(
        "End effector",
        "x [m]",
        "y [m]",
        vec![Series::solid("path", &x, &y)],
    )
    .with_equal_aspect();
    write_figure(&tmp.0, "path", &[chart]).expect("figure written");
    let (_, svg) = read_outputs(&tmp.0, "path");
    assert!(svg.contains("path"));
}

#[test]
fn degenerate_inputs_do_not_panic() {
    let tmp = TempDir::new("degenerate");
    let empty: [f64; 0] = [];
    let one_x = [1.0];
    let one_y = [2.0];
    let t = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
    let constant = [3.0; 6];
    let zeros = [0.0; 6];
    let gappy = [f64::NAN, 1.0, f64::INFINITY, 2.0, 3.0, f64::NEG_INFINITY];
    let all_nan = [f64::NAN; 6];
    let huge = [1e308, -1e308, f64::MAX, 1.0, 2.0, 3.0];
    let limits = [1e300, -1e300, 0.0, 1e300, -1e300, 1.0];
    let tiny = [1e-320, 0.0, -1e-320, 1e-310, 0.0, 0.0];
    let near_constant = [1.0, 1.0 + 1e-15, 1.0, 1.0 - 1e-15, 1.0, 1.0];
    let charts = vec![
        Chart::new(
            "empty",
            "x",
            "y",
            vec![Series::solid("none", &empty, &empty)],
        ),
        Chart::new("no series", "x", "y", vec![]),
        Chart::default(),
        Chart::new(
            "single point",
            "x",
            "y",
            vec![Series::dashed("one", &one_x, &one_y)],
        ),
        Chart::new(
            "constant",
            "x",
            "y",
            vec![Series::solid("c", &t, &constant)],
        ),
        Chart::new("zeros", "x", "y", vec![Series::dashed("z", &t, &zeros)]),
        Chart::new("gaps", "x", "y", vec![Series::solid("g", &t, &gappy)]),
        Chart::new("all NaN", "x", "y", vec![Series::solid("n", &t, &all_nan)]),
        Chart::new("huge", "x", "y", vec![Series::solid("h", &t, &huge)]),
        Chart::new("limits", "x", "y", vec![Series::solid("l", &t, &limits)]),
        Chart::new(
            "limits path",
            "x",
            "y",
            vec![Series::solid("l", &limits, &t)],
        )
        .with_equal_aspect(),
        Chart::new("tiny", "x", "y", vec![Series::solid("t", &t, &tiny)]),
        Chart::new(
            "near constant",
            "x",
            "y",
            vec![Series::solid("n", &t, &near_constant)],
        ),
        Chart::new(
            "constant path",
            "x",
            "y",
            vec![Series::solid("p", &constant, &constant)],
        )
        .with_equal_aspect(),
        Chart::new(
            "empty path",
            "x",
            "y",
            vec![Series::solid("p", &empty, &empty)],
        )
        .with_equal_aspect(),
    ];
    write_figure(&tmp.0, "degenerate", &charts).expect("figure written");
    let (_, svg) = read_outputs(&tmp.0, "degenerate");
    assert!(svg.contains("no data"));

    let tiny_size = FigureOptions {
        width: 1,
        panel_height: 1,
    };
    write_figure_with(&tmp.0, "small", &charts[..3], &tiny_size).expect("figure written");
    read_outputs(&tmp.0, "small");
}

#[test]
fn many_series_and_long_labels() {
    let tmp = TempDir::new("many");
    let (t, y) = sine(100, 0.01, 0.0);
    let labels: Vec<String> = (0..30)
        .map(|i| format!("series {i} with a rather long label <&> that needs shortening"))
        .collect();
    let series = labels.iter().map(|l| Series::solid(l, &t, &y)).collect();
    let chart = Chart::new("many", "t [s]", "y", series);
    write_figure(&tmp.0, "many", &[chart]).expect("figure written");
    let (_, svg) = read_outputs(&tmp.0, "many");
    assert!(svg.contains("more"));
    assert!(svg.contains("&lt;&amp;&gt;"));
}

#[test]
fn invalid_requests_are_errors() {
    let tmp = TempDir::new("errors");
    let x = [0.0, 1.0];
    let y = [0.0];
    let chart = Chart::new("bad", "x", "y", vec![Series::solid("short", &x, &y)]);
    let err = write_figure(&tmp.0, "bad", &[chart]).unwrap_err();
    assert!(matches!(err, PlotError::LengthMismatch { .. }));
    assert!(err.to_string().contains("bad.png"));

    let err = write_figure(&tmp.0, "none", &[]).unwrap_err();
    assert!(matches!(err, PlotError::NoCharts { .. }));
    assert!(err.to_string().contains("none.png"));

    let err = write_figure_with(
        &tmp.0,
        "wide",
        &[Chart::default()],
        &FigureOptions {
            width: 100_000,
            panel_height: 300,
        },
    )
    .unwrap_err();
    assert!(matches!(err, PlotError::TooLarge { .. }));
    let many = vec![Chart::default(); 1000];
    let err = write_figure(&tmp.0, "tall", &many).unwrap_err();
    assert!(matches!(err, PlotError::TooLarge { .. }));
    assert!(err.to_string().contains("tall.png"));

    for stem in ["", ".", "..", "a/b", "a\\b"] {
        let err = write_figure(&tmp.0, stem, &[Chart::default()]).unwrap_err();
        assert!(matches!(err, PlotError::InvalidStem { .. }), "{stem:?}");
    }

    // A directory that cannot be created: a path below a regular file.
    std::fs::create_dir_all(&tmp.0).unwrap();
    let file = tmp.0.join("file");
    std::fs::write(&file, b"x").unwrap();
    let err = write_figure(&file.join("sub"), "f", &[Chart::default()]).unwrap_err();
    assert!(matches!(err, PlotError::CreateDir { .. }));
    assert!(err.to_string().contains("sub"));

    // Output paths that are taken by directories.
    std::fs::create_dir_all(tmp.0.join("taken.png")).unwrap();
    let err = write_figure(&tmp.0, "taken", &[Chart::default()]).unwrap_err();
    assert!(matches!(err, PlotError::Draw { .. }), "{err}");
    assert!(err.to_string().contains("taken.png"), "{err}");
    assert!(!err.to_string().contains('\n'), "{err}");
    std::fs::create_dir_all(tmp.0.join("svg_taken.svg")).unwrap();
    let err = write_figure(&tmp.0, "svg_taken", &[Chart::default()]).unwrap_err();
    assert!(matches!(err, PlotError::Write { .. }), "{err}");
    assert!(err.to_string().contains("svg_taken.svg"), "{err}");
}

#[test]
fn min_max_decimation_keeps_peaks() {
    let n = 20_000;
    let mut points: Vec<(f64, f64)> = (0..n).map(|i| (i as f64, 0.0)).collect();
    points[7_777].1 = 5.0;
    points[12_345].1 = -3.0;
    let out = decimate(&points, 1.0, (1.0, 1.0));
    assert!(out.len() <= MAX_DRAWN_POINTS);
    assert!(out.contains(&(7_777.0, 5.0)));
    assert!(out.contains(&(12_345.0, -3.0)));
    assert_eq!(out.first(), points.first());
    assert_eq!(out.last(), points.last());
    assert!(out.windows(2).all(|w| w[0].0 < w[1].0));
}

#[test]
fn path_decimation_keeps_shape() {
    let n = 50_000;
    let points: Vec<(f64, f64)> = (0..n)
        .map(|i| {
            let s = i as f64 / n as f64 * std::f64::consts::TAU;
            (s.cos(), s.sin())
        })
        .collect();
    let out = decimate(&points, 1.0, (300.0, 300.0));
    assert!(out.len() <= MAX_DRAWN_POINTS);
    assert!(out.len() > 1000);
    assert_eq!(out.first(), points.first());
    assert_eq!(out.last(), points.last());
}

#[test]
fn tick_labels() {
    let t = Ticks::new(0.0, 19.999, 10);
    assert_eq!(
        t.values,
        [0.0, 2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 14.0, 16.0, 18.0]
    );
    assert_eq!(t.label(4.0), "4");
    let t = Ticks::new(2.85, 3.15, 4);
    let labels: Vec<String> = t.values.iter().map(|&v| t.label(v)).collect();
    assert_eq!(labels, ["2.9", "3.0", "3.1"]);
    let t = Ticks::new(-1.1, 1.1, 6);
    assert_eq!(t.label(0.5), "0.5");
    assert_eq!(t.label(-1e-17), "0.0");
    let t = Ticks::new(-2e-6, 2e-6, 6);
    assert_eq!(t.label(1e-6), "1e-6");
    let t = Ticks::new(-2e-6, 2e-6, 10);
    assert_eq!(t.label(1.5e-6), "1.5e-6");
    assert_eq!(t.label(-5e-7), "-5e-7");
    let t = Ticks::new(1e6, 3e6, 5);
    assert_eq!(t.label(2e6), "2.0e6");
    assert_eq!(t.label(2.5e6), "2.5e6");
    assert_eq!(padded(2.0, 2.0, 0.1), (1.9, 2.1));
    assert_eq!(padded(0.0, 0.0, 0.1), (-1.0, 1.0));
}
