//! Discrete element method for disks: frictional contacts, strain-softening bonds, cell lists.
//!
//! The sediment skeleton of the ebullition model (docs/model.md §3): sand grains that a bubble
//! pushes aside and bonded silt that fractures. Independent of the other crates.
//!
//! # Units and the out-of-plane convention
//!
//! SI throughout (m, s, kg, N). A particle is a **disk of thickness b** (default 1 m): mass
//! m = ρπR²b, inertia I = ½mR², and all forces, stiffnesses and strengths are per disk of
//! thickness b, so the paper's numbers (5 N bond strengths, k_n = 5e7 N/m) are used as printed.
//!
//! # Module map
//!
//! - [`force`]: the shared force vocabulary — [`BodyView`], [`Loads`], [`ForceSource`] and
//!   simple sources ([`GravityBuoyancy`], [`ConstantForce`]); bubbles use it too.
//! - [`particles`]: the disks in structure-of-arrays ([`Particles`]).
//! - [`wall`]: straight walls and the axis-aligned box ([`Wall`]).
//! - [`contact`]: the unbonded law, [`contact::linear_spring_dashpot`] (Cundall–Strack).
//! - [`bond`]: the strain-softening bond, [`bond::strain_softening`].
//! - [`neighbour`]: the cell list behind the Verlet list.
//! - [`system`]: configuration, checks, critical step, velocity-Verlet integrator and
//!   sub-cycling ([`Dem`]); bounds of the memory ([`memory_bound_bytes`]), of the Verlet
//!   pairs ([`candidate_pairs_bound`]) and of the bonds a gap tolerance creates
//!   ([`bonded_pairs_bound`]).
//! - [`packing`]: seeded packing generation, deposition under gravity, the paper's sand and
//!   silt skeletons and the benchmark bed.
//!
//! # Choices made here (where the paper is silent)
//!
//! - **Integrator:** velocity Verlet, with the dashpots fed a second-order predicted velocity
//!   (see [`system`]): second order, symplectic for elastic contacts.
//! - **End of contact:** the normal force returns to zero, F_n = max(0, k_nδ + c_nδ̇); the
//!   damping ratio comes from the exact restitution of that law
//!   ([`contact::linear_spring_dashpot`]).
//! - **Bond overlap** is measured from the distance at bonding, so a bond made across a gap
//!   starts unloaded; the rotational stiffness is k_r = K_n^b w²/12 with w = 2 min(R₁, R₂)
//!   ([`bond::strain_softening`]).
//!
//! # Equivalent bending stiffness of a bonded chain (the `dem/cantilever` case)
//!
//! A straight chain of N disks of radius R, disk 0 clamped, n = N − 1 bonds, tip load P
//! transverse to the chain at the centre of the last disk. Small deflections; the bond's
//! normal springs act on the centre line and carry no moment. Cut the chain at bond c (its
//! contact point at x_c = (2c − 1)R from the clamped centre): the free part carries the
//! shear P through the tangential spring and the moment M_c = P d_c, d_c = x_tip − x_c =
//! R(2n − 2c + 1), through the rotational spring, so the disks on either side turn by
//! Δθ_c = P d_c / k_r relative to each other, and the tangential spring slips by P/K_t^b.
//! A relative rotation at bond c moves the tip by Δθ_c d_c, so
//!
//! w_tip = (P/k_r) Σ_{c=1}^{n} R²(2c − 1)² + n P/K_t^b = P R² n(4n² − 1)/(3 k_r) + n P/K_t^b.
//!
//! With L = 2Rn (clamped centre to tip centre) this is P L³/(3 EI)·(1 − 1/(4n²)) + P L/(GA)
//! with **EI = 2R k_r** (each rotational spring stands for a beam segment of length 2R centred
//! on its contact) and **GA = 2R K_t^b** (Timoshenko shear). The validation compares with
//! P L³/(3 EI) + P L/(GA); the discrete chain is stiffer by 1/(4n²) (0.13 % for 15 disks).
//!
//! # Quick start
//!
//! ```
//! use ebullition_dem::{BondCreation, Dem, DemConfig, Domain, GravityBuoyancy, Particles, Wall};
//! use glam::DVec2;
//!
//! // A 2 mm quartz disk dropped onto the floor of a 2 cm box in water.
//! let (min, max) = (DVec2::ZERO, DVec2::splat(0.02));
//! let mut disks = Particles::new(1.0);
//! disks.push_disk(DVec2::new(0.01, 0.005), 2e-3, 2650.0);
//! let mut config = DemConfig::new(Domain::new(min, max));
//! config.contact.normal_stiffness_n_per_m = 1e6;
//! let mut dem = Dem::new(config, disks, Wall::axis_aligned_box(min, max).to_vec(), BondCreation::None)?;
//! let mut gravity = GravityBuoyancy::default();
//! for _ in 0..20_000 {
//!     dem.step(&mut gravity)?;
//! }
//! let y = dem.particles().position[0].y;
//! assert!((y - 2e-3).abs() < 2e-5, "resting on the floor: y = {y}");
//! # Ok::<(), ebullition_dem::DemError>(())
//! ```

pub mod bond;
pub mod contact;
pub mod error;
pub mod force;
pub mod neighbour;
pub mod packing;
pub mod particles;
pub mod system;
pub mod wall;

pub use bond::{Bond, BondLaw, BreakMode, Breakage, Softening};
pub use contact::{ContactLaw, RollingResistance};
pub use error::DemError;
pub use force::{BodyView, ConstantForce, ForceSource, GravityBuoyancy, Loads, Volume};
pub use particles::Particles;
pub use system::{
    BondCreation, CriticalStep, Dem, DemConfig, DemState, Domain, PairEntry, TimeStep, WallEntry,
    bonded_pairs_bound, candidate_pairs_bound, critical_step, memory_bound_bytes,
};
pub use wall::Wall;
