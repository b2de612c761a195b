//! When a run writes what ([`Schedule`]: rows, grain rows, snapshots, ParaView frames), and the
//! ParaView frames themselves: compressed binary VTK ([`VtkOptions::binary`]) with the time in
//! each file and the units on each array, the fluid with the scene's `[output] fields`, the
//! grains with their motion and loads, the bonds with their forces and damage.

use ebullition_coupling::Simulation;
use ebullition_coupling::scene::{EdgePair, FluidField, FramePrecision, Scene};
use ebullition_io::output::vtk::{self, FrameArray, Precision, VtkOptions};
use ebullition_io::output::{Bond, Grain, OutputError, write_file};
use std::path::Path;

/// The steps at which each output is due, a pure function of the step (so a resumed run
/// knows which of the files at its checkpoint's step an uninterrupted run would have).
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Schedule {
    /// The steps of `run.snapshot_times` (PNG snapshot and frames).
    snapshots: Vec<u64>,
    /// `output.frame_every_steps`.
    every_steps: Option<u64>,
    /// `output.frame_every_s` in steps (T / Δt).
    every_s_in_steps: Option<f64>,
    /// The scene's last step.
    scene_end: u64,
    /// `run.output_interval`.
    rows: u64,
    /// `output.grains_every_steps`, else `run.output_interval`.
    grains: u64,
}

impl Schedule {
    /// The schedule of `scene` at the fluid step `dt` (s).
    pub(super) fn of(scene: &Scene, dt: f64) -> Self {
        Schedule {
            snapshots: scene
                .run
                .snapshot_times
                .iter()
                .map(|t| (t / dt).round() as u64)
                .collect(),
            every_steps: scene.output.frame_every_steps,
            every_s_in_steps: scene.output.frame_every_s.map(|t| t / dt),
            scene_end: scene.steps(),
            rows: scene.run.output_interval,
            grains: scene.output.grains_interval(&scene.run),
        }
    }

    /// Whether the PNG snapshot (with its frames) is due at `step`.
    pub(super) fn snapshot(&self, step: u64) -> bool {
        self.snapshots.contains(&step)
    }

    /// Whether ParaView frames are due at `step`: a snapshot, a multiple of
    /// `frame_every_steps`, the step nearest a multiple of `frame_every_s`, or the scene's end.
    /// The end of an invocation elsewhere is not: those frames are dropped on resume.
    pub(super) fn frame(&self, step: u64) -> bool {
        let timed = self.every_s_in_steps.is_some_and(|n| {
            // The multiple k T nearest the step, and whether it rounds to this step.
            let k = (step as f64 / n).round();
            (k * n).round() == step as f64
        });
        self.snapshot(step)
            || self.every_steps.is_some_and(|n| step.is_multiple_of(n))
            || timed
            || step == self.scene_end
    }

    /// Whether the rows of `bubbles.csv` are due at `step` (besides an invocation's end).
    pub(super) fn rows(&self, step: u64) -> bool {
        step.is_multiple_of(self.rows)
    }

    /// Whether the rows of `grains.csv` are due at `step` (besides an invocation's end).
    pub(super) fn grains(&self, step: u64) -> bool {
        step.is_multiple_of(self.grains)
    }
}

/// How the frames of one run are written (from the scene's `[output]` and environment).
#[derive(Clone, Debug)]
pub(super) struct FrameWriter {
    /// The fluid frame's fields, in order.
    fields: Vec<FluidField>,
    /// Binary, in this precision.
    precision: Precision,
    /// Periodic x and y edges (for the vorticity's differences).
    periodic: [bool; 2],
    /// ρ_f g (kg/m³ · m/s²), the domain's height H (m) and P_top (Pa), for the absolute
    /// pressure.
    hydrostatic: (f64, f64, f64),
}

impl FrameWriter {
    /// The frames `scene` asks for.
    pub(super) fn of(scene: &Scene) -> Self {
        let d = &scene.domain;
        FrameWriter {
            fields: scene.output.fields.clone(),
            precision: match scene.output.precision {
                FramePrecision::F64 => Precision::F64,
                FramePrecision::F32 => Precision::F32,
            },
            periodic: [
                d.x_edges == EdgePair::Periodic,
                d.y_edges == EdgePair::Periodic,
            ],
            hydrostatic: (
                scene.fluid.density * scene.environment.gravity,
                d.height,
                scene.environment.surface_pressure,
            ),
        }
    }

    /// Whether a fluid frame has any field.
    pub(super) fn has_fluid_fields(&self) -> bool {
        !self.fields.is_empty()
    }

    fn options(&self, t: f64) -> VtkOptions {
        VtkOptions::binary(self.precision).at(t)
    }

    /// Writes the fluid frame of `sim` (its fields `f`, already read) at `path`.
    pub(super) fn fluid(
        &self,
        path: &Path,
        sim: &Simulation,
        f: &ebullition_coupling::FluidFields,
    ) -> Result<(), OutputError> {
        let need = |x: FluidField| self.fields.contains(&x);
        let p = (need(FluidField::Pressure) || need(FluidField::PressureHydrostatic))
            .then(|| sim.dynamic_pressure(f));
        let absolute = need(FluidField::PressureHydrostatic).then(|| {
            let (rho_g, height, top) = self.hydrostatic;
            let p = p.as_ref().expect("computed above");
            (0..f.nx * f.ny)
                .map(|k| {
                    let y = ((k / f.nx) as f64 + 0.5) * f.spacing;
                    p[k] + rho_g * (height - y) + top
                })
                .collect::<Vec<f64>>()
        });
        let vorticity = need(FluidField::Vorticity).then(|| vorticity(f, self.periodic));
        let solid = need(FluidField::SolidFraction).then(|| {
            sim.solid_fraction_field()
                .unwrap_or_else(|| vec![0.0; f.nx * f.ny])
        });
        let arrays: Vec<FrameArray<'_>> = self
            .fields
            .iter()
            .map(|field| match field {
                FluidField::Density => FrameArray::scalars("density", "kg/m^3", &f.density),
                FluidField::Velocity => FrameArray::vectors("velocity", "m/s", &f.ux, &f.uy),
                FluidField::Pressure => {
                    FrameArray::scalars("pressure", "Pa", p.as_deref().expect("computed"))
                }
                FluidField::PressureHydrostatic => FrameArray::scalars(
                    "pressure_hydrostatic",
                    "Pa",
                    absolute.as_deref().expect("computed"),
                ),
                FluidField::Vorticity => {
                    FrameArray::scalars("vorticity", "1/s", vorticity.as_deref().expect("computed"))
                }
                FluidField::SolidFraction => {
                    FrameArray::scalars("solid_fraction", "1", solid.as_deref().expect("computed"))
                }
            })
            .collect();
        let bytes =
            vtk::image_vti_with(f.nx, f.ny, f.spacing, &arrays, &self.options(sim.time_s()));
        write_file(path, &bytes)
    }

    /// Writes the grains of `sim` at `path`: `radius`, `region`, `index`, then `velocity`
    /// (m/s), `spin` (rad/s), `force` (N), `torque` (N·m) and `contacts`.
    pub(super) fn grains(
        &self,
        path: &Path,
        sim: &Simulation,
        grains: &[Grain],
    ) -> Result<(), OutputError> {
        let d = sim.grain_dynamics();
        let column = |f: fn(&ebullition_coupling::readout::GrainDynamics) -> f64| -> Vec<f64> {
            d.iter().map(f).collect()
        };
        let (vx, vy, spin) = (column(|g| g.vx), column(|g| g.vy), column(|g| g.omega));
        let (fx, fy, torque) = (column(|g| g.fx), column(|g| g.fy), column(|g| g.torque));
        let contacts: Vec<i64> = d.iter().map(|g| i64::from(g.contacts)).collect();
        let extra = [
            FrameArray::vectors("velocity", "m/s", &vx, &vy),
            FrameArray::scalars("spin", "rad/s", &spin),
            FrameArray::vectors("force", "N", &fx, &fy),
            FrameArray::scalars("torque", "N*m", &torque),
            FrameArray::ints("contacts", &contacts),
        ];
        let bytes = vtk::grains_vtp_extra(grains, &extra, &self.options(sim.time_s()));
        write_file(path, &bytes)
    }

    /// Writes every bond of `sim`, intact or broken, at `path` as a line between the centres
    /// of its `grains`, with the cell arrays `normal_force` (N, compression positive),
    /// `tangential_force` (N), `damage` (0 to 1, 1 once broken) and `broken` (0 or 1; a broken
    /// bond keeps its last forces).
    pub(super) fn bonds(
        &self,
        path: &Path,
        sim: &Simulation,
        grains: &[Grain],
    ) -> Result<(), OutputError> {
        let records = sim.bond_records();
        let lines: Vec<Bond> = records
            .iter()
            .map(|b| Bond {
                a: [grains[b.i].x, grains[b.i].y],
                b: [grains[b.j].x, grains[b.j].y],
            })
            .collect();
        let normal: Vec<f64> = records.iter().map(|b| b.normal_force).collect();
        let tangential: Vec<f64> = records.iter().map(|b| b.tangential_force).collect();
        let damage: Vec<f64> = records.iter().map(|b| b.damage).collect();
        let broken: Vec<i64> = records.iter().map(|b| i64::from(b.broken)).collect();
        let extra = [
            FrameArray::scalars("normal_force", "N", &normal),
            FrameArray::scalars("tangential_force", "N", &tangential),
            FrameArray::scalars("damage", "1", &damage),
            FrameArray::ints("broken", &broken),
        ];
        let bytes = vtk::bonds_vtp_extra(&lines, &extra, &self.options(sim.time_s()));
        write_file(path, &bytes)
    }

    /// Writes the bubbles of `sim` at `path` (`radius`, `id`).
    pub(super) fn bubbles(
        &self,
        path: &Path,
        t: f64,
        bubbles: &[ebullition_io::output::Bubble],
    ) -> Result<(), OutputError> {
        write_file(path, &vtk::bubbles_vtp_with(bubbles, &self.options(t)))
    }
}

/// The vorticity ω_z = ∂u_y/∂x − ∂u_x/∂y (1/s) of the fluid fields `f`: central differences
/// inside, one-sided at the non-periodic edges, wrapped across the periodic ones.
pub(super) fn vorticity(f: &ebullition_coupling::FluidFields, periodic: [bool; 2]) -> Vec<f64> {
    let (nx, ny, h) = (f.nx, f.ny, f.spacing);
    // The neighbours (before, after) of cell k along an axis of n cells, and their distance.
    let around = |k: usize, n: usize, periodic: bool| -> (usize, usize, f64) {
        if n < 2 {
            (k, k, 1.0)
        } else if k == 0 {
            if periodic {
                (n - 1, 1, 2.0 * h)
            } else {
                (0, 1, h)
            }
        } else if k == n - 1 {
            if periodic {
                (k - 1, 0, 2.0 * h)
            } else {
                (k - 1, k, h)
            }
        } else {
            (k - 1, k + 1, 2.0 * h)
        }
    };
    let mut w = vec![0.0; nx * ny];
    for j in 0..ny {
        let (jb, ja, dy) = around(j, ny, periodic[1]);
        for i in 0..nx {
            let (ib, ia, dx) = around(i, nx, periodic[0]);
            let duy_dx = (f.uy[ia + nx * j] - f.uy[ib + nx * j]) / dx;
            let dux_dy = (f.ux[i + nx * ja] - f.ux[i + nx * jb]) / dy;
            w[i + nx * j] = duy_dx - dux_dy;
        }
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fields(
        nx: usize,
        ny: usize,
        u: impl Fn(f64, f64) -> (f64, f64),
    ) -> ebullition_coupling::FluidFields {
        let h = 0.5;
        let mut f = ebullition_coupling::FluidFields {
            nx,
            ny,
            spacing: h,
            density: vec![1000.0; nx * ny],
            ux: vec![0.0; nx * ny],
            uy: vec![0.0; nx * ny],
        };
        for j in 0..ny {
            for i in 0..nx {
                let (a, b) = u((i as f64 + 0.5) * h, (j as f64 + 0.5) * h);
                f.ux[i + nx * j] = a;
                f.uy[i + nx * j] = b;
            }
        }
        f
    }

    #[test]
    fn a_rigid_rotation_has_twice_its_rate_as_vorticity_everywhere() {
        // u = Ω (−y, x): ω_z = 2Ω, exact for central and one-sided differences of a linear field.
        let f = fields(5, 4, |x, y| (-3.0 * y, 3.0 * x));
        for w in vorticity(&f, [false, false]) {
            assert!((w - 6.0).abs() < 1e-12, "{w}");
        }
        // A periodic shear flow u_x = sin(2π y / H) wraps across the edge.
        let ny = 16;
        let height = ny as f64 * 0.5;
        let f = fields(3, ny, |_, y| {
            ((2.0 * std::f64::consts::PI * y / height).sin(), 0.0)
        });
        let w = vorticity(&f, [true, true]);
        let k = 2.0 * std::f64::consts::PI / height;
        for j in [0, ny - 1] {
            let y = (j as f64 + 0.5) * 0.5;
            let exact = -k * (k * y).cos();
            assert!(
                (w[1 + 3 * j] - exact).abs() < 0.05 * k,
                "{j}: {} {exact}",
                w[1 + 3 * j]
            );
        }
    }

    #[test]
    fn frames_are_due_at_snapshots_multiples_times_and_the_scene_end() {
        let mut scene = ebullition_io::scene::load("tube-fast").unwrap();
        scene.run.snapshot_times = vec![0.0];
        scene.output.frame_every_steps = Some(1000);
        let dt = scene.dt();
        scene.output.frame_every_s = Some(2.5 * dt);
        let s = Schedule::of(&scene, dt);
        let due: Vec<u64> = (0..12).filter(|&k| s.frame(k)).collect();
        // 2.5 Δt: 0, 2.5 → 3 (round half away from zero), 5, 7.5 → 8, 10.
        assert_eq!(due, [0, 3, 5, 8, 10]);
        assert!(s.frame(2000) && s.frame(scene.steps()) && !s.frame(2001));
        assert!(s.snapshot(0) && !s.snapshot(5));
        assert!(s.rows(0) && s.rows(scene.run.output_interval) && !s.rows(1));
        scene.output.grains_every_steps = Some(7);
        assert!(Schedule::of(&scene, dt).grains(14));
    }
}
