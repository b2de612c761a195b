//! `ebullition check`: the quantities a scene implies and the verdicts on them, before any cost
//! is paid. Nothing here builds a solver; every problem a crate would reject is a finding.
//!
//! Finding codes are an interface (scripts read them): `viscosity-mismatch`, `tau-near-half`,
//! `mach-high`, `marker-spacing`, `grain-underresolved`, `light-body`, `dem-substeps`,
//! `dem-unstable`, `overlap`, `outside-domain`, `pore-sealed`, `capillary-negligible`,
//! `hydrostatic-compressibility`, `packing-infeasible`, `fluid-softer-than-bonds`,
//! `fluid-softer-than-skeleton`, `contact-period-unresolved`, `collision-unstable`,
//! `odd-rates-loose`, `outflow-not-hydrostatic`, `step-slow`, `memory-exceeds` ([`resources`]), `build-failed`, `diverges-early`,
//! `trial-short` ([`trial`]).
//!
//! [`check`] judges the scene alone. The commands add what depends on the machine and on a
//! build: [`resources::memory_finding`] against the machine's limits, and the [`trial`], which
//! builds the scene as `run` would and steps it.

mod fluid;
pub mod resources;
mod stability;
pub mod trial;

use super::{GrainCoupling, Scene};
use ebullition_coupling::derived::{Derived, derived};
use serde::Serialize;
use serde_json::{Map, Value};
use std::f64::consts::PI;

/// How serious a finding is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    /// Worth knowing; nothing to fix.
    Info,
    /// Runs, but the result may be poor: read the message.
    Warning,
    /// `run` refuses the scene (unless `--force`).
    Error,
}

/// One verdict on a scene.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Finding {
    /// How serious it is.
    pub severity: Severity,
    /// A stable code, e.g. `viscosity-mismatch`.
    pub code: &'static str,
    /// What was found, with the numbers, and what to do about it.
    pub message: String,
}

/// What `check` reports: derived quantities (SI units in the key names) and findings.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// The scene's name.
    pub scene: String,
    /// Derived quantities: `tau`, `nu_implied_m2_s`, `mach`, `dem_substeps`, ….
    pub derived: Map<String, Value>,
    /// Where `estimated_wall_s` came from: this machine's last `bench` results, or a built-in figure.
    pub estimate_source: String,
    /// The verdicts, errors first.
    pub findings: Vec<Finding>,
}

impl Report {
    /// True when a finding is an error.
    pub fn has_errors(&self) -> bool {
        self.findings.iter().any(|f| f.severity == Severity::Error)
    }

    /// Adds a finding, keeping errors first.
    pub fn add(&mut self, finding: Finding) {
        self.findings.push(finding);
        self.findings.sort_by_key(|f| std::cmp::Reverse(f.severity));
    }

    /// True when a finding with this code exists.
    pub fn has(&self, code: &str) -> bool {
        self.findings.iter().any(|f| f.code == code)
    }
}

/// Throughput figures for the wall-time estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Throughput {
    /// Fluid cell updates per second (millions), on all threads.
    pub mlups: f64,
    /// DEM particle steps per second.
    pub particle_steps_per_s: f64,
}

/// Built-in throughput: the figures measured on the development machine (2-core x86-64, see
/// `docs/`), used when no `bench` results are cached.
pub const BUILT_IN_THROUGHPUT: Throughput = Throughput {
    mlups: 100.0,
    particle_steps_per_s: 1.0e7,
};

/// The derived quantities `check --json` always reports (null where a phase is absent).
pub const DERIVED_KEYS: &[&str] = &[
    "tau",
    "nu_implied_m2_s",
    "nu_fluid_m2_s",
    "mach",
    "grid_reynolds",
    "settling_speed_m_s",
    "marker_spacing_h",
    "min_body_radius_h",
    "dem_critical_step_s",
    "dem_substeps",
    "fluid_steps_per_contact_period",
    "memory_bytes",
    "cell_updates",
    "estimated_wall_s",
];

pub use fluid::{BOND_STRESS_LIMIT, SKEMPTON_B_LIMIT};
pub use stability::{LIGHT_GRAIN_RATIO_RAN, TAU_HALF_DIVERGED, TAU_HALF_HELD};

/// Fluid steps per period of the stiffest contact or bond mode (with the added mass) below
/// which `check` warns `contact-period-unresolved`. Measured on `sand-fast` (immersed
/// boundary) and `sand-psm` (partially saturated cells) with Δt divided by 1 … 64 at fixed h
/// and viscosity (docs/check.md): the bonds broken by 5 ms, before the bubble reaches the bed,
/// were all 716 of them up to 15 steps a period, 374 and 150 at 61, 144 and 76 at 121, and 123
/// and 76 at 242 (psm: 126 at 484): the steep fall ends at 121, the first that agrees with 242
/// within its counting noise. The stability map (docs/stability.md) places it as well: over
/// 30 000 steps its bonded cluster lost 12–15 of its 15 bonds at every period of 70 steps or
/// fewer, on either coupling; at 100 it lost 4 on partially saturated cells and 8 on the
/// immersed boundary, at 150 and 200 none. The DEM's sub-cycling kept it from diverging even
/// at 1 step a period.
pub const CONTACT_PERIOD_STEPS: f64 = 120.0;

/// Marker spacing (in lattice spacings) below which `marker-spacing` warns that markers are
/// denser than the kernel can use: four per cell of perimeter.
pub const DENSE_MARKERS_H: f64 = 0.25;

/// Checks a scene; `throughput` (and its description) sets the wall-time estimate.
pub fn check(scene: &Scene, throughput: Throughput, estimate_source: &str) -> Report {
    let mut c = Checker {
        scene,
        d: derived(scene),
        derived: Map::new(),
        findings: Vec::new(),
    };
    c.run(throughput);
    let mut findings = c.findings;
    findings.sort_by_key(|f| std::cmp::Reverse(f.severity));
    Report {
        scene: scene.name.clone(),
        derived: c.derived,
        estimate_source: estimate_source.into(),
        findings,
    }
}

struct Checker<'a> {
    scene: &'a Scene,
    /// Every derived number; the checks only print and judge them.
    d: Derived,
    derived: Map<String, Value>,
    findings: Vec<Finding>,
}

/// A body as the checks see it: centre, contact radius, and which kind.
struct Body {
    name: String,
    x: f64,
    y: f64,
    radius: f64,
}

impl Checker<'_> {
    fn put(&mut self, key: &str, v: impl Into<Value>) {
        self.derived.insert(key.into(), v.into());
    }

    fn find(&mut self, severity: Severity, code: &'static str, message: String) {
        self.findings.push(Finding {
            severity,
            code,
            message,
        });
    }

    fn put_some(&mut self, key: &str, v: Option<impl Into<Value>>) {
        if let Some(v) = v {
            self.put(key, v);
        }
    }

    fn run(&mut self, throughput: Throughput) {
        let s = self.scene;
        let d = self.d.clone();
        self.put("steps", d.steps);
        self.put("dt_s", d.dt_s);
        let u_scale = d.velocity_scale_m_s;
        self.put("velocity_scale_m_s", u_scale);
        self.put_some("settling_speed_m_s", d.settling_speed_m_s);
        self.put("body_speed_m_s", d.body_speed_m_s);
        // What sets the speed Mach is taken at, for its messages.
        let speed_source = match d.settling_speed_m_s {
            Some(v) if v > u_scale => format!(
                "the grains' settling speed {v:.3e} m/s (√(π R g |ρ_s/ρ_f − 1|/C_D), C_D = 1, the largest grain)"
            ),
            _ => format!("the velocity scale {u_scale:.3e} m/s"),
        };
        if let Some(l) = &s.lattice {
            self.put_some("nx", d.nx);
            self.put_some("ny", d.ny);
            self.put_some("tau", d.tau);
            self.put_some("nu_lattice", d.nu_lattice);
            self.put_some("nu_implied_m2_s", d.nu_si);
            self.put("nu_fluid_m2_s", d.nu_fluid_m2_s);
            self.put_some("mach", d.mach);
            self.put_some("grid_reynolds", d.grid_reynolds);
            self.put_some("tau_for_fluid", d.tau_for_fluid);
            let (nu_implied, nu_lattice, mach) = (
                d.nu_si.unwrap_or(f64::NAN),
                d.nu_lattice.unwrap_or(f64::NAN),
                d.mach.unwrap_or(f64::NAN),
            );
            let mismatch = d.viscosity_mismatch.unwrap_or(f64::NAN);
            let msg = format!(
                "τ = {}, h = {} m and Δt = {} s imply ν = {nu_implied:.4e} m²/s, but the fluid's ν is {:.4e} m²/s ({:+.1} %); for this fluid at this h and Δt, τ = {:.6}",
                l.tau,
                l.spacing,
                l.dt,
                d.nu_fluid_m2_s,
                100.0 * mismatch,
                d.tau_for_fluid.unwrap_or(f64::NAN)
            );
            if mismatch.abs() > 0.10 {
                self.find(Severity::Error, "viscosity-mismatch", msg);
            } else if mismatch.abs() > 0.01 {
                self.find(Severity::Warning, "viscosity-mismatch", msg);
            }
            if l.tau - 0.5 < 1e-3 {
                self.find(
                    Severity::Warning,
                    "tau-near-half",
                    format!(
                        "τ − ½ = {:.1e}: the lattice viscosity is {nu_lattice:.2e}; the run takes many small steps; BGK and TRT did not hold the paper's tube (they diverged at 0.031 and 0.030 s; TRT held the fluid-only cases), MRT held it; on the stability map BGK and TRT diverged at τ − ½ ≤ 1e-2 and MRT held to 1e-5 (collision-unstable, docs/stability.md) (collision: {:?})",
                        l.tau - 0.5,
                        l.collision
                    ),
                );
            }
            if mach > 0.3 {
                self.find(Severity::Error, "mach-high", format!("Mach ≈ {mach:.3} at {speed_source}: compressibility errors dominate; lower Δt below {:.3e} s for Mach 0.1 (raise h or lower τ)", l.dt * 0.1 / mach));
            } else if mach > 0.1 {
                self.find(Severity::Warning, "mach-high", format!("Mach ≈ {mach:.3} at {speed_source}: compressibility error of order Ma² = {:.1} %; Δt below {:.3e} s gives Mach 0.1", 100.0 * mach * mach, l.dt * 0.1 / mach));
            }
            if let Some(ratio) = d.hydrostatic_density_contrast {
                self.put("hydrostatic_density_contrast", ratio);
                if ratio > 0.01 {
                    self.find(Severity::Error, "hydrostatic-compressibility", format!("gravity in the fluid gives a density contrast g H/c_s² = {ratio:.3} > 0.01 over the domain: the weakly compressible lattice cannot carry it; set lattice.gravity_in_fluid = false (bodies get (ρ − ρ_f) V g)"));
                }
            }
            // Bodies that can move into contact: a packing, a grain that is not fixed, or a
            // bubble beside another body (fixed grains alone never meet anything).
            let moving_grains = self.grains_move();
            let meet =
                moving_grains || s.bubble.len() > 1 || (s.bubble.len() == 1 && s.has_grains());
            let tau_minus = (0.5 + l.trt_magic / (l.tau - 0.5)).min(l.tau_minus_max);
            if l.collision != super::Operator::Bgk && meet && tau_minus > 1.0 {
                self.find(Severity::Warning, "odd-rates-loose", format!("τ⁻ = {tau_minus:.3} (Λ = {} at τ = {}, capped at lattice.tau_minus_max = {}): bodies in contact diverged on MRT at τ ≈ 0.51 with τ⁻ up to 10 and ran with 1, the value every preset uses; set lattice.tau_minus_max = 1", l.trt_magic, l.tau, l.tau_minus_max));
            }
            self.check_collision();
            self.check_ibm();
            self.check_grain_coupling();
            self.check_light_grains();
            self.check_bond_stress();
            self.check_skeleton();
            self.check_contact_period();
        }
        self.check_bodies();
        self.check_flow();
        self.check_dem();
        self.put("memory_bytes", d.memory_bytes);
        self.put("cell_updates", d.cell_updates);
        let wall = d.cell_updates / (throughput.mlups * 1e6)
            + d.dem_particle_steps / throughput.particle_steps_per_s;
        self.put("estimated_wall_s", wall);
        let step_s = if d.steps > 0 {
            wall / d.steps as f64
        } else {
            0.0
        };
        self.put("estimated_step_s", step_s);
        if let Some(f) = resources::step_time_finding(step_s) {
            self.findings.push(f);
        }
        if d.memory_bytes == usize::MAX
            && let Some(f) = resources::memory_finding(&d, 0, None)
        {
            self.findings.push(f);
        }
        self.check_capillary();
        // The documented keys are always present; null where the scene has no such phase.
        for key in DERIVED_KEYS {
            self.derived.entry(*key).or_insert(Value::Null);
        }
    }

    /// Whether the scene has grains that move: a packing, or an explicit grain not fixed.
    fn grains_move(&self) -> bool {
        let s = self.scene;
        s.packing.as_ref().is_some_and(|p| p.count > 0) || s.grain.iter().any(|g| !g.fixed)
    }

    fn check_ibm(&mut self) {
        let s = self.scene;
        let ibm = &s.ibm;
        let (Some(r_min_h), Some(r_max_h), Some(spacing_h)) = (
            self.d.min_body_radius_h,
            self.d.max_body_radius_h,
            self.d.marker_spacing_h,
        ) else {
            return;
        };
        self.put("min_body_radius_h", r_min_h);
        self.put("marker_spacing_h", spacing_h);
        self.put_some("markers", self.d.markers);
        if spacing_h > 1.0 {
            self.find(Severity::Warning, "marker-spacing", format!("markers lie {spacing_h:.2} h apart on the largest body (R = {r_max_h:.2} h): above 1 h the fluid leaks through the boundary; use ibm.marker_spacing = 1 or ≥ {} markers", (2.0 * PI * r_max_h).ceil()));
        }
        // The closest markers: on the smallest body when a count is given, else the spacing.
        let closest_h = ibm
            .markers
            .map_or(spacing_h, |n| 2.0 * PI * r_min_h / f64::from(n));
        if closest_h < DENSE_MARKERS_H {
            self.find(Severity::Warning, "marker-spacing", format!("markers lie {closest_h:.3} h apart on the smallest body (R = {r_min_h:.2} h), more than {:.0} per cell of its perimeter: the kernel spreads each over {} h, so they add cost, not accuracy (was a spacing given in metres? it is in lattice spacings); use ibm.marker_spacing = 1", 1.0 / closest_h, s.ibm.kernel.support_h()));
        }
        for (k, b) in s.bubble.iter().enumerate() {
            let ratio = b.density / s.fluid.density;
            if ratio < 1.2 {
                if ibm.implicit_added_mass {
                    self.find(Severity::Info, "light-body", format!("bubble {k}: ρ_b/ρ_f = {ratio:.3} < 1.2, where explicit coupling fails; stabilised by the implicit added mass (ibm.implicit_added_mass: the immersed boundary's instantaneous response taken implicitly) and the internal-fluid term"));
                } else if ibm.virtual_mass > 0.0 {
                    self.find(Severity::Info, "light-body", format!("bubble {k}: ρ_b/ρ_f = {ratio:.3} < 1.2, where explicit coupling fails; stabilised by the internal-fluid term and virtual mass C_V = {} (Schwarz, Kempe & Fröhlich 2015)", ibm.virtual_mass));
                } else if ratio < 0.3 {
                    self.find(Severity::Error, "light-body", format!("bubble {k}: ρ_b/ρ_f = {ratio:.3} with the implicit added mass and the virtual mass switched off (ibm.implicit_added_mass = false, ibm.virtual_mass = 0): the internal-fluid term alone is stable only down to ≈ 0.3; set ibm.implicit_added_mass = true"));
                } else {
                    self.find(Severity::Info, "light-body", format!("bubble {k}: ρ_b/ρ_f = {ratio:.3} < 1.2; stabilised by the internal-fluid term only (virtual mass off), which holds down to ≈ 0.3"));
                }
            }
        }
    }

    /// The grains' coupling and resolution: the cells per hydraulic diameter, and the throat
    /// between touching grains against what the coupling needs to let fluid through.
    fn check_grain_coupling(&mut self) {
        let d = &self.d;
        let (Some(coupling), Some(cells)) = (d.grain_coupling, d.grain_cells_per_diameter) else {
            return;
        };
        let (throat, needed) = (d.pore_throat_h, d.pore_throat_needed_h);
        let name = match coupling {
            GrainCoupling::Ibm => "ibm",
            GrainCoupling::Psm => "psm",
        };
        self.put("grain_coupling", name);
        self.put("grain_cells_per_diameter", cells);
        match coupling {
            GrainCoupling::Ibm if cells < 6.0 => {
                self.find(Severity::Warning, "grain-underresolved", format!("the smallest grain's hydraulic radius κR = {:.2} h is below 3 h: the fluid cannot resolve the flow around it (refine the lattice)", 0.5 * cells));
            }
            GrainCoupling::Psm if cells < 4.0 => {
                self.find(Severity::Warning, "grain-underresolved", format!("the smallest grain's hydraulic diameter 2κR = {cells:.2} h is below 4 cells: on partially saturated cells its drag is off by tens of percent (psm/permeability-square-array: −8.5 % at 9.6 cells per diameter); refine the lattice"));
            }
            _ => {}
        }
        if let (Some(throat), Some(needed)) = (throat, needed) {
            self.put("pore_throat_h", throat);
            if throat < needed && self.grains_can_face(needed) {
                let why = match coupling {
                    GrainCoupling::Ibm => format!(
                        "two {:?} kernel half-widths plus a cell ({needed:.1} h): the pores stay sealed to the fluid; lower ibm.hydraulic_radius_factor or use a narrower kernel",
                        self.scene.ibm.kernel
                    ),
                    GrainCoupling::Psm => format!(
                        "the {needed:.0} cells partially saturated cells need (a cut cell each side and about one of fluid): the pores stay sealed to the fluid; lower ibm.hydraulic_radius_factor"
                    ),
                };
                self.find(Severity::Warning, "pore-sealed", format!("the throat between touching grains, 2R(1 − κ) = {throat:.2} h, is narrower than {why}"));
            }
        }
    }

    /// Whether two grains face each other across a throat narrower than `needed_h` cells: a
    /// packing of two or more grains (its grains touch), or two explicit grains whose
    /// hydraulic surfaces (radius κR) are closer than `needed_h` cells. A single grain seals
    /// no pore.
    fn grains_can_face(&self, needed_h: f64) -> bool {
        let s = self.scene;
        if s.packing.as_ref().is_some_and(|p| p.count >= 2)
            || (s.packing.as_ref().is_some_and(|p| p.count >= 1) && !s.grain.is_empty())
        {
            return true;
        }
        let h = s.lattice.as_ref().map_or(1.0, |l| l.spacing);
        let kappa = s.ibm.hydraulic_radius_factor;
        let g = &s.grain;
        (0..g.len()).any(|i| {
            (i + 1..g.len()).any(|j| {
                let d = ((g[i].x - g[j].x).powi(2) + (g[i].y - g[j].y).powi(2)).sqrt();
                (d - kappa * (g[i].radius + g[j].radius)) / h < needed_h
            })
        })
    }

    fn check_contact_period(&mut self) {
        let Some(c) = self.d.contact_period.clone() else {
            return;
        };
        self.put("fluid_steps_per_contact_period", c.fluid_steps);
        self.put("contact_period_s", c.period_s);
        self.put("contact_period_mode", c.mode);
        if c.fluid_steps < CONTACT_PERIOD_STEPS {
            let dt = c.period_s / CONTACT_PERIOD_STEPS;
            let factor = self.d.dt_s / dt;
            let tau = self.d.tau.map_or(String::new(), |t| {
                format!(
                    "; at this h and viscosity τ − ½ becomes {:.2e}",
                    (t - 0.5) / factor
                )
            });
            self.find(Severity::Warning, "contact-period-unresolved", format!("the stiffest grain mode ({}, the fluid's added mass ρ_f π R² b on each body) has a period of {:.3e} s, {:.1} fluid steps, below {CONTACT_PERIOD_STEPS}: the coupling holds the fluid's load on the grains over each fluid step, and at this resolution that staircase pumps the contacts and bonds (sand-fast's bed broke 2.0–2.6× as many bonds before the bubble arrived at 61 steps a period as at 121 or more, and all of them at 15 or fewer, docs/check.md; on the stability map a bonded cluster lost most of its bonds at 70 or fewer and none at 150 or more, docs/stability.md); lower lattice.dt to {dt:.3e} s or less ({factor:.1}× smaller{tau})", c.mode, c.period_s, c.fluid_steps));
        }
    }

    fn bodies(&self) -> Vec<Body> {
        let s = self.scene;
        let grains = s.grain.iter().enumerate().map(|(k, g)| Body {
            name: format!("grain {k}"),
            x: g.x,
            y: g.y,
            radius: g.radius,
        });
        let bubbles = s.bubble.iter().enumerate().map(|(k, b)| Body {
            name: format!("bubble {k}"),
            x: b.x,
            y: b.y,
            radius: b.radius,
        });
        grains.chain(bubbles).collect()
    }

    /// A `"flow"` pair along x holds one pressure along the whole outflow edge: with gravity
    /// on the lattice fluid the hydrostatic column is not uniform, and the edge drives a flow of
    /// its own.
    fn check_flow(&mut self) {
        let s = self.scene;
        let gravity_on_fluid =
            s.lattice.as_ref().is_some_and(|l| l.gravity_in_fluid) && s.environment.gravity > 0.0;
        if s.domain.x_edges == super::EdgePair::Flow && gravity_on_fluid {
            self.find(Severity::Warning, "outflow-not-hydrostatic", "the right edge's outflow holds one pressure over its height, but lattice.gravity_in_fluid = true makes the column hydrostatic: set lattice.gravity_in_fluid = false (the default), or make the flow vertical (domain.y_edges = \"flow\")".to_string());
        }
    }

    fn check_bodies(&mut self) {
        let s = self.scene;
        let (w, h) = (s.domain.width, s.domain.height);
        let bodies = self.bodies();
        for b in &bodies {
            let walls_x = !s.domain.x_edges.is_periodic();
            let walls_y = !s.domain.y_edges.is_periodic();
            let out_x = if walls_x {
                b.x - b.radius < 0.0 || b.x + b.radius > w
            } else {
                b.x < 0.0 || b.x >= w
            };
            let out_y = if walls_y {
                b.y - b.radius < 0.0 || b.y + b.radius > h
            } else {
                b.y < 0.0 || b.y >= h
            };
            if out_x || out_y {
                self.find(
                    Severity::Error,
                    "outside-domain",
                    format!(
                        "{} at ({}, {}) m with radius {} m reaches outside the {w} × {h} m domain",
                        b.name, b.x, b.y, b.radius
                    ),
                );
            }
        }
        // Pairwise overlaps, sorted by x so that the sweep is O(N log N) for large lists.
        let mut order: Vec<usize> = (0..bodies.len()).collect();
        order.sort_by(|&a, &b| {
            (bodies[a].x - bodies[a].radius).total_cmp(&(bodies[b].x - bodies[b].radius))
        });
        let mut reported = 0;
        for (n, &a) in order.iter().enumerate() {
            for &b in &order[n + 1..] {
                let (p, q) = (&bodies[a], &bodies[b]);
                if q.x - q.radius > p.x + p.radius {
                    break;
                }
                let d = ((p.x - q.x).powi(2) + (p.y - q.y).powi(2)).sqrt();
                let depth = p.radius + q.radius - d;
                // 1 % of the smaller radius: what a contact law tolerates at the start.
                if depth > 0.01 * p.radius.min(q.radius) {
                    reported += 1;
                    if reported <= 20 {
                        self.find(Severity::Error, "overlap", format!("{} and {} overlap by {depth:.3e} m ({:.1} % of the smaller radius)", p.name, q.name, 100.0 * depth / p.radius.min(q.radius)));
                    }
                }
            }
        }
        if reported > 20 {
            self.find(
                Severity::Error,
                "overlap",
                format!("… and {} more overlapping pairs", reported - 20),
            );
        }
        if let Some(p) = &s.packing {
            let [x0, y0, x1, y1] = p.region.unwrap_or([0.0, 0.0, w, h]);
            if x0 < 0.0 || y0 < 0.0 || x1 > w || y1 > h {
                self.find(Severity::Error, "outside-domain", format!("the packing region [{x0}, {y0}, {x1}, {y1}] m reaches outside the {w} × {h} m domain"));
            }
            let (a, b) = (p.radius_min, p.radius_max);
            let fraction = self.d.packing_area_fraction.unwrap_or(f64::NAN);
            self.put("packing_area_fraction", fraction);
            // Random disk packings jam at ≈ 0.82–0.84 in 2D; above that no packing exists.
            if fraction > 0.82 {
                self.find(Severity::Error, "packing-infeasible", format!("{} grains of radius {a}–{b} m fill {:.1} % of their region: more than a 2D random packing can hold (≈ 82 %)", p.count, 100.0 * fraction));
            }
        }
    }

    /// Judges the DEM's critical step and sub-steps (docs/model.md §3).
    fn check_dem(&mut self) {
        let s = self.scene;
        let (Some(dem), Some(step)) = (&s.dem, self.d.dem.clone()) else {
            return;
        };
        let dt = self.d.dt_s;
        let (critical, mode, substeps) = (step.critical_step_s, step.critical_mode, step.substeps);
        self.put("dem_critical_step_s", critical);
        self.put("dem_critical_mode", mode);
        self.put("dem_step_s", step.step_s);
        self.put("dem_substeps", substeps);
        if dem.substepping {
            if substeps > 1 {
                self.find(Severity::Info, "dem-substeps", format!("the DEM sub-cycles {substeps} times per fluid step: its critical step is {critical:.3e} s ({mode} mode of the lightest grain, R = {} m), the fluid step {dt:.3e} s, safety factor {}", step.smallest_radius_m, dem.safety_factor));
            }
        } else if dt > critical {
            self.find(Severity::Error, "dem-unstable", format!("the fluid step {dt:.3e} s exceeds the DEM's critical step {critical:.3e} s ({mode} mode) and sub-cycling is off: the contacts will blow up; set dem.substepping = true or lower lattice.dt"));
        }
    }

    fn check_capillary(&mut self) {
        let d = &self.d;
        let (Some(f_cap), Some(buoyancy), Some(ratio)) = (
            d.capillary_force_n,
            d.bubble_buoyancy_n,
            d.capillary_to_buoyancy,
        ) else {
            return;
        };
        self.put("capillary_to_buoyancy", ratio);
        if ratio < 0.01 {
            self.find(Severity::Info, "capillary-negligible", format!("the largest capillary force, {f_cap:.3e} N (2 R_p T_s sin²(θ/2)), is {:.2e} of a bubble's buoyancy {buoyancy:.3e} N (thickness {} m): it will not hold a bubble", ratio, self.scene.domain.thickness));
        }
    }
}

#[cfg(test)]
mod tests;
