//! The open outputs of one invocation of `run`: the CSV series (`bubbles.csv`, `grains.csv`,
//! `bonds_broken.csv`), the snapshots, the ParaView frames and their `.pvd` series, opened
//! fresh or continued after a checkpoint, and written as the [`Schedule`] says.
//!
//! Each output remembers the last step it was written at, so that the end of an invocation
//! (the end of the run, of `--steps` or `--until`, or a signal) writes the rows and the frame of
//! that step exactly when they are not already there ([`Outputs::end`]). On resume, what an
//! earlier invocation wrote only because it ended at the checkpoint's step (rows not at the
//! interval, frames not on the schedule) is dropped first ([`Outputs::open`]), so a run made in
//! chunks leaves the files of one run.

use super::files::{remove_frames_after, remove_unscheduled_frames_at};
use super::frames::{FrameWriter, Schedule};
use ebullition_coupling::Simulation;
use ebullition_io::output::csv::{self as csv_out, BrokenBondRow, BubbleRow, CsvWriter, GrainRow};
use ebullition_io::output::vtk::PvdSeries;
use ebullition_io::output::{self, frame_file_name, snapshot};
use ebullition_io::scene::Scene;
use ebullition_io::state;
use std::path::{Path, PathBuf};

/// What is due after a step.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Due {
    /// The bubble rows.
    pub rows: bool,
    /// The grain rows.
    pub grains: bool,
    /// The PNG snapshot (and the frames).
    pub snapshot: bool,
    /// The ParaView frames.
    pub frame: bool,
}

impl Due {
    /// What the schedule asks for at `step`.
    pub(super) fn at(schedule: &Schedule, step: u64) -> Self {
        Due {
            rows: schedule.rows(step),
            grains: schedule.grains(step),
            snapshot: schedule.snapshot(step),
            frame: schedule.frame(step),
        }
    }
}

/// The open outputs of one run.
pub(super) struct Outputs {
    dir: PathBuf,
    /// The domain's width and height (m).
    domain: (f64, f64),
    bubbles: Option<CsvWriter<BubbleRow>>,
    grains: Option<CsvWriter<GrainRow>>,
    bonds: Option<CsvWriter<BrokenBondRow>>,
    breakages_written: usize,
    series: Vec<(&'static str, PvdSeries)>,
    rows: Vec<BubbleRow>,
    frames: FrameWriter,
    /// The snapshots' colour range of |u| (m/s), the same for every frame
    /// (`output.snapshot_speed_max`, or twice the scene's velocity scale); `None`: each
    /// frame's own.
    speed_range: Option<(f64, f64)>,
    /// The last steps whose bubble rows, grain rows and frames are in the files.
    rows_at: Option<u64>,
    grains_at: Option<u64>,
    frame_at: Option<u64>,
}

/// An output error with the exit code it means: 1 when a file cannot be written, 2 when a file
/// of the folder being resumed cannot be read as a run's.
fn coded(e: output::OutputError) -> (String, i32) {
    let code = match e {
        output::OutputError::Io { .. } | output::OutputError::Png { .. } => 1,
        _ => 2,
    };
    (e.to_string(), code)
}

impl Outputs {
    /// Opens the outputs: fresh files, or (`resume`) the folder's series continued after the
    /// simulation's current step.
    ///
    /// On resume, `bubbles.csv` and `grains.csv` keep their rows up to the checkpoint's step,
    /// less those of that step when it is not a multiple of their interval, and the frames of
    /// that step go unless the schedule has them: they were written only because the earlier
    /// invocation ended there, and an uninterrupted run has none.
    pub(super) fn open(
        dir: &Path,
        sim: &Simulation,
        scene: &Scene,
        schedule: &Schedule,
        resume: bool,
    ) -> Result<Self, (String, i32)> {
        let step = sim.step_count();
        if resume {
            remove_frames_after(dir, step).map_err(|e| (e, 1))?;
            if !schedule.frame(step) {
                remove_unscheduled_frames_at(dir, step).map_err(|e| (e, 1))?;
            }
        }
        fn csv<R: csv_out::CsvRow>(
            path: &Path,
            resume_at: Option<u64>,
        ) -> Result<CsvWriter<R>, output::OutputError> {
            match resume_at {
                Some(step) => CsvWriter::resume(path, step),
                None => CsvWriter::create(path),
            }
        }
        // The last step of rows kept on resume: this one if due here, else the one before.
        let kept = |due: bool| resume.then(|| if due { step } else { step - 1 });
        let c = sim.composition();
        let (bubbles, rows) = if c.bubbles > 0 {
            let w = csv(&dir.join("bubbles.csv"), kept(schedule.rows(step))).map_err(coded)?;
            let rows = match resume {
                true => csv_out::read_rows(w.path()).map_err(coded)?,
                false => Vec::new(),
            };
            (Some(w), rows)
        } else {
            (None, Vec::new())
        };
        let grains = match c.grains > 0 {
            true => Some(csv(&dir.join("grains.csv"), kept(schedule.grains(step))).map_err(coded)?),
            false => None,
        };
        let has_bonds = c.bonds > 0;
        let bonds = match has_bonds {
            true => {
                Some(csv(&dir.join("bonds_broken.csv"), resume.then_some(step)).map_err(coded)?)
            }
            false => None,
        };
        let frames = FrameWriter::of(scene);
        let mut names = Vec::new();
        if c.lattice.is_some() && frames.has_fluid_fields() {
            names.push("fluid");
        }
        if c.grains > 0 {
            names.push("grains");
        }
        if has_bonds {
            names.push("bonds");
        }
        if c.bubbles > 0 {
            names.push("bubbles");
        }
        let mut series = Vec::new();
        for name in names {
            let path = dir.join(format!("{name}.pvd"));
            let s = if resume {
                let mut s = PvdSeries::load(&path).map_err(coded)?;
                s.retain_until(sim.time_s());
                s.retain_existing();
                s.write().map_err(coded)?;
                s
            } else {
                PvdSeries::new(&path)
            };
            series.push((name, s));
        }
        let kept_at = |due: bool| (resume && due).then_some(step);
        Ok(Outputs {
            dir: dir.to_path_buf(),
            domain: (scene.domain.width, scene.domain.height),
            bubbles,
            grains,
            bonds,
            breakages_written: sim.breakage_count(),
            series,
            rows,
            frames,
            speed_range: speed_range(scene),
            rows_at: kept_at(schedule.rows(step)),
            grains_at: kept_at(schedule.grains(step)),
            frame_at: kept_at(schedule.frame(step)),
        })
    }

    /// Writes what is due after a step: bubble rows, grain rows, new bond breakages (always),
    /// the snapshot and the ParaView frames (with a snapshot, or alone).
    pub(super) fn record(&mut self, sim: &Simulation, due: Due) -> Result<(), String> {
        let e = |e: output::OutputError| e.to_string();
        let step = sim.step_count();
        if due.rows
            && let Some(w) = &mut self.bubbles
        {
            let rows = state::bubble_rows(sim);
            w.write_rows(&rows).map_err(e)?;
            self.rows.extend(rows);
            self.rows_at = Some(step);
        }
        if due.grains
            && let Some(w) = &mut self.grains
        {
            let rows = state::grain_rows(sim);
            w.write_rows(&rows).map_err(e)?;
            self.grains_at = Some(step);
        }
        // Breakages are rare: count them (cheap) before building the records (a copy of all).
        let broken = sim.breakage_count();
        if let Some(w) = self
            .bonds
            .as_mut()
            .filter(|_| broken > self.breakages_written)
        {
            let new = state::broken_bond_rows(sim, self.breakages_written);
            w.write_rows(&new).map_err(e)?;
            self.breakages_written += new.len();
        }
        if due.snapshot || due.frame {
            self.frames(sim, due.snapshot).map_err(e)?;
            self.frame_at = Some(step);
        }
        Ok(())
    }

    /// Writes, at the end of an invocation, the rows and the frame of its last step that are
    /// not yet written (the final frame: always one at the end).
    pub(super) fn end(&mut self, sim: &Simulation) -> Result<(), String> {
        let step = Some(sim.step_count());
        let due = Due {
            rows: self.rows_at != step,
            grains: self.grains_at != step,
            snapshot: false,
            frame: self.frame_at != step,
        };
        self.record(sim, due)
    }

    /// Writes the ParaView frames of every series, and before them the PNG snapshot when
    /// `png`.
    fn frames(&mut self, sim: &Simulation, png: bool) -> Result<(), output::OutputError> {
        let (t, step) = (sim.time_s(), sim.step_count());
        let (grains, bonds, bubbles) = output::bodies_of(sim);
        let fluid = sim.fluid_fields();
        if png {
            let speed = fluid.as_ref().map(|f| f.speed());
            let (nx, ny, h) = match &fluid {
                Some(f) => (f.nx, f.ny, f.spacing),
                None => domain_raster(self.domain),
            };
            let snap = snapshot::Snapshot {
                nx,
                ny,
                h,
                speed: speed.as_deref(),
                grains: &grains,
                bonds: &bonds,
                bubbles: &bubbles,
                t,
            };
            snapshot::write_snapshot_with_range(
                &self.dir.join(frame_file_name("snapshot", step, "png")),
                &snap,
                self.speed_range,
            )?;
        }
        for (name, series) in &mut self.series {
            let file = match *name {
                "fluid" => frame_file_name("fluid", step, "vti"),
                other => frame_file_name(other, step, "vtp"),
            };
            let path = self.dir.join(&file);
            match *name {
                "fluid" => {
                    let f = fluid
                        .as_ref()
                        .expect("a fluid series exists only with a fluid");
                    self.frames.fluid(&path, sim, f)?
                }
                "grains" => self.frames.grains(&path, sim, &grains)?,
                "bonds" => self.frames.bonds(&path, sim, &grains)?,
                _ => self.frames.bubbles(&path, t, &bubbles)?,
            }
            series.add(t, &file)?;
        }
        Ok(())
    }

    /// Writes the plots of the bubble series (when there are bubbles).
    pub(super) fn finish(&self) -> Result<(), String> {
        if self.bubbles.is_none() || self.rows.is_empty() {
            return Ok(());
        }
        output::plot::write_bubble_plots(&self.dir, &self.rows)
            .map(|_| ())
            .map_err(|e| e.to_string())
    }
}

/// A raster for snapshots of a scene without a lattice: the domain at 500 px on its long side.
fn domain_raster((w, h): (f64, f64)) -> (usize, usize, f64) {
    let cell = w.max(h) / 500.0;
    (
        (w / cell).round() as usize,
        (h / cell).round() as usize,
        cell,
    )
}

/// The snapshots' colour range: `output.snapshot_speed_max`, else twice the scene's velocity
/// scale (wakes and the fluid a driven bubble pushes run faster than the scale itself; faster
/// cells saturate), else `None` (each frame's own range) where the scene has no velocity scale.
fn speed_range(scene: &Scene) -> Option<(f64, f64)> {
    let top = scene.output.snapshot_speed_max.or_else(|| {
        let u = ebullition_coupling::derived::velocity_scale(scene);
        (u > 0.0).then_some(2.0 * u)
    })?;
    Some((0.0, top))
}
