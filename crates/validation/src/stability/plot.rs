//! The stability map's plot (`stability.png`): one panel per axis, one line of squares per row,
//! the values in increasing order from left to right; green ran stable, orange ran but lost more
//! than half its bonds, red diverged (a letter names what failed: F the fluid, G a grain, S the
//! skeleton, B the bubble), grey was refused.

use super::{MapAxis, PointResult, StabilityMap, Verdict};
use ebullition_io::output::font::FAMILY;
use ebullition_io::output::plot::format_sig;
use ebullition_io::output::raster::plotters::prelude::*;
use ebullition_io::output::raster::plotters::style::text_anchor::{HPos, Pos, VPos};
use ebullition_io::output::raster::{self, Canvas, Rgb, colour, drawing_error};

/// Width of the plot (px).
pub const WIDTH: u32 = 900;
/// Side of a square (px).
const CELL: i32 = 40;
/// Left margin for the row names (px).
const LEFT: i32 = 170;

const GREEN: Rgb = [92, 170, 92];
const ORANGE: Rgb = [235, 160, 60];
const RED: Rgb = [205, 60, 60];
const GREY: Rgb = [185, 185, 185];

/// The letter drawn in a diverged point's square.
fn letter(p: &PointResult) -> &'static str {
    match p.cause.unwrap_or("") {
        c if c.starts_with("fluid") => "F",
        c if c.starts_with("grain") => "G",
        "skeleton-overlap" => "S",
        c if c.starts_with("bubble") => "B",
        c if c.starts_with("disk") => "D",
        _ => "?",
    }
}

/// The panels: per axis, its values in order and its rows in plan order.
fn panels(map: &StabilityMap) -> Vec<(MapAxis, Vec<f64>, Vec<&'static str>)> {
    [
        MapAxis::TauMinusHalf,
        MapAxis::TauFixedViscosity,
        MapAxis::DensityRatio,
        MapAxis::ContactPeriod,
    ]
    .into_iter()
    .filter_map(|axis| {
        let pts: Vec<&PointResult> = map.points.iter().filter(|p| p.axis == axis).collect();
        if pts.is_empty() {
            return None;
        }
        let mut values: Vec<f64> = pts.iter().map(|p| p.value).collect();
        values.sort_by(f64::total_cmp);
        values.dedup();
        let mut rows = Vec::new();
        for p in pts {
            if !rows.contains(&p.row) {
                rows.push(p.row);
            }
        }
        Some((axis, values, rows))
    })
    .collect()
}

/// The map drawn as a PNG canvas.
pub fn map_plot(map: &StabilityMap) -> Canvas {
    let panels = panels(map);
    let panel_h = |rows: usize| 50 + CELL * rows as i32 + 30;
    let height = 60 + panels.iter().map(|(_, _, r)| panel_h(r.len())).sum::<i32>() + 30;
    raster::render_png(WIDTH, height as u32, |root| {
        let d = |r: Result<(), DrawingAreaErrorKind<_>>| r.map_err(drawing_error);
        let font = |size: f64, h: HPos| {
            (FAMILY, size)
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(h, VPos::Center))
        };
        d(root.draw_text(
            &format!(
                "Stability map of `{}`: {} steps a point, Δt = {} s",
                map.scene,
                map.steps,
                format_sig(map.dt_s, 3)
            ),
            &font(19.0, HPos::Center),
            (WIDTH as i32 / 2, 22),
        ))?;
        let mut y0 = 60;
        for (axis, values, rows) in &panels {
            d(root.draw_text(axis.label(), &font(16.0, HPos::Left), (10, y0 + 15)))?;
            let top = y0 + 40;
            for (k, row) in rows.iter().enumerate() {
                let y = top + CELL * k as i32;
                d(root.draw_text(row, &font(14.0, HPos::Right), (LEFT - 10, y + CELL / 2)))?;
                for (c, v) in values.iter().enumerate() {
                    let x = LEFT + CELL * c as i32;
                    let Some(p) = map
                        .points
                        .iter()
                        .find(|p| p.axis == *axis && p.row == *row && p.value == *v)
                    else {
                        continue;
                    };
                    let fill = match p.verdict {
                        Verdict::Stable => GREEN,
                        Verdict::BondsLost => ORANGE,
                        Verdict::Diverged => RED,
                        Verdict::Refused => GREY,
                    };
                    d(root.draw(&Rectangle::new(
                        [(x + 2, y + 2), (x + CELL - 2, y + CELL - 2)],
                        colour(fill).filled(),
                    )))?;
                    if p.verdict == Verdict::Diverged {
                        d(root.draw_text(
                            letter(p),
                            &font(16.0, HPos::Center),
                            (x + CELL / 2, y + CELL / 2),
                        ))?;
                    }
                }
            }
            let below = top + CELL * rows.len() as i32 + 12;
            for (c, v) in values.iter().enumerate() {
                d(root.draw_text(
                    &format_sig(*v, 3),
                    &font(11.0, HPos::Center),
                    (LEFT + CELL * c as i32 + CELL / 2, below),
                ))?;
            }
            y0 += panel_h(rows.len());
        }
        d(root.draw_text(
            "green: stable · orange: ran, lost > ½ its bonds · red: diverged (F fluid, G grain, S skeleton, B bubble) · grey: refused",
            &font(12.0, HPos::Left),
            (10, y0 + 10),
        ))
    })
    .expect("drawing the stability map in memory")
}
