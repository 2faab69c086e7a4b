//! Plots of the sweeps, each written next to its command's output: E2's invariance and
//! differential-consistency errors per form against their thresholds, the lock ablation's
//! terminal progress error per trial, Table V's verdict per family and seed. Text uses the
//! font compiled into the binary (epaint's Ubuntu Light through plotters' `ab_glyph`).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::e2::invariance::InvarianceRow;

const FONT: &str = "sans-serif";
const BLUE: RGBColor = RGBColor(31, 119, 180);
const ORANGE: RGBColor = RGBColor(255, 127, 14);
// Only the closed-loop plots (feature `mujoco`) use these two.
#[cfg_attr(not(feature = "mujoco"), allow(dead_code))]
const GREEN: RGBColor = RGBColor(44, 160, 44);
#[cfg_attr(not(feature = "mujoco"), allow(dead_code))]
const RED: RGBColor = RGBColor(214, 39, 40);

/// Registers the shipped font (once per process); the error
/// says why text cannot be drawn.
fn register_font() -> Result<(), String> {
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

fn text(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// An RGB picture drawn in memory, then written as a PNG: plotters' own file output would
/// build the `image` crate, with its JPEG and BMP codecs, for what the `png` crate, which
/// MuJoCo's renderer builds anyway, does.
struct Picture {
    size: (u32, u32),
    rgb: Vec<u8>,
}

impl Picture {
    fn new(size: (u32, u32)) -> Picture {
        Picture {
            size,
            rgb: vec![0; 3 * size.0 as usize * size.1 as usize],
        }
    }

    /// The area to draw on, white, with the shipped font registered.
    fn area(&mut self) -> Result<DrawingArea<BitMapBackend<'_>, Shift>, String> {
        register_font()?;
        let root = BitMapBackend::with_buffer(&mut self.rgb, self.size).into_drawing_area();
        root.fill(&WHITE).map_err(text)?;
        Ok(root)
    }

    /// Writes the picture; the area and any chart on it, which draw into it, are dropped first.
    fn save(&self, path: &Path) -> Result<(), String> {
        let file = std::fs::File::create(path).map_err(text)?;
        let mut png = png::Encoder::new(std::io::BufWriter::new(file), self.size.0, self.size.1);
        png.set_color(png::ColorType::Rgb);
        png.set_depth(png::BitDepth::Eight);
        let mut writer = png.write_header().map_err(text)?;
        writer.write_image_data(&self.rgb).map_err(text)?;
        writer.finish().map_err(text)
    }
}

/// Values at or below this are drawn at it: structural zeros on a log scale.
const FLOOR: f64 = 1e-18;

/// E2 invariance: per form, I_max and E_FD,max on a log scale, with the thresholds
/// (I ≤ 1e-8, E ≤ 1e-6) as dashed lines; structural zeros sit on the left edge.
pub fn invariance(rows: &[InvarianceRow], path: &Path) -> Result<(), String> {
    let n = rows.len().max(1);
    let mut picture = Picture::new((1100, 140 + 34 * n as u32));
    let root = picture.area()?;
    let top = rows
        .iter()
        .flat_map(|r| [r.i_max, r.e_fd_max])
        .fold(1e-4f64, f64::max);
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "E2: invariance I_max and differential consistency E_FD,max per form",
            (FONT, 22),
        )
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(190)
        .build_cartesian_2d((FLOOR..top * 10.0).log_scale(), -0.5..n as f64 - 0.5)
        .map_err(text)?;
    let names: Vec<String> = rows.iter().map(|r| r.form.clone()).collect();
    chart
        .configure_mesh()
        .y_labels(n)
        .y_label_formatter(&|y| {
            let k = y.round();
            if (y - k).abs() < 1e-6 && k >= 0.0 {
                names.get(k as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        })
        .x_desc("error (dimensionless, log scale; structural zeros at the left edge)")
        .x_label_formatter(&|v| format!("{v:.0e}"))
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 16))
        .draw()
        .map_err(text)?;
    let i_max: fn(&InvarianceRow) -> f64 = |r| r.i_max;
    let e_fd_max: fn(&InvarianceRow) -> f64 = |r| r.e_fd_max;
    for (value, colour, label, offset) in [
        (i_max, BLUE, "I_max", 0.12),
        (e_fd_max, ORANGE, "E_FD,max", -0.12),
    ] {
        chart
            .draw_series(rows.iter().enumerate().map(|(k, r)| {
                Circle::new((value(r).max(FLOOR), k as f64 + offset), 6, colour.filled())
            }))
            .map_err(text)?
            .label(label)
            .legend(move |(x, y)| Circle::new((x + 10, y), 6, colour.filled()));
    }
    for (threshold, colour, label) in [
        (1e-8, BLUE, "I threshold 1e-8"),
        (1e-6, ORANGE, "E threshold 1e-6"),
    ] {
        chart
            .draw_series(DashedLineSeries::new(
                [(threshold, -0.5), (threshold, n as f64 - 0.5)],
                8,
                6,
                colour.stroke_width(2),
            ))
            .map_err(text)?
            .label(label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
    }
    legend(&mut chart)?;
    drop((chart, root));
    picture.save(path)
}

fn legend<'a, X: Ranged, Y: Ranged>(
    chart: &mut ChartContext<'a, BitMapBackend<'a>, Cartesian2d<X, Y>>,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font((FONT, 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.3))
        .draw()
        .map_err(text)
}

#[cfg(feature = "mujoco")]
pub use self::closed_loop::{ablation, reuse};

#[cfg(feature = "mujoco")]
mod closed_loop {
    use super::*;
    use crate::ablation::{CompositionRow, Condition};
    use crate::reuse::Row;

    /// The lock ablation: each trial's terminal progress error (mm, log scale) by composition,
    /// relation condition and lock condition side by side.
    pub fn ablation(rows: &[CompositionRow], path: &Path) -> Result<(), String> {
        let mut picture = Picture::new((1280, 640));
        let root = picture.area()?;
        let n = rows.len().max(1);
        let errors = rows
            .iter()
            .flat_map(|r| r.trials.iter().map(|t| t.progress_error));
        let top = errors.clone().fold(1.0f64, f64::max);
        let bottom = errors.fold(top, f64::min).clamp(1e-3, 0.1);
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "Coordinate-lock ablation: terminal progress error per trial",
                (FONT, 22),
            )
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(80)
            .build_cartesian_2d(-0.5..n as f64 - 0.5, (bottom * 0.5..top * 3.0).log_scale())
            .map_err(text)?;
        let names: Vec<String> = rows.iter().map(|r| r.name.clone()).collect();
        chart
            .configure_mesh()
            .x_labels(n)
            .x_label_formatter(&|x| {
                let k = x.round();
                if (x - k).abs() < 1e-6 && k >= 0.0 {
                    names.get(k as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            })
            .y_desc("terminal progress error (mm, log scale; ≤ 0.001 mm at the floor)")
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 16))
            .draw()
            .map_err(text)?;
        for (condition, colour, label, offset) in [
            (Condition::Relation, BLUE, "relation (as written)", -0.15),
            (Condition::Lock, RED, "lock (a free coordinate fixed)", 0.15),
        ] {
            let points: Vec<(f64, f64)> = rows
                .iter()
                .enumerate()
                .flat_map(|(k, r)| {
                    let m = r.trials.len().max(1) as f64;
                    r.trials
                        .iter()
                        .filter(|t| t.condition == condition && t.error.is_none())
                        .enumerate()
                        .map(move |(j, t)| {
                            (
                                k as f64 + offset + (j as f64 / m - 0.25) * 0.1,
                                t.progress_error,
                            )
                        })
                })
                .collect();
            chart
                .draw_series(points.iter().map(|p| Circle::new(*p, 6, colour.filled())))
                .map_err(text)?
                .label(label)
                .legend(move |(x, y)| Circle::new((x + 10, y), 6, colour.filled()));
        }
        legend(&mut chart)?;
        drop((chart, root));
        picture.save(path)
    }

    /// Table V: one cell per family and seed, green when the verdict is success.
    pub fn reuse(rows: &[Row], path: &Path) -> Result<(), String> {
        let seeds = rows
            .iter()
            .map(|r| r.outcomes.len())
            .max()
            .unwrap_or(1)
            .max(1);
        let mut picture = Picture::new((300 + 56 * seeds as u32, 130 + 44 * rows.len() as u32));
        let root = picture.area()?;
        let mut chart = ChartBuilder::on(&root)
            .caption("Table V: verdict per family and seed", (FONT, 22))
            .margin(16)
            .x_label_area_size(44)
            .y_label_area_size(220)
            .build_cartesian_2d(
                // A segmented range includes its end: one segment per seed and per family.
                (0..seeds - 1).into_segmented(),
                (0..rows.len().max(1) - 1).into_segmented(),
            )
            .map_err(text)?;
        let labels: Vec<String> = rows
            .iter()
            .map(|r| format!("{} {}/{}", r.family, r.successes, r.seeds))
            .collect();
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(seeds)
            .y_labels(rows.len())
            .x_desc("seed (green: success, red: failure)")
            .x_label_formatter(&|s| match s {
                SegmentValue::CenterOf(s) => s.to_string(),
                _ => String::new(),
            })
            .y_label_formatter(&|k| match k {
                SegmentValue::CenterOf(k) => labels.get(*k).cloned().unwrap_or_default(),
                _ => String::new(),
            })
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 15))
            .draw()
            .map_err(text)?;
        let plotting = chart.plotting_area();
        for (k, r) in rows.iter().enumerate() {
            for (j, o) in r.outcomes.iter().enumerate() {
                let colour = if o.success { GREEN } else { RED };
                let (x0, y0) =
                    plotting.map_coordinate(&(SegmentValue::Exact(j), SegmentValue::Exact(k)));
                let (x1, y1) = plotting
                    .map_coordinate(&(SegmentValue::Exact(j + 1), SegmentValue::Exact(k + 1)));
                // Drawn in pixels, two short of each edge, so the cells stay apart.
                root.draw(&Rectangle::new(
                    [
                        (x0.min(x1) + 2, y0.min(y1) + 2),
                        (x0.max(x1) - 2, y0.max(y1) - 2),
                    ],
                    colour.mix(0.85).filled(),
                ))
                .map_err(text)?;
            }
        }
        drop((chart, root));
        picture.save(path)
    }
}

/// Stress: success rate with its Wilson 95 % interval against the fault's magnitude, one
/// line per family and fault kind; conditions without a magnitude are drawn side by side.
#[cfg(feature = "mujoco")]
pub fn stress(rows: &[crate::stress::Row], path: &Path) -> Result<(), String> {
    let mut picture = Picture::new((1100, 620));
    let root = picture.area()?;
    let swept = rows.iter().all(|r| r.condition.magnitude.is_some());
    let x = |i: usize, r: &crate::stress::Row| {
        if swept {
            r.condition.magnitude.unwrap_or(0.0)
        } else {
            i as f64
        }
    };
    let xs: Vec<f64> = rows.iter().enumerate().map(|(i, r)| x(i, r)).collect();
    let (lo, hi) = xs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let pad = ((hi - lo) * 0.05).max(0.5);
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Stress: success rate (Wilson 95 % interval) under faults",
            (FONT, 22),
        )
        .margin(16)
        .x_label_area_size(56)
        .y_label_area_size(64)
        .build_cartesian_2d((lo - pad)..(hi + pad), -0.02f64..1.02)
        .map_err(text)?;
    let labels: Vec<String> = rows
        .iter()
        .map(|r| format!("{}: {}", r.condition.family, r.condition.fault))
        .collect();
    let label = |v: &f64| {
        let k = v.round();
        if (v - k).abs() < 1e-6 && k >= 0.0 {
            labels.get(k as usize).cloned().unwrap_or_default()
        } else {
            String::new()
        }
    };
    let mut mesh = chart.configure_mesh();
    mesh.y_desc("success rate")
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17));
    if swept {
        mesh.x_desc(
            "fault magnitude (N for push, m for nudge, mm for noise, factor for mass/friction)",
        );
    } else {
        mesh.x_labels(rows.len().max(1)).x_label_formatter(&label);
    }
    mesh.draw().map_err(text)?;
    let palette = [BLUE, ORANGE, GREEN, RED];
    let mut groups: Vec<(String, Vec<usize>)> = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        let kind = r.condition.fault.split([':', '@']).next().unwrap_or("");
        let key = format!("{} {kind}", r.condition.family);
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, members)) => members.push(i),
            None => groups.push((key, vec![i])),
        }
    }
    for (g, (key, members)) in groups.iter().enumerate() {
        let colour = palette[g % palette.len()];
        let points: Vec<(f64, f64)> = members.iter().map(|&i| (xs[i], rows[i].rate)).collect();
        if swept {
            chart
                .draw_series(LineSeries::new(
                    points.iter().copied(),
                    colour.stroke_width(2),
                ))
                .map_err(text)?
                .label(key.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(3))
                });
        }
        chart
            .draw_series(members.iter().map(|&i| {
                let [a, b] = rows[i].wilson;
                ErrorBar::new_vertical(xs[i], a, rows[i].rate, b, colour.filled(), 8)
            }))
            .map_err(text)?;
        chart
            .draw_series(points.iter().map(|&p| Circle::new(p, 4, colour.filled())))
            .map_err(text)?;
    }
    if swept {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerLeft)
            .label_font((FONT, 15))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.3))
            .draw()
            .map_err(text)?;
    }
    drop((chart, root));
    picture.save(path)
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_invariance_plot_is_drawn_with_the_compiled_in_font() {
        let forms = [relations::registry::form("line_coincidence").unwrap()];
        let rows = crate::e2::invariance::run(&forms, 1, 2);
        let path = std::env::temp_dir().join(format!("taskmap-e2-plot-{}.png", std::process::id()));
        super::invariance(&rows, &path).unwrap();
        assert!(std::fs::metadata(&path).unwrap().len() > 10_000);
        std::fs::remove_file(&path).ok();
    }
}
