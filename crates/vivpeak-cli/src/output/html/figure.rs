//! Figures in the paper's style, drawn with plotters: one data model, two outputs (SVG for
//! the HTML report, PNG for slides). The PNG text uses the DejaVu Sans font bundled in the
//! binary, so it renders on a bare machine without system fonts.
//!
//! The rules every figure keeps: one colour per model in every report ([`ENVELOPE`],
//! [`DF`], [`VAN_DER_POL`], [`DATA`]); the envelope beyond its data dashed, the data's range
//! shaded; tick labels with the decimals their step needs (no "10.0", no "-0.0");
//! subscripts as Unicode (ξ₀, H₁*); and a legend placed where no plotted point is, or
//! outside the plot on the right when there is no such place.

use image::ImageEncoder;
use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::ops::Range;
use std::sync::Once;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A solid line.
    Line,
    /// A thin solid line for dense records (plotters' bitmap backend mis-draws wide strokes
    /// on vertical segments, which a record of many cycles is full of).
    Thin,
    /// A dashed line.
    Dashed,
    /// A dotted line (limits, such as an allowable amplitude).
    Dotted,
    /// Markers only (data).
    Markers,
    /// Hollow markers only (data that bound, not points: the lower bounds of H1*max).
    HollowMarkers,
    /// A thin line through square markers.
    LineMarkers,
    /// A translucent band between `points` (lower) and `upper` (a confidence band).
    Band,
}

/// A colour: one of the palette's, by index, or an RGB triple.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Colour {
    /// The palette's colour `i` (cyclic).
    Palette(usize),
    /// Red, green, blue.
    Rgb(u8, u8, u8),
}

/// The envelope model's colour, in every figure of every report.
pub const ENVELOPE: Colour = Colour::Rgb(214, 39, 40);
/// The describing-function model's colour.
pub const DF: Colour = Colour::Rgb(31, 119, 180);
/// Van der Pol's colour.
pub const VAN_DER_POL: Colour = Colour::Rgb(255, 127, 14);
/// Measured or tabulated data points.
pub const DATA: Colour = Colour::Rgb(0, 0, 0);

/// The colour of the `k`-th mode in the bridge figures (none of the models' colours).
pub fn mode_colour(k: usize) -> Colour {
    const MODES: [Colour; 7] = [
        Colour::Rgb(44, 160, 44),
        Colour::Rgb(148, 103, 189),
        Colour::Rgb(140, 86, 75),
        Colour::Rgb(227, 119, 194),
        Colour::Rgb(23, 190, 207),
        Colour::Rgb(188, 189, 34),
        Colour::Rgb(127, 127, 127),
    ];
    MODES[k % MODES.len()]
}

/// A colour of the viridis map at `t` in [0, 1] (dark blue to yellow), for a quantity such
/// as the reduced speed of a family's curves.
pub fn sequential(t: f64) -> Colour {
    const ANCHORS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (ANCHORS.len() - 1) as f64;
    let i = (x.floor() as usize).min(ANCHORS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (ANCHORS[i], ANCHORS[i + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * f).round() as u8;
    Colour::Rgb(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

impl Colour {
    fn rgb(self) -> RGBColor {
        const C: [RGBColor; 10] = [
            RGBColor(31, 119, 180),
            RGBColor(214, 39, 40),
            RGBColor(44, 160, 44),
            RGBColor(255, 127, 14),
            RGBColor(148, 103, 189),
            RGBColor(140, 86, 75),
            RGBColor(227, 119, 194),
            RGBColor(127, 127, 127),
            RGBColor(188, 189, 34),
            RGBColor(23, 190, 207),
        ];
        match self {
            Colour::Palette(i) => C[i % C.len()],
            Colour::Rgb(r, g, b) => RGBColor(r, g, b),
        }
    }
}

/// Most points a series of a figure draws.
pub const MAX_SERIES_POINTS: usize = 4_000;

/// One named data series.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// (x, y) points; non-finite points are skipped.
    pub points: Vec<(f64, f64)>,
    /// Upper edge of a band (`Style::Band` only), same x as `points`.
    pub upper: Vec<(f64, f64)>,
    /// How to draw it.
    pub style: Style,
    /// Its colour (default: the palette's, by the series' position), so that the series of
    /// one mode share a colour and differ in style.
    pub colour: Option<Colour>,
    /// Whether it has an entry in the legend.
    pub legend: bool,
}

impl Series {
    /// A series drawn in `style`; of more than [`MAX_SERIES_POINTS`] points every k-th is
    /// drawn, and the legend says so (10^6 measured peaks made a 90 MB SVG).
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>, style: Style) -> Self {
        let mut name = name.into();
        let mut points: Vec<(f64, f64)> = points
            .into_iter()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect();
        if points.len() > MAX_SERIES_POINTS {
            let (n, k) = (points.len(), points.len().div_ceil(MAX_SERIES_POINTS));
            points = points.into_iter().step_by(k).collect();
            name = format!("{name} (every {k}th of {n})");
        }
        Self {
            name,
            points,
            upper: Vec::new(),
            style,
            colour: None,
            legend: true,
        }
    }

    /// The same series in palette colour `i`.
    pub fn in_colour(mut self, i: usize) -> Self {
        self.colour = Some(Colour::Palette(i));
        self
    }

    /// The same series in colour `c`.
    pub fn coloured(mut self, c: Colour) -> Self {
        self.colour = Some(c);
        self
    }

    /// The same series without a legend entry (one of many told apart otherwise, or
    /// explained by an entry of [`Figure::legend`]).
    pub fn unlisted(mut self) -> Self {
        self.legend = false;
        self
    }

    /// A line series made of several pieces: a non-finite point separates two pieces.
    pub fn with_breaks(name: impl Into<String>, points: Vec<(f64, f64)>, style: Style) -> Self {
        Self {
            name: name.into(),
            points,
            upper: Vec::new(),
            style,
            colour: None,
            legend: true,
        }
    }

    /// The finite pieces of the series.
    pub fn pieces(&self) -> Vec<Vec<(f64, f64)>> {
        self.points
            .split(|(x, y)| !(x.is_finite() && y.is_finite()))
            .filter(|p| !p.is_empty())
            .map(<[(f64, f64)]>::to_vec)
            .collect()
    }
}

/// The points of a line, NaN points between its pieces.
pub type Line = Vec<(f64, f64)>;

/// `points` split where `inside` changes: (the pieces inside, the pieces outside), each as
/// a series with breaks (NaN points between pieces); neighbouring pieces share the point
/// where they meet, so that the line is unbroken.
pub fn split_inside(points: &[(f64, f64)], inside: impl Fn(&(f64, f64)) -> bool) -> (Line, Line) {
    let (mut a, mut b) = (Vec::new(), Vec::new());
    let gap = (f64::NAN, f64::NAN);
    let mut prev: Option<(f64, f64, bool)> = None;
    for &p in points.iter().filter(|p| p.0.is_finite() && p.1.is_finite()) {
        let here = inside(&p);
        match prev {
            Some((x, y, was)) if was != here => {
                // Close the old piece at this point and start the new one at the old point.
                let (from, to) = if was {
                    (&mut a, &mut b)
                } else {
                    (&mut b, &mut a)
                };
                from.push(p);
                from.push(gap);
                to.push((x, y));
            }
            _ => {}
        }
        if here {
            a.push(p);
        } else {
            b.push(p);
        }
        prev = Some((p.0, p.1, here));
    }
    (a, b)
}

/// How a legend entry is drawn.
#[derive(Debug, Clone)]
pub enum Swatch {
    /// A line, markers or band in a colour and style.
    Series(Colour, Style),
    /// A patch of shading (a range of the data).
    Shade,
    /// A strip of colours (a colour bar, from the smallest to the largest value).
    Bar(Vec<Colour>),
}

/// A legend entry.
#[derive(Debug, Clone)]
pub struct Entry {
    /// Its text.
    pub text: String,
    /// What it shows.
    pub swatch: Swatch,
}

/// A shaded range of the plot: a band in x (vertical strip) or in y (horizontal strip).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shade {
    /// x from .0 to .1.
    X(f64, f64),
    /// y from .0 to .1.
    Y(f64, f64),
}

/// A figure: a title, two labelled axes (quantity and unit) and its series.
#[derive(Debug, Clone, Default)]
pub struct Figure {
    /// File stem and HTML anchor, e.g. "h1-envelope".
    pub id: String,
    /// Title above the plot.
    pub title: String,
    /// Caption under it in the report (what the paper's figure number is, what to look at).
    pub caption: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// Logarithmic x axis.
    pub x_log: bool,
    /// The series.
    pub series: Vec<Series>,
    /// The y axis starts at 0 (or below, if the data do).
    pub y_from_zero: bool,
    /// Shaded ranges (the data's), drawn under the series.
    pub shades: Vec<Shade>,
    /// The legend entry of the shades (none: no entry).
    pub shade_label: Option<String>,
    /// Legend entries after those of the series (a key to styles or colours).
    pub legend: Vec<Entry>,
}

const WIDTH: u32 = 860;
const HEIGHT: u32 = 520;
const FONT: &[u8] = include_bytes!("../../../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// The legend's text size, its row height and the width of a swatch with its gap.
const LEGEND_FONT: u32 = 13;
const LEGEND_ROW: i32 = 18;
const SWATCH: i32 = 36;
/// The legend box's border colour (only the legend's box has it: the tests find it so).
pub const LEGEND_BORDER: RGBColor = RGBColor(180, 180, 180);

/// Figure text with Unicode subscripts for the names the paper sets as subscripts (ξ₀,
/// ξₐₑᵣₒ, H₁*, f₀, ω₀, m_eq), so that no literal underscore is printed.
pub fn subscripts(s: &str) -> String {
    s.replace("ξ_aero", "ξₐₑᵣₒ")
        .replace("ξ_tot", "ξₜₒₜ")
        .replace("H1*", "H₁*")
        .replace("ξ0", "ξ₀")
        .replace("f0", "f₀")
        .replace("ω0", "ω₀")
        .replace("m_eq", "mₑq")
        .replace("P_i", "Pᵢ")
        .replace("c_i", "cᵢ")
}

/// The decimals a tick step needs (0 for 10 or 2, 1 for 0.5, 2 for 0.25 or 0.02).
pub fn decimals(step: f64) -> usize {
    if !(step.is_finite() && step > 0.0) {
        return 0;
    }
    (0..12)
        .find(|&d| {
            let s = step * 10f64.powi(d as i32);
            (s - s.round()).abs() < 1e-6 * s.max(1.0)
        })
        .unwrap_or(12)
}

/// A tick label: `v` with `d` decimals, and no "-0".
pub fn tick(v: f64, d: usize) -> String {
    let s = format!("{v:.d$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

/// The key points plotters labels on a linear axis over `r` (its default of 11 labels).
fn label_step(r: &Range<f64>) -> f64 {
    let kp = RangedCoordf64::from(r.clone()).key_points(11usize);
    match kp.as_slice() {
        [a, b, ..] => b - a,
        _ => r.end - r.start,
    }
}

/// Where a legend goes.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Placement {
    /// Inside the plot, its upper-left corner at this pixel.
    Inside(i32, i32),
    /// In a panel right of the plot.
    Right,
}

impl Figure {
    fn ranges(&self) -> (Range<f64>, Range<f64>) {
        let pts = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().chain(&s.upper))
            .filter(|(x, y)| x.is_finite() && y.is_finite());
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for &(x, y) in pts {
            if self.x_log && x <= 0.0 {
                continue;
            }
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        if !x0.is_finite() {
            (x0, x1, y0, y1) = (if self.x_log { 0.1 } else { 0.0 }, 1.0, 0.0, 1.0);
        }
        if self.y_from_zero {
            y0 = y0.min(0.0);
        }
        if x1 <= x0 {
            x1 = x0 + x0.abs().max(1.0) * 0.1;
        }
        if y1 <= y0 {
            y1 = y0 + y0.abs().max(1.0) * 0.1;
        }
        let pad = 0.05 * (y1 - y0);
        let xr = if self.x_log {
            x0 / 1.15..x1 * 1.15
        } else {
            x0 - 0.02 * (x1 - x0)..x1 + 0.02 * (x1 - x0)
        };
        let y_lo = if self.y_from_zero && y0 >= 0.0 {
            0.0
        } else {
            y0 - pad
        };
        (xr, y_lo..y1 + pad)
    }

    /// The figure as an SVG document.
    pub fn svg(&self) -> Result<String, String> {
        let mut out = String::new();
        {
            let root = SVGBackend::with_string(&mut out, (WIDTH, HEIGHT)).into_drawing_area();
            self.draw(&root)?;
            root.present().map_err(|e| e.to_string())?;
        }
        Ok(out)
    }

    /// The figure as PNG bytes (drawn in memory: the file is then written whole, with the
    /// messages of every other output file, e.g. "no space left on device").
    pub fn png(&self) -> Result<Vec<u8>, String> {
        let mut rgb = vec![0u8; (WIDTH * HEIGHT * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut rgb, (WIDTH, HEIGHT)).into_drawing_area();
            self.draw(&root)?;
            root.present().map_err(|e| e.to_string())?;
        }
        let mut png = Vec::new();
        image::codecs::png::PngEncoder::new(&mut png)
            .write_image(&rgb, WIDTH, HEIGHT, image::ColorType::Rgb8)
            .map_err(|e| format!("cannot encode the PNG: {e}"))?;
        Ok(png)
    }

    /// The legend's entries: the listed series, the shade, the extra entries.
    fn entries(&self) -> Vec<Entry> {
        let mut out: Vec<Entry> = Vec::new();
        for (i, s) in self.series.iter().enumerate() {
            if !s.legend || s.points.is_empty() || out.iter().any(|e| e.text == s.name) {
                continue;
            }
            out.push(Entry {
                text: s.name.clone(),
                swatch: Swatch::Series(s.colour.unwrap_or(Colour::Palette(i)), s.style),
            });
        }
        if let (Some(l), false) = (&self.shade_label, self.shades.is_empty()) {
            out.push(Entry {
                text: l.clone(),
                swatch: Swatch::Shade,
            });
        }
        out.extend(self.legend.iter().cloned());
        out
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        // Text layout needs font metrics in both backends: the bundled font, registered once.
        REGISTER.call_once(|| {
            let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
        });
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let entries = self.entries();
        let font = ("sans-serif", LEGEND_FONT).into_font();
        let text_w = entries
            .iter()
            .map(|e| {
                root.estimate_text_size(&subscripts(&e.text), &font.clone().into_text_style(root))
                    .map_or(8 * e.text.chars().count() as u32, |s| s.0)
            })
            .max()
            .unwrap_or(0) as i32;
        let size = (SWATCH + text_w + 12, 10 + LEGEND_ROW * entries.len() as i32);
        // Where the legend covers no plotted point: found on a scratch drawing of the same
        // figure (the chart's pixels depend only on its size and labels).
        let placement = if entries.is_empty() {
            Placement::Inside(0, 0)
        } else {
            let mut scratch = String::new();
            let area = SVGBackend::with_string(&mut scratch, (WIDTH, HEIGHT)).into_drawing_area();
            self.place(&area, size)?
        };
        let chart_area = match placement {
            Placement::Right => root.margin(0, 0, 0, size.0 + 16),
            Placement::Inside(..) => root.clone(),
        };
        self.chart(&chart_area, true)?;
        if !entries.is_empty() {
            let at = match placement {
                Placement::Inside(x, y) => (x, y),
                Placement::Right => (WIDTH as i32 - size.0 - 8, 60),
            };
            draw_legend(root, at, size, &entries).map_err(|e| e.to_string())?;
        }
        Ok(())
    }

    /// Builds the chart on `area`, draws it if `draw`, and returns the plot's pixel range
    /// and the pixels of every plotted point and line.
    fn chart<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        draw: bool,
    ) -> Result<(PixelRect, Vec<(i32, i32)>), String> {
        let (xr, yr) = self.ranges();
        let mut builder = ChartBuilder::on(area);
        builder
            .caption(subscripts(&self.title), ("sans-serif", 20))
            .margin(14)
            .x_label_area_size(48)
            .y_label_area_size(72);
        let ystep = decimals(label_step(&yr));
        if self.x_log {
            let chart = builder
                .build_cartesian_2d(xr.log_scale(), yr)
                .map_err(|e| e.to_string())?;
            self.fill(
                chart,
                &|v: &f64| vivpeak::study::digits::sig(*v, 3),
                ystep,
                draw,
            )
        } else {
            let xd = decimals(label_step(&xr));
            let chart = builder
                .build_cartesian_2d(xr, yr)
                .map_err(|e| e.to_string())?;
            self.fill(chart, &move |v: &f64| tick(*v, xd), ystep, draw)
        }
    }

    /// Where the legend of `size` pixels covers no plotted point, or [`Placement::Right`].
    fn place<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        size: (i32, i32),
    ) -> Result<Placement, String> {
        let (plot, pixels) = self.chart(area, false)?;
        let (w, h) = size;
        let pad = 8;
        let (x0, x1) = (plot.x0 + pad, plot.x1 - pad - w);
        let (y0, y1) = (plot.y0 + pad, plot.y1 - pad - h);
        if x1 < x0 || y1 < y0 {
            return Ok(Placement::Right);
        }
        let (xm, ym) = ((x0 + x1) / 2, (y0 + y1) / 2);
        let candidates = [
            (x1, y0),
            (x0, y0),
            (xm, y0),
            (x1, y1),
            (x0, y1),
            (xm, y1),
            (x1, ym),
            (x0, ym),
        ];
        let margin = 4;
        for (x, y) in candidates {
            let covers = pixels.iter().any(|&(px, py)| {
                px >= x - margin && px <= x + w + margin && py >= y - margin && py <= y + h + margin
            });
            if !covers {
                return Ok(Placement::Inside(x, y));
            }
        }
        Ok(Placement::Right)
    }

    fn fill<'a, DB: DrawingBackend + 'a, X: Ranged<ValueType = f64> + ValueFormatter<f64>>(
        &self,
        mut chart: ChartContext<'a, DB, Cartesian2d<X, RangedCoordf64>>,
        xfmt: &dyn Fn(&f64) -> String,
        ydec: usize,
        draw: bool,
    ) -> Result<(PixelRect, Vec<(i32, i32)>), String> {
        let (px, py) = chart.plotting_area().get_pixel_range();
        let plot = PixelRect {
            x0: px.start,
            x1: px.end,
            y0: py.start,
            y1: py.end,
        };
        // The pixels of the data, every 2 px along the lines: what a legend must not cover.
        let mut pixels = Vec::new();
        for s in &self.series {
            let to_px = |p: &(f64, f64)| chart.backend_coord(p);
            let mut lines: Vec<Vec<(f64, f64)>> = s.pieces();
            if s.style == Style::Band {
                lines.push(s.upper.clone());
            }
            for piece in &lines {
                let pts: Vec<(i32, i32)> = piece
                    .iter()
                    .filter(|p| !self.x_log || p.0 > 0.0)
                    .map(to_px)
                    .collect();
                if matches!(s.style, Style::Markers | Style::HollowMarkers) {
                    for &(x, y) in &pts {
                        for (dx, dy) in [(0, 0), (-4, -4), (4, 4), (-4, 4), (4, -4)] {
                            pixels.push((x + dx, y + dy));
                        }
                    }
                    continue;
                }
                pixels.extend(pts.first().copied());
                for w in pts.windows(2) {
                    let (a, b) = (w[0], w[1]);
                    let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()) / 2).max(1);
                    for k in 1..=n {
                        pixels.push((a.0 + (b.0 - a.0) * k / n, a.1 + (b.1 - a.1) * k / n));
                    }
                }
            }
        }
        if !draw {
            return Ok((plot, pixels));
        }
        let y_label = subscripts(&self.y_label);
        let x_label = subscripts(&self.x_label);
        let yfmt = move |v: &f64| tick(*v, ydec);
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .x_label_formatter(xfmt)
            .y_label_formatter(&yfmt)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| e.to_string())?;
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        // The shades first, under everything.
        let (xr, yr) = (chart.x_range(), chart.y_range());
        for sh in &self.shades {
            let (a, b) = match *sh {
                Shade::X(lo, hi) => ((lo.max(xr.start), yr.start), (hi.min(xr.end), yr.end)),
                Shade::Y(lo, hi) => ((xr.start, lo.max(yr.start)), (xr.end, hi.min(yr.end))),
            };
            if a.0 < b.0 && a.1 < b.1 {
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [a, b],
                        RGBColor(120, 120, 120).mix(0.12).filled(),
                    )))
                    .map_err(e)?;
            }
        }
        for (i, s) in self.series.iter().enumerate() {
            let c = s.colour.unwrap_or(Colour::Palette(i)).rgb();
            let pts = s.points.clone();
            match s.style {
                Style::Line | Style::Thin => {
                    let width = if s.style == Style::Thin { 1 } else { 2 };
                    for piece in s.pieces() {
                        chart
                            .draw_series(LineSeries::new(piece, c.stroke_width(width)))
                            .map_err(e)?;
                    }
                }
                Style::Dashed | Style::Dotted => {
                    let (dash, gap) = if s.style == Style::Dashed {
                        (8, 5)
                    } else {
                        (2, 4)
                    };
                    for piece in s.pieces() {
                        chart
                            .draw_series(DashedLineSeries::new(piece, dash, gap, c.stroke_width(2)))
                            .map_err(e)?;
                    }
                }
                Style::Markers => {
                    chart
                        .draw_series(pts.into_iter().map(move |p| Circle::new(p, 4, c.filled())))
                        .map_err(e)?;
                }
                Style::HollowMarkers => {
                    chart
                        .draw_series(
                            pts.into_iter()
                                .map(move |p| Circle::new(p, 4, c.stroke_width(1))),
                        )
                        .map_err(e)?;
                }
                Style::LineMarkers => {
                    for piece in s.pieces() {
                        chart
                            .draw_series(LineSeries::new(piece.clone(), c.stroke_width(1)))
                            .map_err(e)?;
                        // At most about a dozen markers on a densely sampled curve.
                        let step = piece.len().div_ceil(12).max(1);
                        chart
                            .draw_series(piece.into_iter().step_by(step).map(move |p| {
                                EmptyElement::at(p) + Rectangle::new([(-3, -3), (3, 3)], c.filled())
                            }))
                            .map_err(e)?;
                    }
                }
                Style::Band => {
                    let mut poly = pts;
                    poly.extend(s.upper.iter().rev().copied());
                    chart
                        .draw_series(std::iter::once(Polygon::new(poly, c.mix(0.25).filled())))
                        .map_err(e)?;
                }
            }
        }
        Ok((plot, pixels))
    }
}

/// A rectangle of pixels.
#[derive(Debug, Clone, Copy)]
struct PixelRect {
    x0: i32,
    x1: i32,
    y0: i32,
    y1: i32,
}

/// Draws the legend box of `size` at `at` (its upper-left corner) with its entries.
fn draw_legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    at: (i32, i32),
    size: (i32, i32),
    entries: &[Entry],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (x, y) = at;
    let (w, h) = size;
    root.draw(&Rectangle::new(
        [(x, y), (x + w, y + h)],
        WHITE.mix(0.92).filled(),
    ))?;
    root.draw(&Rectangle::new(
        [(x, y), (x + w, y + h)],
        LEGEND_BORDER.stroke_width(1),
    ))?;
    let style = ("sans-serif", LEGEND_FONT)
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    for (i, entry) in entries.iter().enumerate() {
        let cy = y + 5 + LEGEND_ROW * i as i32 + LEGEND_ROW / 2;
        let (sx0, sx1) = (x + 8, x + 30);
        match &entry.swatch {
            Swatch::Series(c, st) => {
                let c = c.rgb();
                match st {
                    Style::Line | Style::Thin => {
                        let width = if *st == Style::Thin { 1 } else { 2 };
                        root.draw(&PathElement::new(
                            vec![(sx0, cy), (sx1, cy)],
                            c.stroke_width(width),
                        ))?;
                    }
                    Style::Dashed | Style::Dotted => {
                        let (dash, gap) = if *st == Style::Dashed { (6, 3) } else { (2, 3) };
                        let mut a = sx0;
                        while a < sx1 {
                            let b = (a + dash).min(sx1);
                            root.draw(&PathElement::new(
                                vec![(a, cy), (b, cy)],
                                c.stroke_width(2),
                            ))?;
                            a = b + gap;
                        }
                    }
                    Style::Markers => {
                        root.draw(&Circle::new(((sx0 + sx1) / 2, cy), 4, c.filled()))?;
                    }
                    Style::HollowMarkers => {
                        root.draw(&Circle::new(((sx0 + sx1) / 2, cy), 4, c.stroke_width(1)))?;
                    }
                    Style::LineMarkers => {
                        root.draw(&PathElement::new(
                            vec![(sx0, cy), (sx1, cy)],
                            c.stroke_width(1),
                        ))?;
                        let m = (sx0 + sx1) / 2;
                        root.draw(&Rectangle::new(
                            [(m - 3, cy - 3), (m + 3, cy + 3)],
                            c.filled(),
                        ))?;
                    }
                    Style::Band => {
                        root.draw(&Rectangle::new(
                            [(sx0, cy - 5), (sx1, cy + 5)],
                            c.mix(0.25).filled(),
                        ))?;
                    }
                }
            }
            Swatch::Shade => {
                root.draw(&Rectangle::new(
                    [(sx0, cy - 6), (sx1, cy + 6)],
                    RGBColor(120, 120, 120).mix(0.12).filled(),
                ))?;
            }
            Swatch::Bar(colours) => {
                let n = colours.len().max(1) as i32;
                for (k, c) in colours.iter().enumerate() {
                    let k = k as i32;
                    let a = sx0 + (sx1 - sx0) * k / n;
                    let b = sx0 + (sx1 - sx0) * (k + 1) / n;
                    root.draw(&Rectangle::new(
                        [(a, cy - 6), (b, cy + 6)],
                        c.rgb().filled(),
                    ))?;
                }
            }
        }
        root.draw(&Text::new(
            subscripts(&entry.text),
            (x + SWATCH, cy),
            style.clone(),
        ))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_have_the_decimals_of_their_step_and_no_negative_zero() {
        assert_eq!(decimals(10.0), 0);
        assert_eq!(decimals(2.0), 0);
        assert_eq!(decimals(0.5), 1);
        assert_eq!(decimals(0.25), 2);
        assert_eq!(decimals(0.02), 2);
        assert_eq!(tick(10.0, 0), "10");
        assert_eq!(tick(-0.0, 1), "0.0");
        assert_eq!(tick(-1e-17, 1), "0.0");
        assert_eq!(tick(-0.2, 1), "-0.2");
    }

    #[test]
    fn a_line_split_at_the_data_shares_the_points_where_it_changes() {
        let pts = [(0.0, 0.0), (1.0, 1.0), (2.0, 2.0), (3.0, 3.0)];
        let (a, b) = split_inside(&pts, |p| p.0 >= 1.5);
        // Outside: 0, 1, then on to 2 where the inside begins.
        assert_eq!(&b[..3], &[(0.0, 0.0), (1.0, 1.0), (2.0, 2.0)]);
        assert!(b[3].0.is_nan());
        assert_eq!(a, vec![(1.0, 1.0), (2.0, 2.0), (3.0, 3.0)]);
    }

    #[test]
    fn figure_text_has_no_underscores_for_subscripts() {
        assert_eq!(subscripts("−ξ_aero [%]"), "−ξₐₑᵣₒ [%]");
        assert_eq!(subscripts("H1*max, Eq. 12"), "H₁*max, Eq. 12");
        assert_eq!(subscripts("damping ratio ξ0 [%]"), "damping ratio ξ₀ [%]");
    }
}
