//! `ebullition check`: the quantities a scene implies and the verdicts on them, before any cost
//! is paid. Nothing here builds a solver; every problem a crate would reject is a finding.
//!
//! Finding codes are an interface (scripts read them): `viscosity-mismatch`, `tau-near-half`,
//! `mach-high`, `marker-spacing`, `grain-underresolved`, `light-body`, `dem-substeps`,
//! `dem-unstable`, `overlap`, `outside-domain`, `pore-sealed`, `capillary-negligible`,
//! `hydrostatic-compressibility`, `packing-infeasible`, `fluid-softer-than-bonds`.

use super::{DriveKind, EdgePair, Scene};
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
    "marker_spacing_h",
    "min_body_radius_h",
    "dem_critical_step_s",
    "dem_substeps",
    "memory_bytes",
    "cell_updates",
    "estimated_wall_s",
];

/// The largest bond stress over the lattice fluid's pressure scale that `check` accepts without
/// `fluid-softer-than-bonds`. The fluid carries only part of what the bonds carry: over the
/// silt runs of docs/scenarios.md its density swung ±0.9 % at a ratio of 0.14 (`silt-bed`'s
/// bed with 5 N bonds), ±7 % at 0.56 (silt-fast's packing, 0.05 N, τ = 0.6), ±25 % at 2.8
/// (`silt-fast`) and ±40 % at 14 (0.05 N, τ = 1), the last three with their paths refilled or
/// the packing lifted.
pub const BOND_STRESS_LIMIT: f64 = 0.25;

/// Bytes of lattice state per cell: two population buffers (2 × 9 f64), ρ and u (3 f64), the
/// force field (2 f64) and the solid mask (1 byte).
pub const LATTICE_BYTES_PER_CELL: usize = 2 * 9 * 8 + 3 * 8 + 2 * 8 + 1;

/// Checks a scene; `throughput` (and its description) sets the wall-time estimate.
pub fn check(scene: &Scene, throughput: Throughput, estimate_source: &str) -> Report {
    let mut c = Checker {
        scene,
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

    fn run(&mut self, throughput: Throughput) {
        let s = self.scene;
        let dt = s.dt();
        let steps = s.steps();
        self.put("steps", steps);
        self.put("dt_s", dt);
        let u_scale = self.velocity_scale();
        self.put("velocity_scale_m_s", u_scale);
        let mut cell_updates = 0.0;
        let mut memory = 0usize;
        if let (Some(l), Some((nx, ny))) = (&s.lattice, s.lattice_size()) {
            let nu_lattice = (l.tau - 0.5) / 3.0;
            let nu_implied = nu_lattice * l.spacing * l.spacing / l.dt;
            let u_lattice = u_scale * l.dt / l.spacing;
            let mach = u_lattice * 3f64.sqrt();
            let grid_re = u_lattice / nu_lattice;
            self.put("nx", nx);
            self.put("ny", ny);
            self.put("tau", l.tau);
            self.put("nu_lattice", nu_lattice);
            self.put("nu_implied_m2_s", nu_implied);
            self.put("nu_fluid_m2_s", s.fluid.viscosity);
            self.put("mach", mach);
            self.put("grid_reynolds", grid_re);
            cell_updates = (nx * ny) as f64 * steps as f64;
            memory += nx * ny * LATTICE_BYTES_PER_CELL;

            let mismatch = nu_implied / s.fluid.viscosity - 1.0;
            let msg = format!(
                "τ = {}, h = {} m and Δt = {} s imply ν = {nu_implied:.4e} m²/s, but the fluid's ν is {:.4e} m²/s ({:+.1} %); for this fluid at this h and Δt, τ = {:.6}",
                l.tau,
                l.spacing,
                l.dt,
                s.fluid.viscosity,
                100.0 * mismatch,
                0.5 + 3.0 * s.fluid.viscosity * l.dt / (l.spacing * l.spacing)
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
                        "τ − ½ = {:.1e}: the lattice viscosity is {nu_lattice:.2e}; the run takes many small steps; BGK is not stable there, TRT held the fluid-only cases but not the paper's tube (diverged at 0.03 s), MRT held it (collision: {:?})",
                        l.tau - 0.5,
                        l.collision
                    ),
                );
            }
            if mach > 0.3 {
                self.find(Severity::Error, "mach-high", format!("Mach ≈ {mach:.3} at the velocity scale {u_scale:.3e} m/s: compressibility errors dominate; lower Δt (raise h or lower τ)"));
            } else if mach > 0.1 {
                self.find(Severity::Warning, "mach-high", format!("Mach ≈ {mach:.3} at the velocity scale {u_scale:.3e} m/s: compressibility error of order Ma² = {:.1} %", 100.0 * mach * mach));
            }
            if l.gravity_in_fluid {
                let ratio = 3.0 * s.environment.gravity * s.domain.height * l.dt * l.dt
                    / (l.spacing * l.spacing);
                self.put("hydrostatic_density_contrast", ratio);
                if ratio > 0.01 {
                    self.find(Severity::Error, "hydrostatic-compressibility", format!("gravity in the fluid gives a density contrast g H/c_s² = {ratio:.3} > 0.01 over the domain: the weakly compressible lattice cannot carry it; set lattice.gravity_in_fluid = false (bodies get (ρ − ρ_f) V g)"));
                }
            }
            self.check_ibm(l.spacing);
            self.check_bond_stress(l.spacing, l.dt);
        }
        self.check_bodies();
        let dem_particle_steps = self.check_dem(dt, steps);
        memory += self.body_count() * 512;
        self.put("memory_bytes", memory);
        self.put("cell_updates", cell_updates);
        let wall = cell_updates / (throughput.mlups * 1e6)
            + dem_particle_steps / throughput.particle_steps_per_s;
        self.put("estimated_wall_s", wall);
        self.check_capillary();
        // The documented keys are always present; null where the scene has no such phase.
        for key in DERIVED_KEYS {
            self.derived.entry(*key).or_insert(Value::Null);
        }
    }

    fn body_count(&self) -> usize {
        self.scene.grain.len()
            + self.scene.packing.as_ref().map_or(0, |p| p.count as usize)
            + self.scene.bubble.len()
    }

    /// A velocity scale for Mach and Reynolds: the largest over the bubbles of the buoyant scale
    /// √(2 R g |1 − ρ_b/ρ_f|), or of the drive where one sets the speed.
    fn velocity_scale(&self) -> f64 {
        let s = self.scene;
        let g = s.environment.gravity;
        s.bubble
            .iter()
            .map(|b| {
                let buoyant =
                    (2.0 * b.radius * g * (1.0 - b.density / s.fluid.density).abs()).sqrt();
                match b.drive {
                    DriveKind::None => buoyant,
                    DriveKind::InitialVelocity => buoyant.max(b.drive_value.abs()),
                    // The vertical velocity is held: the drive, not buoyancy, sets the speed.
                    DriveKind::VerticalVelocity => b.drive_value.abs(),
                    DriveKind::Acceleration => (2.0 * b.radius * (g + b.drive_value.abs()))
                        .sqrt()
                        .max(buoyant),
                }
            })
            .fold(0.0, f64::max)
    }

    fn check_ibm(&mut self, h: f64) {
        let s = self.scene;
        let ibm = &s.ibm;
        let kappa = ibm.hydraulic_radius_factor;
        let (grain_min, grain_max) = grain_radius_range(s);
        let has_bodies = grain_max > 0.0 || !s.bubble.is_empty();
        if !has_bodies {
            return;
        }
        // IBM radii: κR for grains, R for bubbles.
        let mut ibm_radii: Vec<f64> = s.bubble.iter().map(|b| b.radius).collect();
        if grain_max > 0.0 {
            ibm_radii.push(kappa * grain_min);
            ibm_radii.push(kappa * grain_max);
        }
        let r_min = ibm_radii.iter().copied().fold(f64::INFINITY, f64::min);
        let r_max = ibm_radii.iter().copied().fold(0.0, f64::max);
        self.put("min_body_radius_h", r_min / h);
        let spacing_h = match ibm.markers {
            Some(n) => 2.0 * PI * r_max / (n as f64 * h),
            None => ibm.marker_spacing,
        };
        self.put("marker_spacing_h", spacing_h);
        if spacing_h > 1.0 {
            self.find(Severity::Warning, "marker-spacing", format!("markers lie {spacing_h:.2} h apart on the largest body (R = {:.2} h): above 1 h the fluid leaks through the boundary; use ibm.marker_spacing = 1 or ≥ {} markers", r_max / h, (2.0 * PI * r_max / h).ceil()));
        }
        if grain_max > 0.0 {
            let hydraulic = kappa * grain_min / h;
            if hydraulic < 3.0 {
                self.find(Severity::Warning, "grain-underresolved", format!("the smallest grain's hydraulic radius κR = {hydraulic:.2} h is below 3 h: the fluid cannot resolve the flow around it (refine the lattice)"));
            }
            let w = ibm.kernel.support_h();
            let throat = 2.0 * grain_min * (1.0 - kappa) / h;
            let needed = 2.0 * (w / 2.0 + 1.0);
            self.put("pore_throat_h", throat);
            if throat < needed {
                self.find(Severity::Warning, "pore-sealed", format!("the throat between touching grains, 2R(1 − κ) = {throat:.2} h, is narrower than two {:?} kernel half-widths plus a cell ({needed:.1} h): the pores stay sealed to the fluid; lower ibm.hydraulic_radius_factor or use a narrower kernel", ibm.kernel));
            }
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

    /// Compares the stress a bond carries before it fails with the lattice fluid's pressure
    /// scale ρ c_s² = ρ (h/Δt)²/3. The lattice fluid is weakly compressible: a pressure
    /// difference Δp changes its density by Δp/(ρ c_s²). Water holds a pushed, pore-sealed
    /// packing in place (lifting it would need a vacuum under it), so its bonds fail first; a
    /// lattice fluid whose pressure scale is below the bonds' stress thins instead, and a driven
    /// bubble lifts the whole bonded packing as a piston (docs/scenarios.md, Silt).
    fn check_bond_stress(&mut self, h: f64, dt: f64) {
        let s = self.scene;
        let (r_min, r_max) = grain_radius_range(s);
        let Some(bonds) = s.bonds.as_ref().filter(|_| r_max > 0.0) else {
            return;
        };
        // The dem crate's bond width, w = 2 min(R₁, R₂) (λ = 1), over the thickness b.
        let stress =
            bonds.tensile_strength.max(bonds.shear_strength) / (2.0 * r_min * s.domain.thickness);
        let c_s = h / dt / 3f64.sqrt();
        let pressure = s.fluid.density * c_s * c_s;
        let ratio = stress / pressure;
        self.put("bond_stress_over_fluid_pressure", ratio);
        if ratio > BOND_STRESS_LIMIT {
            self.find(Severity::Warning, "fluid-softer-than-bonds", format!("a bond carries up to {stress:.3e} Pa (strength over its width 2 R_min b), {ratio:.3} × the lattice fluid's pressure scale ρ c_s² = {pressure:.3e} Pa (c_s = h/(√3 Δt) = {c_s:.3} m/s): a pressure difference of that size changes this fluid's density by {:.0} %, so where water would hold a pushed packing in place and let its bonds fail, this fluid gives way and a driven bubble lifts the bonded packing as a piston; lower lattice.dt below {:.3e} s (τ closer to ½ at this h)", 100.0 * ratio, dt * (ratio / BOND_STRESS_LIMIT).sqrt().recip()));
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

    fn check_bodies(&mut self) {
        let s = self.scene;
        let (w, h) = (s.domain.width, s.domain.height);
        let bodies = self.bodies();
        for b in &bodies {
            let walls_x = s.domain.x_edges == EdgePair::Wall;
            let walls_y = s.domain.y_edges == EdgePair::Wall;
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
            // Mean disk area for radii uniform in [a, b]: π (a² + ab + b²)/3.
            let (a, b) = (p.radius_min, p.radius_max);
            let solid = p.count as f64 * PI * (a * a + a * b + b * b) / 3.0;
            let bubbles: f64 = s.bubble.iter().map(|b| PI * b.radius * b.radius).sum();
            let fraction = solid / ((x1 - x0) * (y1 - y0) - bubbles);
            self.put("packing_area_fraction", fraction);
            // Random disk packings jam at ≈ 0.82–0.84 in 2D; above that no packing exists.
            if fraction > 0.82 {
                self.find(Severity::Error, "packing-infeasible", format!("{} grains of radius {a}–{b} m fill {:.1} % of their region: more than a 2D random packing can hold (≈ 82 %)", p.count, 100.0 * fraction));
            }
        }
    }

    /// DEM critical step and sub-steps (PHYSICS.md §3); returns the particle steps of the run.
    fn check_dem(&mut self, dt: f64, steps: u64) -> f64 {
        let s = self.scene;
        let Some(dem) = &s.dem else { return 0.0 };
        let (r_min, r_max) = grain_radius_range(s);
        if r_max == 0.0 {
            return 0.0;
        }
        let b = s.domain.thickness;
        let m_min = dem.density * PI * r_min * r_min * b;
        let i_min = 0.5 * m_min * r_min * r_min;
        // Two of the smallest grains bound m* of a pair (m/2); a lone grain meets only walls (m).
        let grains = s.grain.len() as f64 + s.packing.as_ref().map_or(0.0, |p| p.count as f64);
        let m_star = if grains >= 2.0 { 0.5 * m_min } else { m_min };
        let mut w2 = [
            (dem.normal_stiffness / m_star, "normal"),
            (3.0 * dem.tangential_stiffness / m_star, "tangential"),
        ]
        .to_vec();
        if let Some(bonds) = &s.bonds {
            let pair = 0.5 * m_min;
            // k_r = K_n^b w²/12 with w = 2 min(R₁, R₂) (the dem crate's bond width, λ = 1).
            let k_r = bonds.normal_stiffness * (2.0 * r_min).powi(2) / 12.0;
            // A dashpot of ratio ζ lowers the limit to 2(√(1 + ζ²) − ζ)/ω (as the dem crate).
            let z = bonds.damping_ratio;
            let damped = ((1.0 + z * z).sqrt() - z).powi(-2);
            w2.push((bonds.normal_stiffness / pair * damped, "bond-normal"));
            w2.push((
                3.0 * bonds.tangential_stiffness / pair * damped,
                "bond-tangential",
            ));
            w2.push((k_r * 2.0 / i_min, "bond-rotation"));
        }
        for bub in &s.bubble {
            // Bubble–grain contact α k_n against the bubble's mass with its virtual mass (none
            // with the implicit added mass, whose mass is known only once the solver runs: the
            // gas mass alone bounds it, as the simulation's sub-step does).
            let v = PI * bub.radius * bub.radius * b;
            let c_v = if s.ibm.implicit_added_mass {
                0.0
            } else {
                s.ibm.virtual_mass
            };
            let m_b = bub.density * v + c_v * s.fluid.density * v;
            let m = m_b * m_min / (m_b + m_min);
            w2.push((
                s.capillary.contact_reduction * dem.normal_stiffness / m,
                "bubble-grain",
            ));
        }
        let (omega2, mode) = w2
            .into_iter()
            .fold((0.0, "normal"), |a, b| if b.0 > a.0 { b } else { a });
        let critical = 2.0 / omega2.sqrt();
        let dem_dt = dem.safety_factor * critical;
        let substeps = (dt / dem_dt).ceil().max(1.0) as u64;
        self.put("dem_critical_step_s", critical);
        self.put("dem_critical_mode", mode);
        self.put("dem_step_s", dem_dt);
        self.put("dem_substeps", if dem.substepping { substeps } else { 1 });
        if dem.substepping {
            if substeps > 1 {
                self.find(Severity::Info, "dem-substeps", format!("the DEM sub-cycles {substeps} times per fluid step: its critical step is {critical:.3e} s ({mode} mode of the lightest grain, R = {r_min} m), the fluid step {dt:.3e} s, safety factor {}", dem.safety_factor));
            }
            grains * substeps as f64 * steps as f64
        } else {
            if dt > critical {
                self.find(Severity::Error, "dem-unstable", format!("the fluid step {dt:.3e} s exceeds the DEM's critical step {critical:.3e} s ({mode} mode) and sub-cycling is off: the contacts will blow up; set dem.substepping = true or lower lattice.dt"));
            }
            grains * steps as f64
        }
    }

    fn check_capillary(&mut self) {
        let s = self.scene;
        let (_, r_max) = grain_radius_range(s);
        if r_max == 0.0 || s.bubble.is_empty() {
            return;
        }
        let c = &s.capillary;
        let theta = c.contact_angle_deg.to_radians();
        // 2D closure (eq. 3): max 2 R_p T_s sin²(θ/2), per body (not scaled by thickness).
        let f_cap = 2.0 * r_max * c.surface_tension * (theta / 2.0).sin().powi(2);
        let buoyancy = s
            .bubble
            .iter()
            .map(|b| {
                (s.fluid.density - b.density).abs()
                    * PI
                    * b.radius
                    * b.radius
                    * s.domain.thickness
                    * s.environment.gravity
            })
            .fold(f64::INFINITY, f64::min);
        let ratio = f_cap / buoyancy;
        self.put("capillary_to_buoyancy", ratio);
        if ratio < 0.01 {
            self.find(Severity::Info, "capillary-negligible", format!("the largest capillary force, {f_cap:.3e} N (2 R_p T_s sin²(θ/2)), is {:.2e} of a bubble's buoyancy {buoyancy:.3e} N (thickness {} m): it will not hold a bubble", ratio, s.domain.thickness));
        }
    }
}

/// Smallest and largest grain radius of the scene (zeros without grains).
fn grain_radius_range(s: &Scene) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = 0.0f64;
    for g in &s.grain {
        lo = lo.min(g.radius);
        hi = hi.max(g.radius);
    }
    if let Some(p) = s.packing.as_ref().filter(|p| p.count > 0) {
        lo = lo.min(p.radius_min);
        hi = hi.max(p.radius_max);
    }
    if hi == 0.0 { (0.0, 0.0) } else { (lo, hi) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{self, presets};

    fn report(name: &str) -> Report {
        let p = presets::find(name).unwrap();
        check(
            &scene::parse(p.toml, p.name).unwrap(),
            BUILT_IN_THROUGHPUT,
            "built-in",
        )
    }

    #[test]
    fn paper_presets_raise_the_findings_physics_md_lists() {
        let tube = report("tube");
        for code in ["tau-near-half", "light-body", "marker-spacing"] {
            assert!(tube.has(code), "tube lacks {code}: {:#?}", tube.findings);
        }
        let sand = report("sand");
        for code in ["tau-near-half", "marker-spacing", "light-body"] {
            assert!(sand.has(code), "sand lacks {code}: {:#?}", sand.findings);
        }
        let silt = report("silt");
        assert!(
            silt.findings
                .iter()
                .any(|f| f.code == "viscosity-mismatch" && f.severity == Severity::Error)
        );
        assert!(silt.has("grain-underresolved"));
        assert!(silt.has("dem-substeps") || silt.has("dem-unstable"));
        assert!(silt.has_errors());
    }

    #[test]
    fn bonds_stronger_than_the_lattice_fluid_are_found() {
        // silt-fast: 0.01 N over 2 R_min = 30 µm is 333 Pa, against ρ c_s² = 1000 (h/Δt)²/3 =
        // 120 Pa (docs/scenarios.md: its bonded packing lifts as a piston at 5 N, 0.05 N and
        // 0.1 N); sand's 5 N over 3 mm against the fluid's 7.5e8 Pa (sand-fast: 0.09 of it);
        // silt-bed's 1 N, 33 kPa, against 1.2 MPa.
        let fast = report("silt-fast");
        assert!(fast.has("fluid-softer-than-bonds"), "{:#?}", fast.findings);
        let ratio = fast.derived["bond_stress_over_fluid_pressure"]
            .as_f64()
            .unwrap();
        assert!((ratio / (1000.0 / 360.0) - 1.0).abs() < 1e-3, "{ratio}");
        for name in ["silt-bed", "sand", "sand-fast"] {
            let r = report(name);
            assert!(
                !r.has("fluid-softer-than-bonds"),
                "{name}: {:#?}",
                r.findings
            );
        }
    }

    #[test]
    fn tube_derived_numbers_match_physics_md() {
        let r = report("tube");
        let d = &r.derived;
        // PHYSICS.md §5: ν = 1.0e-6, 2.38 M steps × 45 k cells = 1.1e11 cell updates, 1.57 h markers.
        assert!((d["nu_implied_m2_s"].as_f64().unwrap() / 1e-6 - 1.0).abs() < 1e-3);
        assert!((d["cell_updates"].as_f64().unwrap() / 1.07e11 - 1.0).abs() < 0.01);
        // 20 markers on R = 5 h: 2π·5/20 = π/2 lattice spacings apart.
        let spacing = d["marker_spacing_h"].as_f64().unwrap();
        assert!((spacing - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!(!r.has_errors(), "{:#?}", r.findings);
    }

    #[test]
    fn silt_needs_about_a_hundred_substeps() {
        // PHYSICS.md §5: ≈ 120 sub-steps with C = 0.1 and m* = m/2 of the smallest grains.
        let n = report("silt").derived["dem_substeps"].as_u64().unwrap();
        assert!((115..=125).contains(&n), "{n}");
    }

    #[test]
    fn fast_presets_have_no_errors() {
        for name in ["tube-fast", "sand-fast", "silt-fast"] {
            let r = report(name);
            assert!(!r.has_errors(), "{name}: {:#?}", r.findings);
            assert!(!r.has("viscosity-mismatch"), "{name}: {:#?}", r.findings);
        }
    }

    /// `check` bounds the sub-steps the simulation takes (bubble contacts and bond dashpots
    /// included) from above: it assumes grains of the packing's smallest radius, where the
    /// drawn packing's smallest grain is a little larger (the step ∝ √m ∝ R; measured:
    /// sand-fast 12 and 12, silt-fast 305 and 260, silt 122 and 104).
    #[test]
    fn dem_substeps_bound_those_of_the_simulation() {
        for name in ["sand-fast", "silt-fast", "silt"] {
            let n = report(name).derived["dem_substeps"].as_u64().unwrap();
            let scene = crate::scene::load(name).unwrap();
            let sim = ebullition_coupling::Simulation::from_scene(&scene).unwrap();
            let m = sim.substeps() as u64;
            assert!(
                n >= m && n as f64 <= 1.25 * m as f64,
                "{name}: check {n}, simulation {m}"
            );
        }
    }

    #[test]
    fn capillary_is_negligible_in_sand() {
        assert!(report("sand").has("capillary-negligible"));
    }
}
