//! Figures in the paper's style, drawn with plotters: one data model, two outputs (SVG for
//! the HTML report, PNG for slides). The PNG text uses the DejaVu Sans font bundled in the
//! binary, so it renders on a bare machine without system fonts.

use image::ImageEncoder;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::Shift;
use plotters::prelude::*;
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
    /// Markers only (data).
    Markers,
    /// A translucent band between `points` (lower) and `upper` (a confidence band).
    Band,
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
    /// Colour index in the palette (default: the series' position), so that the series of one
    /// mode share a colour and differ in style.
    pub colour: Option<usize>,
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
        }
    }
}

impl Series {
    /// The same series in palette colour `i`.
    pub fn in_colour(mut self, i: usize) -> Self {
        self.colour = Some(i);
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

/// A figure: a title, two labelled axes (quantity and unit) and its series.
#[derive(Debug, Clone)]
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
}

const WIDTH: u32 = 860;
const HEIGHT: u32 = 520;
const FONT: &[u8] = include_bytes!("../../../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn colour(i: usize) -> RGBColor {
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
    C[i % C.len()]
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
        (xr, y0 - pad..y1 + pad)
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

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        // Text layout needs font metrics in both backends: the bundled font, registered once.
        REGISTER.call_once(|| {
            let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
        });
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let (xr, yr) = self.ranges();
        let mut builder = ChartBuilder::on(root);
        builder
            .caption(&self.title, ("sans-serif", 20))
            .margin(14)
            .x_label_area_size(48)
            .y_label_area_size(72);
        if self.x_log {
            let chart = builder
                .build_cartesian_2d(xr.log_scale(), yr)
                .map_err(|e| e.to_string())?;
            self.fill(chart)
        } else {
            let chart = builder
                .build_cartesian_2d(xr, yr)
                .map_err(|e| e.to_string())?;
            self.fill(chart)
        }
    }

    fn fill<'a, DB: DrawingBackend + 'a, X: Ranged<ValueType = f64> + ValueFormatter<f64>>(
        &self,
        mut chart: ChartContext<'a, DB, Cartesian2d<X, plotters::coord::types::RangedCoordf64>>,
    ) -> Result<(), String> {
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| e.to_string())?;
        for (i, s) in self.series.iter().enumerate() {
            let c = colour(s.colour.unwrap_or(i));
            let pts = s.points.clone();
            let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
            match s.style {
                Style::Line | Style::Thin => {
                    let width = if s.style == Style::Thin { 1 } else { 2 };
                    let mut anno = None;
                    for piece in s.pieces() {
                        anno = Some(
                            chart
                                .draw_series(LineSeries::new(piece, c.stroke_width(width)))
                                .map_err(e)?,
                        );
                    }
                    if let Some(a) = anno {
                        a.label(&s.name).legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                        });
                    }
                }
                Style::Dashed => {
                    chart
                        .draw_series(DashedLineSeries::new(pts, 8, 5, c.stroke_width(2)))
                        .map_err(e)?
                        .label(&s.name)
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 8, y)], c.stroke_width(2))
                        });
                }
                Style::Markers => {
                    chart
                        .draw_series(pts.into_iter().map(move |p| Circle::new(p, 4, c.filled())))
                        .map_err(e)?
                        .label(&s.name)
                        .legend(move |(x, y)| Circle::new((x + 10, y), 4, c.filled()));
                }
                Style::Band => {
                    let mut poly = pts;
                    poly.extend(s.upper.iter().rev().copied());
                    chart
                        .draw_series(std::iter::once(Polygon::new(poly, c.mix(0.25).filled())))
                        .map_err(e)?
                        .label(&s.name)
                        .legend(move |(x, y)| {
                            Rectangle::new([(x, y - 5), (x + 20, y + 5)], c.mix(0.25).filled())
                        });
                }
            }
        }
        if !self.series.is_empty() {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(180, 180, 180))
                .label_font(("sans-serif", 14))
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    }
}
