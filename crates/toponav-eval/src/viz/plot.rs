//! Line charts for training curves and benchmark curves, written as PNG.
//!
//! Rendering uses `plotters`' bitmap backend into an in-memory RGB buffer,
//! with text drawn by `ab_glyph` from a font embedded in the binary (a
//! subset of DejaVu Sans, see `assets/fonts/LICENSE-DejaVu.txt`), so no
//! system fonts are needed. The PNG is encoded with the `png` crate and
//! written atomically with [`crate::io::write_atomic`].
//!
//! Robustness: non-finite points (and, on a log-scale x axis, points with
//! x <= 0) are skipped and break the line into separate runs; an isolated
//! point is drawn as a dot; empty charts, single points and all-equal values
//! get a padded axis range instead of a panic.

use std::ops::Range;
use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};

use crate::error::EvalError;

/// The embedded font (DejaVu Sans, subset to Latin-1, Greek, punctuation and
/// a few math signs; Bitstream Vera licence, see the file next to it).
static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans-subset.ttf");

/// The font family every text element of a chart uses.
const FAMILY: &str = "sans-serif";

/// Smallest accepted image side, in pixels (room for margins and labels).
const MIN_SIDE: u32 = 160;
/// Largest accepted image side, in pixels.
const MAX_SIDE: u32 = 8192;

/// Values whose magnitude exceeds this are treated like non-finite ones, so
/// that axis spans stay finite.
const MAX_ABS: f64 = 1e300;

/// Fixed series palette (Tableau 10), cycled when there are more series.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// One line of a chart.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// `(x, y)` points, drawn in the given order. Non-finite points are
    /// skipped (the line breaks there).
    pub points: Vec<(f64, f64)>,
}

impl Series {
    /// A series named `name` with `points`.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            name: name.into(),
            points,
        }
    }
}

/// A chart: title, axis labels, series; optional log-scale x.
#[derive(Debug, Clone, PartialEq)]
pub struct LineChart {
    /// Caption above the plot.
    pub title: String,
    /// Text under the x axis.
    pub x_label: String,
    /// Text beside the y axis.
    pub y_label: String,
    /// The lines, coloured from a fixed palette in order.
    pub series: Vec<Series>,
    /// Base-10 logarithmic x axis (points with x <= 0 are skipped).
    pub log_x: bool,
    /// Image width in pixels (160..=8192).
    pub width: u32,
    /// Image height in pixels (160..=8192).
    pub height: u32,
}

impl Default for LineChart {
    fn default() -> Self {
        LineChart {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            series: Vec::new(),
            log_x: false,
            width: 800,
            height: 500,
        }
    }
}

impl LineChart {
    /// An empty 800x500 linear chart with the given texts.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        LineChart {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..LineChart::default()
        }
    }

    /// Renders the chart and writes it to `path` as an RGB PNG, atomically.
    ///
    /// Errors: [`EvalError::Render`] for a width or height outside
    /// 160..=8192; [`EvalError::Io`] if rendering, encoding or writing fails.
    pub fn to_png(&self, path: &Path) -> Result<(), EvalError> {
        for (what, v) in [("width", self.width), ("height", self.height)] {
            if !(MIN_SIDE..=MAX_SIDE).contains(&v) {
                return Err(EvalError::Render {
                    message: format!("chart {what} {v} is outside {MIN_SIDE}..={MAX_SIDE} pixels"),
                });
            }
        }
        let io_err = |msg: String| EvalError::Io {
            path: path.to_path_buf(),
            source: std::io::Error::other(msg),
        };
        let rgb = self.render_rgb().map_err(io_err)?;
        let png = encode_png(&rgb, self.width, self.height).map_err(io_err)?;
        crate::io::write_atomic(path, &png)
    }

    /// Renders into a `width * height * 3` RGB buffer.
    fn render_rgb(&self) -> Result<Vec<u8>, String> {
        if !font_registered() {
            return Err("the embedded chart font could not be loaded".into());
        }
        let (w, h) = (self.width, self.height);
        let mut buf = vec![255u8; w as usize * h as usize * 3];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            root.fill(&WHITE).map_err(|e| e.to_string())?;

            let runs: Vec<Vec<Vec<(f64, f64)>>> = self
                .series
                .iter()
                .map(|s| split_runs(&s.points, self.log_x))
                .collect();
            let all = runs.iter().flatten().flatten();
            let y_range = padded_linear(all.clone().map(|p| p.1));
            if self.log_x {
                let x_range = padded_log(all.map(|p| p.0));
                let corner = legend_corner(&runs, &x_range, &y_range, true);
                let fmt = |v: &f64| fmt_log_tick(*v);
                self.draw(&root, x_range.log_scale(), y_range, &fmt, corner, &runs)
            } else {
                let x_range = padded_linear(all.map(|p| p.0));
                let corner = legend_corner(&runs, &x_range, &y_range, false);
                let fmt = linear_formatter(&x_range);
                self.draw(&root, x_range, y_range, &fmt, corner, &runs)
            }
            .map_err(|e| format!("rendering chart {:?}: {e}", self.title))?;
            root.present().map_err(|e| e.to_string())?;
        }
        Ok(buf)
    }

    /// Draws caption, mesh, series and legend for either kind of x axis.
    fn draw<X>(
        &self,
        root: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
        x_spec: X,
        y_range: Range<f64>,
        x_fmt: &dyn Fn(&f64) -> String,
        corner: SeriesLabelPosition,
        runs: &[Vec<Vec<(f64, f64)>>],
    ) -> Result<(), DrawingAreaErrorKind<<BitMapBackend<'_> as DrawingBackend>::ErrorType>>
    where
        X: AsRangedCoord<Value = f64>,
        X::CoordDescType: ValueFormatter<f64>,
    {
        let scale = (f64::from(self.width.min(self.height)) / 500.0).clamp(0.8, 4.0);
        let px = |v: f64| (v * scale).round().max(1.0) as u32;
        let title_font = (FAMILY, 22.0 * scale).into_font();
        let desc_font = (FAMILY, 15.0 * scale).into_font();
        let tick_font = (FAMILY, 12.0 * scale).into_font();

        let mut builder = ChartBuilder::on(root);
        builder
            .margin(px(12.0))
            .x_label_area_size(px(48.0))
            .y_label_area_size(px(76.0));
        if !self.title.is_empty() {
            builder.caption(&self.title, title_font);
        }
        let y_fmt = linear_formatter(&y_range);
        let mut chart = builder.build_cartesian_2d(x_spec, y_range)?;

        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .x_labels(8)
            .y_labels(8)
            .x_label_formatter(x_fmt)
            .y_label_formatter(&y_fmt)
            .label_style(tick_font.clone())
            .axis_desc_style(desc_font)
            .bold_line_style(BLACK.mix(0.12))
            .light_line_style(BLACK.mix(0.04))
            .draw()?;

        let line_w = px(2.0);
        let dot_r = px(3.0);
        for (i, (series, series_runs)) in self.series.iter().zip(runs).enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            let style = color.stroke_width(line_w);
            // One labelled (possibly empty) line carries the legend entry.
            let first = series_runs.first().map(Vec::as_slice).unwrap_or(&[]);
            let anno = chart.draw_series(LineSeries::new(first.iter().copied(), style))?;
            if !series.name.is_empty() {
                anno.label(series.name.as_str()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(line_w))
                });
            }
            for run in series_runs.iter().skip(1) {
                chart.draw_series(LineSeries::new(run.iter().copied(), style))?;
            }
            let dots = series_runs
                .iter()
                .filter(|r| r.len() == 1)
                .map(|r| Circle::new(r[0], dot_r, color.filled()));
            chart.draw_series(dots)?;
        }

        if self.series.iter().any(|s| !s.name.is_empty()) {
            chart
                .configure_series_labels()
                .position(corner)
                .margin(px(10.0))
                .label_font(tick_font)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK.mix(0.4))
                .draw()?;
        }
        Ok(())
    }
}

/// Registers the embedded font with plotters once (thread-safe); whether it
/// loaded.
fn font_registered() -> bool {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    *REGISTERED.get_or_init(|| register_font(FAMILY, FontStyle::Normal, FONT_BYTES).is_ok())
}

/// Encodes an RGB8 buffer as PNG.
fn encode_png(rgb: &[u8], width: u32, height: u32) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, width, height);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Default);
    let mut writer = enc.write_header().map_err(|e| e.to_string())?;
    writer.write_image_data(rgb).map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())?;
    Ok(out)
}

/// Whether a point can be drawn.
fn usable(p: (f64, f64), log_x: bool) -> bool {
    let ok = |v: f64| v.is_finite() && v.abs() <= MAX_ABS;
    ok(p.0) && ok(p.1) && (!log_x || p.0 >= 1.0 / MAX_ABS)
}

/// Splits points into runs of usable points, breaking at unusable ones.
fn split_runs(points: &[(f64, f64)], log_x: bool) -> Vec<Vec<(f64, f64)>> {
    let mut runs = Vec::new();
    let mut cur = Vec::new();
    for &p in points {
        if usable(p, log_x) {
            cur.push(p);
        } else if !cur.is_empty() {
            runs.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        runs.push(cur);
    }
    runs
}

/// A linear axis range covering `values` with a 5% margin; `0..1` when
/// empty, padded around the value when (nearly) all equal.
fn padded_linear(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if lo > hi {
        return 0.0..1.0;
    }
    let span = hi - lo;
    let mag = lo.abs().max(hi.abs());
    if span <= (mag * 1e-12).max(1e-200) {
        let mid = lo + span / 2.0;
        let pad = (mid.abs() * 0.1).max(1e-6);
        return (mid - pad)..(mid + pad);
    }
    (lo - span * 0.05)..(hi + span * 0.05)
}

/// A log axis range covering positive `values`, widened to whole decades
/// (at least one) so that the axis always has labelled ticks.
fn padded_log(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if lo > hi {
        return 1.0..10.0;
    }
    let lo_e = lo.log10().floor();
    let mut hi_e = hi.log10().ceil();
    if hi_e <= lo_e {
        hi_e = lo_e + 1.0;
    }
    10f64.powf(lo_e)..10f64.powf(hi_e)
}

/// Position of `v` along an axis, 0 at the start and 1 at the end.
fn normalise(v: f64, r: &Range<f64>, log: bool) -> f64 {
    if log {
        (v.log10() - r.start.log10()) / (r.end.log10() - r.start.log10())
    } else {
        (v - r.start) / (r.end - r.start)
    }
}

/// The legend corner that the lines cross least (upper right preferred).
fn legend_corner(
    runs: &[Vec<Vec<(f64, f64)>>],
    x: &Range<f64>,
    y: &Range<f64>,
    log_x: bool,
) -> SeriesLabelPosition {
    // Corner boxes in normalised coordinates (x from left, y from bottom).
    let corners = [
        (SeriesLabelPosition::UpperRight, 0.6..=1.0, 0.65..=1.0),
        (SeriesLabelPosition::UpperLeft, 0.0..=0.4, 0.65..=1.0),
        (SeriesLabelPosition::LowerRight, 0.6..=1.0, 0.0..=0.35),
        (SeriesLabelPosition::LowerLeft, 0.0..=0.4, 0.0..=0.35),
    ];
    let mut hits = [0usize; 4];
    let mut count = |p: (f64, f64)| {
        let (u, v) = (normalise(p.0, x, log_x), normalise(p.1, y, false));
        for (h, (_, cx, cy)) in hits.iter_mut().zip(&corners) {
            if cx.contains(&u) && cy.contains(&v) {
                *h += 1;
            }
        }
    };
    // Sample along segments too, so that long straight lines count; bound
    // the work for very long series.
    let total: usize = runs.iter().flatten().map(Vec::len).sum();
    let steps = if total > 5_000 { 1 } else { 8 };
    for run in runs.iter().flatten() {
        if let Some(&p) = run.first() {
            count(p);
        }
        for pair in run.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            for k in 1..=steps {
                let t = k as f64 / steps as f64;
                let xm = if log_x {
                    10f64.powf(a.0.log10() + (b.0.log10() - a.0.log10()) * t)
                } else {
                    a.0 + (b.0 - a.0) * t
                };
                count((xm, a.1 + (b.1 - a.1) * t));
            }
        }
    }
    let best = (0..4).min_by_key(|&i| (hits[i], i)).unwrap_or(0);
    corners[best].0.clone()
}

/// Tick formatter for a linear axis: enough decimals for the tick step,
/// scientific notation for very large or very small magnitudes.
fn linear_formatter(r: &Range<f64>) -> impl Fn(&f64) -> String {
    let span = (r.end - r.start).abs();
    let step = span / 8.0;
    let step_e = if step > 0.0 {
        step.log10().floor()
    } else {
        0.0
    };
    let mag = r.start.abs().max(r.end.abs());
    let mag_e = if mag > 0.0 { mag.log10().floor() } else { 0.0 };
    let sci = mag >= 1e6 || (mag > 0.0 && mag < 1e-3);
    let sci_digits = (mag_e - step_e + 1.0).clamp(1.0, 10.0) as usize;
    let fixed_digits = (1.0 - step_e).clamp(0.0, 10.0) as usize;
    move |v: &f64| {
        let v = *v;
        if v.abs() <= span * 1e-9 {
            return "0".to_string();
        }
        if sci {
            trim_sci(&format!("{v:.sci_digits$e}"))
        } else {
            trim_fixed(&format!("{v:.fixed_digits$}"))
        }
    }
}

/// Tick formatter for a log axis: each value by its own magnitude.
fn fmt_log_tick(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".to_string()
    } else if !(1e-3..1e6).contains(&a) {
        trim_sci(&format!("{v:.2e}"))
    } else {
        let digits = (3.0 - a.log10().floor()).clamp(0.0, 6.0) as usize;
        trim_fixed(&format!("{v:.digits$}"))
    }
}

/// "1.2500" -> "1.25", "3.000" -> "3", "-0.00" -> "0".
fn trim_fixed(s: &str) -> String {
    let t = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    };
    if t == "-0" {
        "0".to_string()
    } else {
        t.to_string()
    }
}

/// "1.50e3" -> "1.5e3", "2.00e-4" -> "2e-4".
fn trim_sci(s: &str) -> String {
    match s.split_once('e') {
        Some((m, e)) => format!("{}e{e}", trim_fixed(m)),
        None => s.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// A fresh directory under the system temp dir.
    fn temp_dir(tag: &str) -> std::path::PathBuf {
        static N: AtomicUsize = AtomicUsize::new(0);
        let d = std::env::temp_dir().join(format!(
            "toponav-plot-{tag}-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// Decodes a PNG file into (width, height, RGB bytes).
    fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
        let dec = png::Decoder::new(std::fs::File::open(path).unwrap());
        let mut reader = dec.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!(info.color_type, png::ColorType::Rgb);
        assert_eq!(info.bit_depth, png::BitDepth::Eight);
        buf.truncate(info.buffer_size());
        (info.width, info.height, buf)
    }

    fn has_colour(rgb: &[u8], c: RGBColor) -> bool {
        rgb.chunks_exact(3).any(|p| p == [c.0, c.1, c.2])
    }

    fn two_series_chart() -> LineChart {
        let loss: Vec<(f64, f64)> = (0..200)
            .map(|i| (i as f64, 2.0 * (-(i as f64) / 40.0).exp() + 0.1))
            .collect();
        let val: Vec<(f64, f64)> = (0..20)
            .map(|i| (i as f64 * 10.0, 2.2 * (-(i as f64) / 4.5).exp() + 0.2))
            .collect();
        LineChart {
            title: "Training loss".into(),
            x_label: "step".into(),
            y_label: "loss".into(),
            series: vec![Series::new("train", loss), Series::new("val", val)],
            width: 640,
            height: 400,
            ..LineChart::default()
        }
    }

    #[test]
    fn plot_two_series_png() {
        let dir = temp_dir("two");
        let path = dir.join("curves.png");
        two_series_chart().to_png(&path).unwrap();
        assert!(path.is_file());
        let (w, h, rgb) = decode(&path);
        assert_eq!((w, h), (640, 400));
        assert_eq!(rgb.len(), 640 * 400 * 3);
        let first = &rgb[..3];
        assert!(
            rgb.chunks_exact(3).any(|p| p != first),
            "image is a single flat colour"
        );
        // Both series' colours appear (line pixels at full intensity).
        assert!(has_colour(&rgb, PALETTE[0]));
        assert!(has_colour(&rgb, PALETTE[1]));
        // No temporary file left behind.
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("curves.png")]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn plot_text_is_drawn() {
        // The same chart with and without texts differs: the font works.
        let dir = temp_dir("text");
        let with = dir.join("with.png");
        let without = dir.join("without.png");
        let chart = two_series_chart();
        chart.to_png(&with).unwrap();
        LineChart {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            series: chart
                .series
                .iter()
                .map(|s| Series::new("", s.points.clone()))
                .collect(),
            ..chart.clone()
        }
        .to_png(&without)
        .unwrap();
        assert_ne!(decode(&with).2, decode(&without).2);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn plot_degenerate_inputs_do_not_panic() {
        let dir = temp_dir("degenerate");
        let nan = f64::NAN;
        let inf = f64::INFINITY;
        let cases: Vec<(&str, bool, Vec<Series>)> = vec![
            ("no-series", false, vec![]),
            ("empty-series", false, vec![Series::new("empty", vec![])]),
            (
                "all-nan",
                false,
                vec![Series::new("nan", vec![(nan, nan); 5])],
            ),
            (
                "mixed-nan",
                false,
                vec![Series::new(
                    "mixed",
                    vec![
                        (0.0, 1.0),
                        (1.0, nan),
                        (2.0, 3.0),
                        (inf, 1.0),
                        (4.0, -inf),
                        (5.0, 2.0),
                    ],
                )],
            ),
            ("single", false, vec![Series::new("one", vec![(3.0, 7.0)])]),
            (
                "flat",
                false,
                vec![Series::new(
                    "flat",
                    vec![(0.0, 0.5), (1.0, 0.5), (2.0, 0.5)],
                )],
            ),
            (
                "zero",
                false,
                vec![Series::new("zero", vec![(0.0, 0.0), (0.0, 0.0)])],
            ),
            (
                "huge",
                false,
                vec![Series::new(
                    "huge",
                    vec![(-1e300, 1e300), (1e300, -1e300), (0.0, 1e308 * 10.0)],
                )],
            ),
            (
                "tiny",
                false,
                vec![Series::new("tiny", vec![(1e-9, 1e-12), (2e-9, 1.5e-12)])],
            ),
            (
                "log",
                true,
                vec![Series::new(
                    "log",
                    vec![(-1.0, 1.0), (0.0, 2.0), (1.0, 0.3), (10.0, 0.4), (1e4, 0.9)],
                )],
            ),
            (
                "log-narrow",
                true,
                vec![Series::new("n", vec![(2.0, 1.0), (3.0, 2.0)])],
            ),
            (
                "log-empty",
                true,
                vec![Series::new("e", vec![(0.0, 1.0), (-5.0, nan)])],
            ),
            (
                "many",
                false,
                (0..13)
                    .map(|k| {
                        Series::new(
                            format!("s{k}"),
                            (0..10).map(|i| (i as f64, (i * k) as f64)).collect(),
                        )
                    })
                    .collect(),
            ),
        ];
        for (name, log_x, series) in cases {
            let path = dir.join(format!("{name}.png"));
            LineChart {
                title: format!("case {name} ±σ"),
                x_label: "x".into(),
                y_label: "y".into(),
                series,
                log_x,
                width: 320,
                height: 240,
            }
            .to_png(&path)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
            let (w, h, _) = decode(&path);
            assert_eq!((w, h), (320, 240), "{name}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn plot_rejects_bad_sizes() {
        let dir = temp_dir("size");
        for (w, h) in [(0, 100), (100, 0), (10, 10), (9000, 200)] {
            let chart = LineChart {
                width: w,
                height: h,
                ..LineChart::default()
            };
            let err = chart.to_png(&dir.join("x.png")).unwrap_err();
            assert!(matches!(err, EvalError::Render { .. }), "{w}x{h}: {err}");
        }
        assert!(!dir.join("x.png").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn plot_concurrent_rendering() {
        let dir = temp_dir("threads");
        std::thread::scope(|s| {
            for t in 0..4 {
                let dir = &dir;
                s.spawn(move || {
                    let path = dir.join(format!("t{t}.png"));
                    two_series_chart().to_png(&path).unwrap();
                    assert_eq!(decode(&path).0, 640);
                });
            }
        });
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn plot_tick_formatting() {
        let f = linear_formatter(&(0.0..1.0));
        assert_eq!(f(&0.30000000000000004), "0.3");
        assert_eq!(f(&0.0), "0");
        let f = linear_formatter(&(0.0..2e7));
        assert_eq!(f(&1.5e7), "1.5e7");
        let f = linear_formatter(&(10000.1..10000.2));
        assert_eq!(f(&10000.15), "10000.15");
        assert_eq!(fmt_log_tick(2.0000000000000004), "2");
        assert_eq!(fmt_log_tick(1e-5), "1e-5");
        assert_eq!(fmt_log_tick(1e6), "1e6");
        assert_eq!(fmt_log_tick(0.02), "0.02");
    }

    #[test]
    fn plot_ranges() {
        assert_eq!(padded_linear(std::iter::empty()), 0.0..1.0);
        let r = padded_linear([2.0, 2.0].into_iter());
        assert!(r.start < 2.0 && r.end > 2.0);
        assert_eq!(padded_log([2.0, 3.0].into_iter()), 1.0..10.0);
        assert_eq!(padded_log([10.0].into_iter()), 10.0..100.0);
        assert_eq!(
            split_runs(&[(0.0, 1.0), (f64::NAN, 1.0), (2.0, 2.0)], false).len(),
            2
        );
        assert!(split_runs(&[(0.0, 1.0)], true).is_empty());
    }
}
