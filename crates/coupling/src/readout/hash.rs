//! [`Simulation::state_hash`]: a 64-bit FNV-1a hash of the whole state.

use crate::simulation::Simulation;
use glam::DVec2;

impl Simulation {
    /// A 64-bit FNV-1a hash of the complete state: clock, fluid populations and force field,
    /// the immersed boundary's history, grains (kinematics, forces, contact history, bonds,
    /// breakages, held loads, acceleration history, implicit response masses and carried load)
    /// and bubbles (full states, held and implicit loads, response masses, contact loads,
    /// history). Equal hashes mean bit-identical runs (determinism tests).
    pub fn state_hash(&self) -> u64 {
        let mut h = Fnv::default();
        h.u64(self.step_count());
        if let Some(f) = self.fluid() {
            let l = &f.lattice;
            for j in 0..l.ny() {
                for i in 0..l.nx() {
                    for v in l.populations(i, j) {
                        h.f64(v);
                    }
                }
            }
            let (fx, fy) = l.force_field();
            fx.iter().chain(fy).for_each(|&v| h.f64(v));
            if let Some(im) = &f.immersed {
                for m in im.internal_previous.iter().flatten() {
                    h.vec(m.linear);
                    h.f64(m.angular);
                    h.f64(m.volume);
                }
            }
        }
        if let Some(g) = self.grains() {
            let p = g.dem.particles();
            for i in 0..p.len() {
                h.vec(p.position[i]);
                h.vec(p.velocity[i]);
                h.f64(p.angle[i]);
                h.f64(p.angular_velocity[i]);
                h.vec(p.extra_force[i]);
                h.f64(p.extra_torque[i]);
                h.vec(g.dem.forces()[i]);
                h.f64(g.dem.torques()[i]);
                hash_history(&mut h, &g.history[i]);
            }
            for b in g.dem.bonds() {
                h.u64(b.i as u64);
                h.u64(b.j as u64);
                h.f64(b.min_overlap_m);
                h.f64(b.tangential_m);
                h.f64(b.normal_force_n);
                h.f64(b.tangential_force_n);
                h.u64(b.broken as u64);
            }
            for b in g.dem.breakages() {
                h.f64(b.time_s);
                h.vec(b.position);
            }
            // The contacts' tangential and rolling history, in the neighbour list's order.
            let state = g.dem.state();
            for c in &state.pairs {
                h.u64(c.partner as u64);
                h.f64(c.history.tangential_m);
                h.f64(c.history.rolling_rad);
            }
            for c in &state.wall_contacts {
                h.u64(c.wall as u64);
                h.f64(c.history.tangential_m);
                h.f64(c.history.rolling_rad);
            }
            hash_loads(&mut h, &g.held);
            hash_loads(&mut h, &g.virtual_load);
            hash_loads(&mut h, &g.implicit_carry);
            g.response_mass
                .iter()
                .flatten()
                .flatten()
                .for_each(|&k| h.f64(k));
            if let Some((m, i)) = &g.previous {
                hash_loads(&mut h, m);
                hash_loads(&mut h, i);
            }
        }
        if let Some(b) = self.bubbles() {
            for s in b.bubbles.states() {
                h.vec(s.position);
                h.vec(s.velocity);
                h.f64(s.angular_velocity);
                h.f64(s.radius);
                h.f64(s.mass);
                h.f64(s.radius_rate);
            }
            for hist in &b.history {
                hash_history(&mut h, hist);
            }
            hash_loads(&mut h, &b.held);
            hash_loads(&mut h, &b.implicit_load);
            hash_loads(&mut h, &b.implicit_marker);
            b.response_mass
                .iter()
                .flatten()
                .flatten()
                .for_each(|&k| h.f64(k));
            hash_loads(&mut h, &b.contact);
            hash_loads(&mut h, &b.contact_before);
            if let Some((m, i)) = &b.previous {
                hash_loads(&mut h, m);
                hash_loads(&mut h, i);
            }
        }
        if let Some(r) = &self.rigid {
            for d in &r.disks {
                h.vec(d.centre);
                h.vec(d.velocity);
                h.f64(d.angle);
                h.f64(d.angular_velocity);
            }
            for hist in &r.history {
                hash_history(&mut h, hist);
            }
            hash_loads(&mut h, &r.held);
            if let Some((m, i)) = &r.previous {
                hash_loads(&mut h, m);
                hash_loads(&mut h, i);
            }
        }
        h.0
    }
}

fn hash_loads(h: &mut Fnv, l: &ebullition_dem::Loads) {
    l.force.iter().for_each(|&f| h.vec(f));
    l.torque.iter().for_each(|&t| h.f64(t));
}

fn hash_history(h: &mut Fnv, hist: &ebullition_ibm::AccelerationHistory) {
    use ebullition_ibm::Extrapolation;
    for order in [Extrapolation::Constant, Extrapolation::Linear] {
        let (a, alpha) = hist.extrapolated(order);
        h.vec(a);
        h.f64(alpha);
    }
}

/// FNV-1a, 64 bit: stable across platforms and Rust versions (unlike `DefaultHasher`).
struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    fn u64(&mut self, v: u64) {
        for byte in v.to_le_bytes() {
            self.0 ^= byte as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    fn vec(&mut self, v: DVec2) {
        self.f64(v.x);
        self.f64(v.y);
    }
}
