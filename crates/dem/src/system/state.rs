//! The dynamic state of a [`Dem`], for checkpoints: [`Dem::state`] takes it, and
//! [`Dem::restore_state`] puts it into a system built from the same configuration, particles,
//! walls and bonds, after which the system steps bit for bit as the one the state was taken
//! from.
//!
//! The state holds what a step reads and construction does not give back: the particles
//! (kinematics, masses, extra loads), the clock, the stored forces of the last kick, the
//! predicted velocities, the Verlet list in its canonical order with every contact's
//! tangential and rolling history and dashpot, the reference positions that decide the next
//! rebuild, the bonds with their damage and springs, the breakages and the external loads of
//! the last step. The indices derived from the Verlet list (reverse pairs, bond slots) and the
//! inverse masses are recomputed on restore; the cell list and per-step scratch are rebuilt
//! before they are read.

use super::Dem;
use super::verlet::{NO_BOND, PairSlot, WallSlot};
use crate::bond::{Bond, Breakage};
use crate::contact::linear_spring_dashpot::History;
use crate::error::DemError;
use crate::force::Loads;
use crate::particles::Particles;
use glam::DVec2;

/// One candidate pair of the Verlet list, stored with its lower particle.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PairEntry {
    /// The partner (the higher index of the pair).
    pub partner: u32,
    /// The index of the intact bond between the two, if the pair is bonded.
    pub bond: Option<u32>,
    /// The contact's dashpot coefficient c_n (N·s/m), fixed between rebuilds.
    pub damping: f64,
    /// The contact's tangential (and rolling) spring history.
    pub history: History,
}

/// One wall candidate of a particle.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WallEntry {
    /// The wall's index in [`Dem::walls`].
    pub wall: u32,
    /// The contact's dashpot coefficient c_n (N·s/m).
    pub damping: f64,
    /// The contact's tangential (and rolling) spring history.
    pub history: History,
}

/// The dynamic state of a [`Dem`] (see the module docs). Every field is public so that a
/// caller can write it in any format; [`Dem::restore_state`] checks it against the system.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DemState {
    /// The particles, every array.
    pub particles: Particles,
    /// The simulated time (s).
    pub time_s: f64,
    /// Steps (sub-steps) taken.
    pub steps: u64,
    /// Verlet list rebuilds so far.
    pub rebuilds: u64,
    /// Total force per particle at the current time (N): what the next kick uses.
    pub force: Vec<DVec2>,
    /// Total torque per particle at the current time (N·m).
    pub torque: Vec<f64>,
    /// Predicted velocities v* of the last step (m/s).
    pub predicted_velocity: Vec<DVec2>,
    /// Predicted angular velocities of the last step (rad/s).
    pub predicted_angular_velocity: Vec<f64>,
    /// The positions at the last rebuild (m): a rebuild follows once a particle has moved
    /// half the skin from here.
    pub reference_positions: Vec<DVec2>,
    /// Where each particle's pairs start in `pairs` (n + 1 entries, the last one
    /// `pairs.len()`).
    pub pair_start: Vec<u32>,
    /// The Verlet list: each particle's candidate partners, sorted by partner.
    pub pairs: Vec<PairEntry>,
    /// Where each particle's wall candidates start in `wall_contacts` (n + 1 entries).
    pub wall_start: Vec<u32>,
    /// Each particle's wall candidates.
    pub wall_contacts: Vec<WallEntry>,
    /// The bonds (broken ones flagged), in the system's order.
    pub bonds: Vec<Bond>,
    /// Every breakage so far.
    pub breakages: Vec<Breakage>,
    /// The external loads (force sources) included in `force`.
    pub external: Loads,
    /// Whether the force sources were evaluated at the current time already (after the first
    /// [`Dem::step`] or [`Dem::advance`]).
    pub sources_primed: bool,
    /// Whether the particles were edited through [`Dem::particles_mut`] since the last step
    /// (the next step then refreshes the derived arrays and the Verlet list first).
    pub refresh_pending: bool,
}

impl Dem {
    /// The dynamic state (see the module docs), to restore with [`Dem::restore_state`].
    pub fn state(&self) -> DemState {
        let pair = |s: &PairSlot| PairEntry {
            partner: s.j,
            bond: (s.bond != NO_BOND).then_some(s.bond),
            damping: s.damp,
            history: s.hist,
        };
        let wall = |s: &WallSlot| WallEntry {
            wall: s.wall,
            damping: s.damp,
            history: s.hist,
        };
        DemState {
            particles: self.particles.clone(),
            time_s: self.integ.time,
            steps: self.integ.steps,
            rebuilds: self.verlet.rebuilds,
            force: self.integ.force.clone(),
            torque: self.integ.torque.clone(),
            predicted_velocity: self.integ.vel_pred.clone(),
            predicted_angular_velocity: self.integ.angvel_pred.clone(),
            reference_positions: self.verlet.x_ref.clone(),
            pair_start: self.verlet.nb_start.clone(),
            pairs: self.verlet.nb.iter().map(pair).collect(),
            wall_start: self.verlet.wl_start.clone(),
            wall_contacts: self.verlet.wl.iter().map(wall).collect(),
            bonds: self.bonds.list.clone(),
            breakages: self.bonds.breakages.clone(),
            external: self.loads.last.clone(),
            sources_primed: self.loads.primed,
            refresh_pending: self.integ.dirty,
        }
    }

    /// Puts a state taken with [`Dem::state`] into this system, which must have been built
    /// from the same configuration, particles, walls and bonds (the counts, the bonded pairs
    /// and the list's indices are checked: [`DemError::StateMismatch`] names what differs, and
    /// the system is then left unchanged). The next step is then bit-identical to the next
    /// step of the system the state was taken from.
    pub fn restore_state(&mut self, state: DemState) -> Result<(), DemError> {
        self.check_state(&state)
            .map_err(|reason| DemError::StateMismatch { reason })?;
        let DemState {
            particles,
            time_s,
            steps,
            rebuilds,
            force,
            torque,
            predicted_velocity,
            predicted_angular_velocity,
            reference_positions,
            pair_start,
            pairs,
            wall_start,
            wall_contacts,
            bonds,
            breakages,
            external,
            sources_primed,
            refresh_pending,
        } = state;
        self.particles = particles;
        self.integ.time = time_s;
        self.integ.steps = steps;
        self.verlet.rebuilds = rebuilds;
        self.integ.force = force;
        self.integ.torque = torque;
        self.integ.vel_pred = predicted_velocity;
        self.integ.angvel_pred = predicted_angular_velocity;
        self.verlet.x_ref = reference_positions;
        self.verlet.nb_start = pair_start;
        self.verlet.nb = pairs
            .iter()
            .map(|p| PairSlot {
                j: p.partner,
                bond: p.bond.unwrap_or(NO_BOND),
                damp: p.damping,
                hist: p.history,
            })
            .collect();
        self.verlet.wl_start = wall_start;
        self.verlet.wl = wall_contacts
            .iter()
            .map(|w| WallSlot {
                wall: w.wall,
                damp: w.damping,
                hist: w.history,
            })
            .collect();
        self.bonds.list = bonds;
        self.bonds.breakages = breakages;
        // Room for every bond to break, as at construction (see `memory_bound_bytes`).
        let room = self
            .bonds
            .list
            .len()
            .saturating_sub(self.bonds.breakages.len());
        self.bonds.breakages.reserve_exact(room);
        self.loads.ext.clone_from(&external);
        self.loads.last = external;
        self.loads.primed = sources_primed;
        self.integ.dirty = refresh_pending;
        self.refresh_inverse_masses();
        self.index_pairs();
        Ok(())
    }

    /// What makes `state` unusable for this system, if anything.
    fn check_state(&self, s: &DemState) -> Result<(), String> {
        let n = self.particles.len();
        let p = &s.particles;
        let per_particle = [
            ("particles.position", p.position.len()),
            ("particles.velocity", p.velocity.len()),
            ("particles.angle", p.angle.len()),
            ("particles.angular_velocity", p.angular_velocity.len()),
            ("particles.radius", p.radius.len()),
            ("particles.mass", p.mass.len()),
            ("particles.inertia", p.inertia.len()),
            ("particles.material", p.material.len()),
            ("particles.added_mass", p.added_mass.len()),
            ("particles.added_inertia", p.added_inertia.len()),
            ("particles.extra_force", p.extra_force.len()),
            ("particles.extra_torque", p.extra_torque.len()),
            ("particles.fixed", p.fixed.len()),
            ("force", s.force.len()),
            ("torque", s.torque.len()),
            ("predicted_velocity", s.predicted_velocity.len()),
            (
                "predicted_angular_velocity",
                s.predicted_angular_velocity.len(),
            ),
            ("reference_positions", s.reference_positions.len()),
            ("external.force", s.external.force.len()),
            ("external.torque", s.external.torque.len()),
        ];
        for (what, len) in per_particle {
            if len != n {
                return Err(format!("{what} has {len} entries for {n} particles"));
            }
        }
        check_starts("pair_start", &s.pair_start, n, s.pairs.len())?;
        check_starts("wall_start", &s.wall_start, n, s.wall_contacts.len())?;
        for i in 0..n {
            let (a, b) = (s.pair_start[i] as usize, s.pair_start[i + 1] as usize);
            for e in &s.pairs[a..b] {
                if e.partner as usize >= n || e.partner as usize <= i {
                    return Err(format!(
                        "particle {i} lists partner {} (partners are higher indices below {n})",
                        e.partner
                    ));
                }
                if let Some(k) = e.bond {
                    match s.bonds.get(k as usize) {
                        Some(bond) if (bond.i, bond.j) == (i, e.partner as usize) => {}
                        _ => {
                            return Err(format!(
                                "pair ({i}, {}) names bond {k}, which does not join them",
                                e.partner
                            ));
                        }
                    }
                }
            }
        }
        if let Some(w) = s
            .wall_contacts
            .iter()
            .find(|w| w.wall as usize >= self.settings.walls.len())
        {
            return Err(format!(
                "a wall contact names wall {} of {}",
                w.wall,
                self.settings.walls.len()
            ));
        }
        if s.bonds.len() != self.bonds.list.len() {
            return Err(format!(
                "{} bonds for a system with {}",
                s.bonds.len(),
                self.bonds.list.len()
            ));
        }
        if let Some((k, b)) = s
            .bonds
            .iter()
            .enumerate()
            .find(|(k, b)| (b.i, b.j) != (self.bonds.list[*k].i, self.bonds.list[*k].j))
        {
            return Err(format!(
                "bond {k} joins ({}, {}), the system's joins ({}, {})",
                b.i, b.j, self.bonds.list[k].i, self.bonds.list[k].j
            ));
        }
        if let Some(b) = s
            .breakages
            .iter()
            .find(|b| b.particles.0 >= n || b.particles.1 >= n)
        {
            return Err(format!(
                "a breakage names particles {:?} of {n}",
                b.particles
            ));
        }
        Ok(())
    }
}

/// Checks a CSR start array: n + 1 entries, from 0, non-decreasing, ending at `len`.
fn check_starts(what: &str, starts: &[u32], n: usize, len: usize) -> Result<(), String> {
    if starts.len() != n + 1 {
        return Err(format!(
            "{what} has {} entries for {n} particles (expected {})",
            starts.len(),
            n + 1
        ));
    }
    if starts[0] != 0 || starts[n] as usize != len || starts.windows(2).any(|w| w[0] > w[1]) {
        return Err(format!(
            "{what} is not a non-decreasing index from 0 to {len}"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::{
        BondCreation, BondLaw, Dem, DemConfig, DemError, Domain, GravityBuoyancy, Particles, Wall,
    };
    use glam::DVec2;

    /// A small bed: a bonded pair and loose disks falling onto the floor and each other, so
    /// that contacts, walls, bonds and their histories are all in use.
    fn bed() -> Dem {
        let (min, max) = (DVec2::ZERO, DVec2::splat(0.04));
        let mut p = Particles::new(1.0);
        for (k, &(x, y)) in [
            (0.010, 0.0021),
            (0.0141, 0.0021),
            (0.012, 0.0062),
            (0.016, 0.0105),
            (0.02, 0.0021),
            (0.0115, 0.0148),
        ]
        .iter()
        .enumerate()
        {
            let i = p.push_disk(DVec2::new(x, y), 2e-3, 2650.0);
            p.velocity[i] = DVec2::new(0.02 * (k as f64 - 2.5), -0.05);
        }
        let mut config = DemConfig::new(Domain::new(min, max));
        config.contact.normal_stiffness_n_per_m = 1e6;
        config.contact.tangential_stiffness_n_per_m = 4e5;
        config.bond = Some(BondLaw {
            normal_stiffness_n_per_m: 1e6,
            tangential_stiffness_n_per_m: 4e5,
            ..BondLaw::default()
        });
        Dem::new(
            config,
            p,
            Wall::axis_aligned_box(min, max).to_vec(),
            BondCreation::Explicit {
                pairs: vec![(0, 1)],
            },
        )
        .unwrap()
    }

    #[test]
    fn a_restored_system_steps_bit_for_bit_as_the_original() {
        let mut gravity = GravityBuoyancy::default();
        let mut a = bed();
        for _ in 0..3000 {
            a.step(&mut gravity).unwrap();
        }
        let saved = a.state();
        assert!(
            saved.pairs.iter().any(|p| p.history.tangential_m != 0.0)
                || saved
                    .wall_contacts
                    .iter()
                    .any(|w| w.history.tangential_m != 0.0),
            "the test must carry tangential history"
        );
        let mut b = bed();
        b.restore_state(saved.clone()).unwrap();
        assert_eq!(b.state(), saved);
        for _ in 0..3000 {
            a.step(&mut gravity).unwrap();
            b.step(&mut gravity).unwrap();
        }
        assert!(
            a.rebuilds() > saved.rebuilds,
            "the list must be rebuilt after the restore"
        );
        assert_eq!(a.state(), b.state());
    }

    #[test]
    fn a_state_of_another_system_is_refused_and_leaves_the_system_unchanged() {
        let mut gravity = GravityBuoyancy::default();
        let mut a = bed();
        a.step(&mut gravity).unwrap();
        let mut saved = a.state();
        saved.force.pop();
        let mut b = bed();
        let before = b.state();
        match b.restore_state(saved) {
            Err(e @ DemError::StateMismatch { .. }) => {
                assert!(e.to_string().contains("force has 5 entries"), "{e}")
            }
            other => panic!("expected a mismatch, got {other:?}"),
        }
        assert_eq!(b.state(), before);
        let mut other = a.state();
        other.bonds[0].j = 2;
        assert!(b.restore_state(other).is_err());
    }
}
