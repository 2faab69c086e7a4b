//! `residuals.png`: each relation's residual norm over time on a log scale, with labelled
//! axes, each phase boundary named, and a legend by relation id. Text is drawn with a font
//! the build ships (epaint's Ubuntu Light through plotters' `ab_glyph`), so the plot looks the
//! same on every machine, fonts installed or not.

use std::collections::BTreeMap;
use std::path::Path;

use plotters::prelude::*;
use runtime::trace::Trace;

/// Colours in legend order.
pub const PALETTE: [(u8, u8, u8); 8] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (23, 190, 207),
];

/// The family name text is drawn in.
pub const FONT: &str = "sans-serif";

/// Registers the shipped font under [`FONT`] (once per process); the error
/// says why text cannot be drawn.
pub fn register_font() -> Result<(), String> {
    static REGISTERED: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            plotters::style::register_font(
                FONT,
                FontStyle::Normal,
                epaint_default_fonts::UBUNTU_LIGHT,
            )
            .map_err(|_| "the font compiled into the binary does not parse".to_string())
        })
        .clone()
}

/// Residual norms below this are drawn at it (the plot's floor).
const FLOOR: f64 = 1e-6;

/// A relation absent from the trace for longer than this (s) was inactive: its line breaks.
const GAP: f64 = 0.05;

/// One relation's residual norm over time, in the stretches it was active.
struct Series {
    id: String,
    segments: Vec<Vec<(f64, f64)>>,
}

fn series(trace: &Trace) -> Vec<Series> {
    let mut by_id: Vec<Series> = Vec::new();
    for row in &trace.rows {
        for leaf in trace.leaves_of(row) {
            let id = &trace.ids[leaf.relation];
            let point = (row.time, leaf.norm.max(FLOOR));
            match by_id.iter_mut().find(|s| &s.id == id) {
                Some(s) => match s.segments.last_mut() {
                    Some(last) if last.last().is_some_and(|p| point.0 - p.0 <= GAP) => {
                        last.push(point)
                    }
                    _ => s.segments.push(vec![point]),
                },
                None => by_id.push(Series {
                    id: id.clone(),
                    segments: vec![vec![point]],
                }),
            }
        }
    }
    by_id
}

fn hex((r, g, b): (u8, u8, u8)) -> String {
    format!("#{r:02x}{g:02x}{b:02x}")
}

/// Draws the plot of a run whose phases (name, start time) are `phases`, its time axis named
/// by `clock`; returns relation id → colour (hex), the legend also written on the image.
pub fn residuals(
    trace: &Trace,
    phases: &[(String, f64)],
    clock: &str,
    path: &Path,
) -> Result<BTreeMap<String, String>, String> {
    register_font()?;
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let size = (1280, 640);
    let mut rgb = vec![0; 3 * 1280 * 640];
    let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let end = trace.rows.last().map_or(1.0, |r| r.time).max(1e-3);
    let all = series(trace);
    let top = all
        .iter()
        .flat_map(|s| s.segments.iter().flatten().map(|p| p.1))
        .fold(1.0f64, f64::max);
    let mut chart = ChartBuilder::on(&root)
        .caption("Residual norm of each active relation", (FONT, 24))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(0.0..end, (FLOOR..top * 2.0).log_scale())
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc(format!("{clock} (s)"))
        .y_desc("|x|  (SI: metres and radians)")
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()
        .map_err(|e| err(&e))?;
    for (k, (name, start)) in phases.iter().enumerate() {
        let grey = RGBColor(150, 150, 150);
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(*start, FLOOR), (*start, top * 2.0)],
                grey.stroke_width(1),
            )))
            .map_err(|e| err(&e))?;
        // Names alternate between two heights so short phases do not overwrite each other.
        let height = if k % 2 == 0 { top * 1.2 } else { top * 0.45 };
        chart
            .draw_series(std::iter::once(Text::new(
                name.clone(),
                (*start + end * 0.004, height),
                (FONT, 15).into_font().color(&RGBColor(90, 90, 90)),
            )))
            .map_err(|e| err(&e))?;
    }
    // Faults and regressions: red verticals, named at the bottom so phase names stay legible.
    let red = RGBColor(200, 30, 30);
    for (k, e) in trace.events.iter().enumerate() {
        chart
            .draw_series(DashedLineSeries::new(
                [(e.time, FLOOR), (e.time, top * 2.0)],
                6,
                4,
                red.stroke_width(2),
            ))
            .map_err(|e| err(&e))?;
        let height = FLOOR * 3.0 * 4f64.powi(k as i32 % 3);
        chart
            .draw_series(std::iter::once(Text::new(
                e.text.clone(),
                (e.time + end * 0.004, height),
                (FONT, 15).into_font().color(&red),
            )))
            .map_err(|e| err(&e))?;
    }
    let mut legend = BTreeMap::new();
    for (i, s) in all.iter().enumerate() {
        let rgb = PALETTE[i % PALETTE.len()];
        let colour = RGBColor(rgb.0, rgb.1, rgb.2);
        for later in s.segments.iter().skip(1) {
            chart
                .draw_series(LineSeries::new(
                    later.iter().copied(),
                    colour.stroke_width(2),
                ))
                .map_err(|e| err(&e))?;
        }
        chart
            .draw_series(LineSeries::new(
                s.segments[0].iter().copied(),
                colour.stroke_width(2),
            ))
            .map_err(|e| err(&e))?
            .label(s.id.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(3))
            });
        legend.insert(s.id.clone(), hex(rgb));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerLeft)
        .label_font((FONT, 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.3))
        .draw()
        .map_err(|e| err(&e))?;
    // The chart and the area draw into `rgb` until they are dropped.
    drop((chart, root));
    write_png(path, &rgb, size).map_err(|e| err(&e))?;
    Ok(legend)
}

/// Writes an RGB picture as a PNG with the `png` crate, which MuJoCo's renderer builds anyway:
/// plotters' own file output would build the `image` crate (with JPEG and BMP) for it.
fn write_png(
    path: &Path,
    rgb: &[u8],
    (width, height): (u32, u32),
) -> Result<(), png::EncodingError> {
    let file = std::fs::File::create(path)?;
    let mut png = png::Encoder::new(std::io::BufWriter::new(file), width, height);
    png.set_color(png::ColorType::Rgb);
    png.set_depth(png::BitDepth::Eight);
    let mut writer = png.write_header()?;
    writer.write_image_data(rgb)?;
    writer.finish()
}
