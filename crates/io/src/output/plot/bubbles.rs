//! The plots of the bubbles' history that `ebullition run` writes from `bubbles.csv`.

use super::{Axis, Plot, Series};
use crate::output::OutputError;
use crate::output::csv::BubbleRow;
use std::path::{Path, PathBuf};

/// The plots of the bubbles' history (paper Figs. 4–7), each with the file name `run` gives
/// its PNG: `bubble_x.png`, `bubble_y.png`, `bubble_vx.png`, `bubble_radius.png`,
/// `bubble_fy_hydro.png` (the SVG beside each has the same stem,
/// [`raster::svg_path`](crate::output::raster::svg_path)). One curve per bubble id, in id
/// order; rows may come in any order of ids but in time order per bubble (as `bubbles.csv` has
/// them).
pub fn bubble_plots(rows: &[BubbleRow]) -> Vec<(&'static str, Plot)> {
    let mut ids: Vec<u64> = rows.iter().map(|r| r.id).collect();
    ids.sort_unstable();
    ids.dedup();
    quantities_over_time(rows, &ids, &BUBBLE_QUANTITIES)
}

/// One quantity of `bubbles.csv` to plot: file name, title, axis name and unit, the column.
struct Quantity {
    file: &'static str,
    title: &'static str,
    name: &'static str,
    unit: &'static str,
    value: fn(&BubbleRow) -> f64,
}

/// The bubble plots of issue 7 (paper Figs. 4–7, 9–12, 14–17).
const BUBBLE_QUANTITIES: [Quantity; 5] = [
    Quantity {
        file: "bubble_x.png",
        title: "Bubble position x",
        name: "x",
        unit: "m",
        value: |r| r.x,
    },
    Quantity {
        file: "bubble_y.png",
        title: "Bubble position y",
        name: "y",
        unit: "m",
        value: |r| r.y,
    },
    Quantity {
        file: "bubble_vx.png",
        title: "Bubble velocity vₓ",
        name: "vₓ",
        unit: "m/s",
        value: |r| r.vx,
    },
    Quantity {
        file: "bubble_radius.png",
        title: "Bubble radius R",
        name: "R",
        unit: "m",
        value: |r| r.radius,
    },
    Quantity {
        file: "bubble_fy_hydro.png",
        title: "Vertical hydrodynamic force on the bubble",
        name: "Fy",
        unit: "N",
        value: |r| r.fy_hydro,
    },
];

/// One plot per quantity, one series per id.
fn quantities_over_time(
    rows: &[BubbleRow],
    ids: &[u64],
    quantities: &[Quantity],
) -> Vec<(&'static str, Plot)> {
    quantities
        .iter()
        .map(|q| {
            let series = ids
                .iter()
                .map(|&id| Series {
                    label: format!("bubble {id}"),
                    points: rows
                        .iter()
                        .filter(|r| r.id == id)
                        .map(|r| (r.t, (q.value)(r)))
                        .collect(),
                })
                .collect();
            let plot = Plot {
                title: q.title.to_string(),
                x: Axis::fixed("t", "s"),
                y: Axis::new(q.name, q.unit),
                series,
            };
            (q.file, plot)
        })
        .collect()
}

/// Writes [`bubble_plots`] into `dir` (created if needed), each as PNG with the SVG beside it,
/// and returns the paths of the PNG files.
pub fn write_bubble_plots(dir: &Path, rows: &[BubbleRow]) -> Result<Vec<PathBuf>, OutputError> {
    bubble_plots(rows)
        .into_iter()
        .map(|(file, plot)| {
            let path = dir.join(file);
            plot.write(&path).map(|()| path)
        })
        .collect()
}
