//! PNG heatmaps of the parameter sweeps: the success-probability and force maps of the paper's
//! Figs. 8-11, before and after KDE, with the optimum and secondary peaks marked.
//!
//! Text is drawn with DejaVu Sans compiled into the crate (`agents/assets/`), so figures render
//! the same on any machine, with no system fonts or fontconfig needed.

mod colormap;
#[cfg(test)]
mod tests;

pub use colormap::{NAN_COLOUR, viridis};

use std::fmt::Display;
use std::fs::File;
use std::io::BufWriter;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{FontStyle, register_font};

/// Size of a figure drawn by [`draw_heatmap`], and of each cell of a [`draw_panels`] grid, in
/// pixels: each panel keeps the legibility of a single figure whatever the grid.
pub const FIGURE_SIZE: (u32, u32) = (640, 480);

/// Height in pixels of the band above a [`draw_panels`] grid that holds the figure title.
pub const PANELS_TITLE_HEIGHT: u32 = 44;

/// The font family every text element asks for; plotters' own defaults (tick labels) use it too.
const FONT_FAMILY: &str = "sans-serif";
/// Bundled rather than looked up, so a fresh CI machine renders identical text.
static FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

const TITLE_FONT_SIZE: f64 = 20.0;
const PANELS_TITLE_FONT_SIZE: f64 = 24.0;
const AXIS_DESC_FONT_SIZE: f64 = 16.0;
const TICK_FONT_SIZE: f64 = 13.0;
const MARK_FONT_SIZE: f64 = 14.0;

const PLOT_MARGIN: u32 = 12;
const X_LABEL_AREA: u32 = 52;
const Y_LABEL_AREA: u32 = 78;
const COLOUR_BAR_WIDTH: u32 = 120;
const COLOUR_BAR_STRIP: u32 = 22;
/// Space between the plot's label area and the strip.
const COLOUR_BAR_GAP: u32 = 4;
/// Room right of the strip for its tick labels (up to six characters at [`TICK_FONT_SIZE`]).
const COLOUR_BAR_TICKS: u32 = 58;
const MARK_RADIUS: i32 = 7;

/// One heatmap: values on a lattice of `xs` × `ys`, in the units the labels name.
///
/// Borrowed slices keep a figure a view on sweep results the caller already holds.
#[derive(Debug, Clone, Copy)]
pub struct Heatmap<'a> {
    /// Title above the map (for a panel, its caption, e.g. "(a) Success map for Xpu = 0 m").
    pub title: &'a str,
    /// Horizontal axis description, with its unit.
    pub x_label: &'a str,
    /// Vertical axis description, with its unit.
    pub y_label: &'a str,
    /// Strictly increasing positions of the columns; spacing may be irregular.
    pub xs: &'a [f64],
    /// Strictly increasing positions of the rows; spacing may be irregular.
    pub ys: &'a [f64],
    /// `values[ix * ys.len() + iy]` is the value at `(xs[ix], ys[iy])`, the order in which the
    /// sweeps nest their loops; NaN marks a cell without data and is drawn grey.
    pub values: &'a [f64],
    /// Description of the colour bar, with its unit.
    pub value_label: &'a str,
    /// Values mapped to the two ends of the colour map; `None` spans the finite values.
    /// Fixing it (0-1 for a success rate) makes maps side by side comparable.
    pub range: Option<(f64, f64)>,
    /// Points to highlight, such as the optimum and the secondary peaks.
    pub marks: &'a [Mark<'a>],
}

impl<'a> Heatmap<'a> {
    /// A map with the colour range spanning its values and no marks, the common case; set
    /// `range` and `marks` on the result (or use the `with_` methods) for the rest.
    pub fn new(
        title: &'a str,
        (x_label, xs): (&'a str, &'a [f64]),
        (y_label, ys): (&'a str, &'a [f64]),
        (value_label, values): (&'a str, &'a [f64]),
    ) -> Self {
        Self {
            title,
            x_label,
            y_label,
            xs,
            ys,
            values,
            value_label,
            range: None,
            marks: &[],
        }
    }

    /// The same map with the colour map's ends fixed at `low` and `high`; values beyond them
    /// take the end colours.
    pub fn with_range(self, low: f64, high: f64) -> Self {
        Self {
            range: Some((low, high)),
            ..self
        }
    }

    /// The same map with `marks` drawn on top.
    pub fn with_marks(self, marks: &'a [Mark<'a>]) -> Self {
        Self { marks, ..self }
    }
}

/// A highlighted point, drawn as a circled cross with its label beside it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mark<'a> {
    /// Position along the horizontal axis, in the map's units.
    pub x: f64,
    /// Position along the vertical axis, in the map's units.
    pub y: f64,
    /// Text beside the symbol, e.g. "optimum"; may be empty.
    pub label: &'a str,
}

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// An axis has no positions, so there is nothing to draw.
    #[error("the {axis} axis has no positions")]
    EmptyAxis {
        /// "x" or "y".
        axis: &'static str,
    },
    /// An axis position is not finite or not larger than the previous one.
    #[error("the {axis} axis is not strictly increasing and finite at index {index} ({value})")]
    NotIncreasing {
        /// "x" or "y".
        axis: &'static str,
        /// Index of the first offending position.
        index: usize,
        /// The offending position.
        value: f64,
    },
    /// The number of values is not the number of lattice points.
    #[error("{found} values for a lattice of {nx} x positions by {ny} y positions (expected {expected})")]
    LengthMismatch {
        /// `nx * ny`.
        expected: usize,
        /// `values.len()`.
        found: usize,
        /// `xs.len()`.
        nx: usize,
        /// `ys.len()`.
        ny: usize,
    },
    /// The fixed colour range is not finite with its low end below its high end.
    #[error("colour range [{low}, {high}] is not finite and increasing")]
    InvalidRange {
        /// The value meant for the dark end.
        low: f64,
        /// The value meant for the bright end.
        high: f64,
    },
    /// A mark lies outside the cells drawn, which usually means swapped coordinates or units.
    #[error("mark {label:?} at ({x}, {y}) lies outside the map's x range {x_range:?} and y range {y_range:?}")]
    MarkOutside {
        /// The mark's label.
        label: String,
        /// The mark's horizontal position.
        x: f64,
        /// The mark's vertical position.
        y: f64,
        /// Extent of the drawn cells along x.
        x_range: (f64, f64),
        /// Extent of the drawn cells along y.
        y_range: (f64, f64),
    },
    /// A panel grid was asked for with no panels.
    #[error("no panels to draw")]
    NoPanels,
    /// A panel grid was asked for with zero columns.
    #[error("a panel grid needs at least one column")]
    NoColumns,
    /// One panel of a grid is invalid; `source` says how.
    #[error("panel {index} ({title:?}): {source}")]
    Panel {
        /// Position of the panel in the slice given.
        index: usize,
        /// The panel's title.
        title: String,
        /// What is wrong with it.
        #[source]
        source: Box<FigureError>,
    },
    /// The output path does not end in `.png`: figures are always written as PNG, and the name
    /// should say so.
    #[error("{path}: figures are written as PNG, so the file name must end in .png")]
    NotPng {
        /// The path given.
        path: PathBuf,
    },
    /// The output file could not be created.
    #[error("cannot create {path}: {source}")]
    Io {
        /// The path given.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// The bundled font was rejected by the renderer (a corrupt asset).
    #[error("the bundled font assets/DejaVuSans.ttf could not be loaded")]
    Font,
    /// Drawing or encoding failed after the file was created (it is removed again).
    #[error("drawing {path} failed: {message}")]
    Draw {
        /// The path given.
        path: PathBuf,
        /// The renderer's message.
        message: String,
    },
}

/// Pixel rectangle of a drawn map and the data extent it shows, so tests can find a cell.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PlotGeometry {
    pub(crate) x_px: Range<i32>,
    pub(crate) y_px: Range<i32>,
    pub(crate) x_extent: (f64, f64),
    pub(crate) y_extent: (f64, f64),
    pub(crate) bar_x_px: Range<i32>,
    pub(crate) bar_y_px: Range<i32>,
}

impl PlotGeometry {
    /// Pixel at the data point `(x, y)`, with y growing upwards as on the axes.
    #[cfg(test)]
    pub(crate) fn pixel(&self, x: f64, y: f64) -> (u32, u32) {
        let fx = (x - self.x_extent.0) / (self.x_extent.1 - self.x_extent.0);
        let fy = (y - self.y_extent.0) / (self.y_extent.1 - self.y_extent.0);
        let px = f64::from(self.x_px.start) + fx * f64::from(self.x_px.end - self.x_px.start - 1);
        let py = f64::from(self.y_px.end - 1) - fy * f64::from(self.y_px.end - self.y_px.start - 1);
        (px.round() as u32, py.round() as u32)
    }
}

/// Writes `map` as one PNG of [`FIGURE_SIZE`] at `path`: title, axes with ticks, colour bar.
pub fn draw_heatmap(path: &Path, map: &Heatmap) -> Result<(), FigureError> {
    draw_heatmap_geometry(path, map).map(|_| ())
}

/// Writes `panels` as one PNG at `path`: a grid of `columns` maps per row under `title`, each
/// with its own colour bar (a success map and a force map share no scale). The image is
/// [`panels_size`] pixels.
pub fn draw_panels(path: &Path, title: &str, panels: &[Heatmap], columns: usize) -> Result<(), FigureError> {
    draw_panels_geometry(path, title, panels, columns).map(|_| ())
}

/// Pixel size of the image [`draw_panels`] writes for `count` panels in `columns` columns:
/// [`FIGURE_SIZE`] per panel plus [`PANELS_TITLE_HEIGHT`]. The column count is capped at
/// `count`, so a short last row never leaves a whole empty column.
pub fn panels_size(count: usize, columns: usize) -> (u32, u32) {
    let columns = columns.clamp(1, count.max(1));
    let rows = count.div_ceil(columns).max(1);
    (
        FIGURE_SIZE.0 * columns as u32,
        FIGURE_SIZE.1 * rows as u32 + PANELS_TITLE_HEIGHT,
    )
}

pub(crate) fn draw_heatmap_geometry(path: &Path, map: &Heatmap) -> Result<PlotGeometry, FigureError> {
    let layout = Layout::of(map)?;
    render(path, FIGURE_SIZE, |root| {
        root.fill(&WHITE)?;
        draw_map(root, map, &layout)
    })
}

pub(crate) fn draw_panels_geometry(
    path: &Path,
    title: &str,
    panels: &[Heatmap],
    columns: usize,
) -> Result<Vec<PlotGeometry>, FigureError> {
    if panels.is_empty() {
        return Err(FigureError::NoPanels);
    }
    if columns == 0 {
        return Err(FigureError::NoColumns);
    }
    let layouts = panels
        .iter()
        .enumerate()
        .map(|(index, map)| {
            Layout::of(map).map_err(|source| FigureError::Panel {
                index,
                title: map.title.to_owned(),
                source: Box::new(source),
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let size = panels_size(panels.len(), columns);
    let columns = columns.min(panels.len());
    let rows = panels.len().div_ceil(columns);
    render(path, size, |root| {
        root.fill(&WHITE)?;
        // A fixed band rather than `titled`, which sizes it from the text: every panel then
        // gets exactly FIGURE_SIZE, as `panels_size` promises.
        let (band, grid) = root.split_vertically(PANELS_TITLE_HEIGHT);
        let (band_width, band_height) = band.dim_in_pixel();
        band.draw(&Text::new(
            title,
            (band_width as i32 / 2, band_height as i32 / 2),
            (FONT_FAMILY, PANELS_TITLE_FONT_SIZE)
                .into_font()
                .into_text_style(&band)
                .pos(Pos::new(HPos::Center, VPos::Center)),
        ))?;
        let cells = grid.split_evenly((rows, columns));
        panels
            .iter()
            .zip(&layouts)
            .zip(&cells)
            .map(|((map, layout), cell)| draw_map(cell, map, layout))
            .collect()
    })
}

/// Creates the file, runs `draw` on a bitmap of `size` and saves it as PNG, removing the file
/// again if drawing or encoding fails so no truncated image is left behind.
fn render<T>(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(
        &DrawingArea<BitMapBackend, Shift>,
    ) -> Result<T, DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>>,
) -> Result<T, FigureError> {
    if !path.extension().is_some_and(|ext| ext.eq_ignore_ascii_case("png")) {
        return Err(FigureError::NotPng { path: path.to_owned() });
    }
    ensure_font()?;
    // Created here, before drawing, so that a missing folder or a permission problem comes back
    // as an io::Error naming the path rather than as an encoder's message after the work.
    let file = File::create(path).map_err(|source| FigureError::Io {
        path: path.to_owned(),
        source,
    })?;
    let mut rgb = vec![0_u8; size.0 as usize * size.1 as usize * 3];
    let drawn = (|| {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        let out = draw(&root).map_err(|e| draw_error(path, e))?;
        root.present().map_err(|e| draw_error(path, e))?;
        drop(root);
        write_png(file, size, &rgb).map_err(|e| draw_error(path, e))?;
        Ok(out)
    })();
    if drawn.is_err() {
        let _ = std::fs::remove_file(path);
    }
    drawn
}

/// Encodes 8-bit RGB rows as a PNG (the `png` crate; plotters' own encoder would bring in the
/// whole `image` crate, JPEG decoder included, for this one call).
fn write_png(file: File, (width, height): (u32, u32), rgb: &[u8]) -> Result<(), png::EncodingError> {
    let mut encoder = png::Encoder::new(BufWriter::new(file), width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    // Each row's filter chosen by content, as plotters' `image` encoder did: the same bytes.
    encoder.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
    let mut writer = encoder.write_header()?;
    writer.write_image_data(rgb)?;
    writer.finish()
}

fn draw_error(path: &Path, error: impl Display) -> FigureError {
    FigureError::Draw {
        path: path.to_owned(),
        message: error.to_string(),
    }
}

fn ensure_font() -> Result<(), FigureError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| register_font(FONT_FAMILY, FontStyle::Normal, FONT_BYTES).is_ok());
    if ok { Ok(()) } else { Err(FigureError::Font) }
}

/// A map's validated geometry: cell edges and colour range.
#[derive(Debug, Clone)]
struct Layout {
    x_edges: Vec<f64>,
    y_edges: Vec<f64>,
    low: f64,
    high: f64,
    has_missing: bool,
}

impl Layout {
    fn of(map: &Heatmap) -> Result<Self, FigureError> {
        check_axis("x", map.xs)?;
        check_axis("y", map.ys)?;
        let expected = map.xs.len() * map.ys.len();
        if map.values.len() != expected {
            return Err(FigureError::LengthMismatch {
                expected,
                found: map.values.len(),
                nx: map.xs.len(),
                ny: map.ys.len(),
            });
        }
        let (low, high) = match map.range {
            Some((low, high)) => {
                if !(low.is_finite() && high.is_finite() && low < high) {
                    return Err(FigureError::InvalidRange { low, high });
                }
                (low, high)
            }
            None => auto_range(map.values),
        };
        let layout = Self {
            x_edges: cell_edges(map.xs),
            y_edges: cell_edges(map.ys),
            low,
            high,
            has_missing: map.values.iter().any(|v| v.is_nan()),
        };
        let x_range = layout.x_extent();
        let y_range = layout.y_extent();
        for mark in map.marks {
            let inside = |v: f64, (lo, hi): (f64, f64)| v >= lo && v <= hi;
            if !(inside(mark.x, x_range) && inside(mark.y, y_range)) {
                return Err(FigureError::MarkOutside {
                    label: mark.label.to_owned(),
                    x: mark.x,
                    y: mark.y,
                    x_range,
                    y_range,
                });
            }
        }
        Ok(layout)
    }

    fn x_extent(&self) -> (f64, f64) {
        (self.x_edges[0], self.x_edges[self.x_edges.len() - 1])
    }

    fn y_extent(&self) -> (f64, f64) {
        (self.y_edges[0], self.y_edges[self.y_edges.len() - 1])
    }

    fn colour(&self, value: f64) -> RGBColor {
        let [r, g, b] = viridis((value - self.low) / (self.high - self.low));
        RGBColor(r, g, b)
    }
}

fn check_axis(axis: &'static str, positions: &[f64]) -> Result<(), FigureError> {
    if positions.is_empty() {
        return Err(FigureError::EmptyAxis { axis });
    }
    for (index, &value) in positions.iter().enumerate() {
        if !value.is_finite() || (index > 0 && value <= positions[index - 1]) {
            return Err(FigureError::NotIncreasing { axis, index, value });
        }
    }
    Ok(())
}

/// Cell boundaries halfway between neighbouring positions, so an irregular lattice still tiles
/// the plane and each cell is centred on its sample; the outer cells extend as far out as in.
fn cell_edges(positions: &[f64]) -> Vec<f64> {
    let n = positions.len();
    if n == 1 {
        // No spacing to copy: any width shows the single column; take one that keeps the tick
        // at the sample legible in its own units.
        let half = if positions[0] == 0.0 {
            0.5
        } else {
            positions[0].abs() * 0.5
        };
        return vec![positions[0] - half, positions[0] + half];
    }
    let mut edges = Vec::with_capacity(n + 1);
    edges.push(positions[0] - (positions[1] - positions[0]) / 2.0);
    edges.extend(positions.windows(2).map(|w| (w[0] + w[1]) / 2.0));
    edges.push(positions[n - 1] + (positions[n - 1] - positions[n - 2]) / 2.0);
    edges
}

/// The span of the finite values; a constant map gets a unit-wide span above its value, so it
/// shows as the dark end (an all-failure success map reads as 0, not as mid-scale).
fn auto_range(values: &[f64]) -> (f64, f64) {
    let (low, high) = values
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    if !low.is_finite() {
        (0.0, 1.0)
    } else if low == high {
        (low, low + low.abs().max(1.0))
    } else {
        (low, high)
    }
}

/// Tick labels with as many decimals as an axis spanning `span` needs and no trailing zeros
/// ("30", "0.0035", not "30.0", "0.0035000000000000005"), switching to scientific notation
/// for spans too small or large to read in fixed point (KDE densities).
fn tick_formatter(span: f64) -> impl Fn(&f64) -> String {
    let magnitude = span.abs().log10().floor();
    let scientific = !(-3.0..=5.0).contains(&magnitude);
    // The cast is of a small integer: `magnitude` is within [-3, 5] here.
    let decimals = if scientific {
        0
    } else {
        (3.0 - magnitude).max(0.0) as usize
    };
    move |&value: &f64| {
        if scientific && value != 0.0 {
            return format!("{value:.2e}");
        }
        let text = format!("{value:.decimals$}");
        let text = if text.contains('.') {
            text.trim_end_matches('0').trim_end_matches('.')
        } else {
            &text
        };
        if text == "-0" { "0".to_owned() } else { text.to_owned() }
    }
}

type DrawResult<T, DB> = Result<T, DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Draws one titled map with its colour bar filling `area`.
fn draw_map<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    map: &Heatmap,
    layout: &Layout,
) -> DrawResult<PlotGeometry, DB> {
    let area = area.titled(map.title, (FONT_FAMILY, TITLE_FONT_SIZE))?;
    let (width, _) = area.dim_in_pixel();
    let (main, bar) = area.split_horizontally(width.saturating_sub(COLOUR_BAR_WIDTH));

    let (x_lo, x_hi) = layout.x_extent();
    let (y_lo, y_hi) = layout.y_extent();
    let mut chart = ChartBuilder::on(&main)
        .margin(PLOT_MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(x_lo..x_hi, y_lo..y_hi)?;
    let x_ticks = tick_formatter(x_hi - x_lo);
    let y_ticks = tick_formatter(y_hi - y_lo);
    chart
        .configure_mesh()
        .disable_mesh()
        .x_label_formatter(&x_ticks)
        .y_label_formatter(&y_ticks)
        .x_desc(map.x_label)
        .y_desc(map.y_label)
        .x_labels(8)
        .y_labels(8)
        .label_style((FONT_FAMILY, TICK_FONT_SIZE))
        .axis_desc_style((FONT_FAMILY, AXIS_DESC_FONT_SIZE))
        .draw()?;

    let ny = map.ys.len();
    chart.draw_series(layout.x_edges.windows(2).enumerate().flat_map(|(ix, xe)| {
        layout.y_edges.windows(2).enumerate().map(move |(iy, ye)| {
            Rectangle::new(
                [(xe[0], ye[0]), (xe[1], ye[1])],
                layout.colour(map.values[ix * ny + iy]).filled(),
            )
        })
    }))?;
    // The cells cover the axis lines drawn by the mesh; redraw the frame on top.
    chart.draw_series(std::iter::once(Rectangle::new(
        [(x_lo, y_lo), (x_hi, y_hi)],
        BLACK.stroke_width(1),
    )))?;
    for mark in map.marks {
        draw_mark(&chart, mark)?;
    }
    let (x_px, y_px) = chart.plotting_area().get_pixel_range();
    let (bar_x_px, bar_y_px) = draw_colour_bar(&bar, map, layout, &y_px)?;
    Ok(PlotGeometry {
        x_px,
        y_px,
        x_extent: layout.x_extent(),
        y_extent: layout.y_extent(),
        bar_x_px,
        bar_y_px,
    })
}

/// A circled cross in black and white, legible on both ends of viridis, with a haloed label
/// to its upper right (upper left near the right edge, so it stays inside the plot).
fn draw_mark<DB: DrawingBackend>(
    chart: &ChartContext<
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    mark: &Mark,
) -> DrawResult<(), DB> {
    let area = chart.plotting_area();
    let (px, py) = chart.backend_coord(&(mark.x, mark.y));
    let (x_range, _) = area.get_pixel_range();
    let r = MARK_RADIUS;
    let symbol = |colour: RGBColor, width: u32| {
        let style = colour.stroke_width(width);
        EmptyElement::at((mark.x, mark.y))
            + Circle::new((0, 0), r, style)
            + PathElement::new(vec![(-r, -r), (r, r)], style)
            + PathElement::new(vec![(-r, r), (r, -r)], style)
    };
    area.draw(&symbol(BLACK, 4))?;
    area.draw(&symbol(WHITE, 2))?;
    if mark.label.is_empty() {
        return Ok(());
    }
    let font = (FONT_FAMILY, MARK_FONT_SIZE).into_font();
    let (text_width, _) = area.estimate_text_size(mark.label, &TextStyle::from(font.clone()))?;
    let to_left = px + r + 4 + text_width as i32 > x_range.end;
    let dx = if to_left { -(r + 4 + text_width as i32) } else { r + 4 };
    let origin = (px - x_range.start + dx, py - area.get_pixel_range().1.start - r - 16);
    let plain = area.strip_coord_spec();
    for (ox, oy) in [(-1, -1), (-1, 1), (1, -1), (1, 1), (0, -1), (0, 1), (-1, 0), (1, 0)] {
        plain.draw(&Text::new(
            mark.label,
            (origin.0 + ox, origin.1 + oy),
            font.color(&BLACK),
        ))?;
    }
    plain.draw(&Text::new(mark.label, origin, font.color(&WHITE)))?;
    Ok(())
}

/// The colour bar beside a map, aligned with its plot area (`plot_rows`), with ticks and the
/// value label; a grey swatch below it explains NaN cells when there are any. Returns the pixel
/// ranges of the coloured strip.
fn draw_colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    map: &Heatmap,
    layout: &Layout,
    plot_rows: &Range<i32>,
) -> DrawResult<(Range<i32>, Range<i32>), DB> {
    let (_, area_rows) = area.get_pixel_range();
    let top = (plot_rows.start - area_rows.start).max(0) as u32;
    let bottom = (area_rows.end - plot_rows.end).max(0) as u32;
    let mut bar = ChartBuilder::on(area)
        .margin_top(top)
        .margin_bottom(bottom)
        .margin_left(COLOUR_BAR_GAP)
        .margin_right(COLOUR_BAR_WIDTH - COLOUR_BAR_GAP - COLOUR_BAR_STRIP - COLOUR_BAR_TICKS)
        .set_label_area_size(LabelAreaPosition::Right, COLOUR_BAR_TICKS)
        .build_cartesian_2d(0.0..1.0, layout.low..layout.high)?;
    // No `y_desc`: plotters puts it at the outer edge of the label area, where the image edge
    // cuts it off; it is drawn below, next to the tick labels, reading upwards like the y axis.
    let ticks = tick_formatter(layout.high - layout.low);
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_label_formatter(&ticks)
        .y_labels(6)
        .label_style((FONT_FAMILY, TICK_FONT_SIZE))
        .draw()?;
    let (strip_cols, strip_rows) = bar.plotting_area().get_pixel_range();
    // One rectangle per pixel row, so the strip shows every colour the cells can take.
    let rows = (strip_rows.end - strip_rows.start).max(1);
    let step = (layout.high - layout.low) / f64::from(rows);
    bar.draw_series((0..rows).map(|i| {
        let lo = layout.low + step * f64::from(i);
        let centre = (f64::from(i) + 0.5) / f64::from(rows);
        let [r, g, b] = viridis(centre);
        Rectangle::new([(0.0, lo), (1.0, lo + step)], RGBColor(r, g, b).filled())
    }))?;
    bar.draw_series(std::iter::once(Rectangle::new(
        [(0.0, layout.low), (1.0, layout.high)],
        BLACK.stroke_width(1),
    )))?;
    let (cols, rows_px) = area.get_pixel_range();
    let desc_x = strip_cols.end - cols.start + COLOUR_BAR_TICKS as i32 + AXIS_DESC_FONT_SIZE as i32;
    let desc_y = (strip_rows.start + strip_rows.end) / 2 - rows_px.start;
    area.draw(&Text::new(
        map.value_label,
        (desc_x, desc_y),
        (FONT_FAMILY, AXIS_DESC_FONT_SIZE)
            .into_font()
            .transform(FontTransform::Rotate270)
            .into_text_style(area)
            .pos(Pos::new(HPos::Center, VPos::Center)),
    ))?;
    if layout.has_missing {
        let [r, g, b] = NAN_COLOUR;
        let x = strip_cols.start - cols.start;
        let y = strip_rows.end - rows_px.start + 24;
        area.draw(&Rectangle::new(
            [(x, y), (x + COLOUR_BAR_STRIP as i32, y + 14)],
            RGBColor(r, g, b).filled(),
        ))?;
        area.draw(&Rectangle::new(
            [(x, y), (x + COLOUR_BAR_STRIP as i32, y + 14)],
            BLACK.stroke_width(1),
        ))?;
        area.draw(&Text::new(
            "no data",
            (x + COLOUR_BAR_STRIP as i32 + 5, y),
            (FONT_FAMILY, TICK_FONT_SIZE).into_font(),
        ))?;
    }
    Ok((strip_cols, strip_rows))
}
