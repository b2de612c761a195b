//! Settling a generated packing before the run (`packing.settle = "dry"`).

use super::common::sand_fast;
use crate::phases::GrainDraft;
use crate::phases::settle::REST_SPEED_FRACTION;
use crate::scene::{Scene, Settle};

/// sand-fast shrunk to 24 mm and 25 grains, settled.
fn settled_scene() -> Scene {
    let mut s = sand_fast(120.0, 25);
    s.packing.as_mut().unwrap().settle = Settle::Dry;
    s
}

fn draft(s: &Scene) -> GrainDraft {
    GrainDraft::new(s).unwrap().expect("grains")
}

#[test]
fn a_settled_packing_rests_lower_is_deterministic_and_bonds_where_it_rests() {
    let s = settled_scene();
    let d = draft(&s);
    let report = d.settled.clone().expect("a settling report");
    // At rest by the module's rule, lower than generated, and within the domain.
    let g_reduced: f64 = 9.81 * (1.0 - 1000.0 / 2650.0);
    assert!(report.final_speed_m_s < report.rest_speed_m_s, "{report:?}");
    // The smallest drawn radius sets the speed scale.
    let r_min = d
        .particles
        .radius
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    assert!(
        (report.rest_speed_m_s / (REST_SPEED_FRACTION * (g_reduced * r_min).sqrt()) - 1.0).abs()
            < 1e-12
    );
    assert!(report.top_drop_m > 0.0, "{report:?}");
    let p = &d.particles;
    let l = s.domain.width;
    for i in 0..p.len() {
        let (x, r) = (p.position[i], p.radius[i]);
        assert!(x.x - r > -1e-3 * r && x.x + r < l + 1e-3 * r && x.y - r > -1e-3 * r);
        assert_eq!(p.velocity[i].length(), 0.0);
        // Overlaps are those of resting contacts: the bed's weight over k_n, far below 1 % of
        // a radius.
        for j in i + 1..p.len() {
            let overlap = p.radius[i] + p.radius[j] - (p.position[j] - x).length();
            assert!(
                overlap < 1e-2 * r.min(p.radius[j]),
                "{i}, {j}: {overlap:.3e} m"
            );
        }
    }
    // Deterministic, whatever the thread count.
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let again = pool.install(|| draft(&s));
        assert_eq!(
            again.particles.position, d.particles.position,
            "{threads} threads"
        );
        assert_eq!(again.bonds, d.bonds, "{threads} threads");
    }
    // Bonded where the grains rest: the settled packing, its grains touching, has more bonds
    // than the generated one, whose grains all keep their 1 % gap.
    let mut loose = s.clone();
    loose.packing.as_mut().unwrap().settle = Settle::None;
    let generated = draft(&loose);
    assert!(generated.settled.is_none());
    assert!(
        d.bonds.len() > generated.bonds.len(),
        "settled {} bonds against {} generated",
        d.bonds.len(),
        generated.bonds.len()
    );
}

#[test]
fn settling_needs_grains_that_sink() {
    let mut s = settled_scene();
    s.dem.as_mut().unwrap().density = 900.0;
    let Err(e) = GrainDraft::new(&s) else {
        panic!("grains that float were settled");
    };
    let e = e.to_string();
    assert!(e.contains("packing.settle"), "{e}");
}

#[test]
fn a_settled_run_resumes_bit_for_bit_without_settling_anew() {
    let mut s = settled_scene();
    s.bubble.clear();
    let mut sim = crate::Simulation::from_scene(&s).unwrap();
    assert!(sim.settled().is_some());
    for _ in 0..5 {
        sim.step().unwrap();
    }
    let bytes = crate::checkpoint::Checkpoint::encode(&sim, "scene text");
    let saved = crate::checkpoint::Checkpoint::decode(&bytes, "memory").unwrap();
    let mut resumed = saved.restore(&s).unwrap();
    assert!(
        resumed.settled().is_none(),
        "a resumed run reports no settling"
    );
    for _ in 0..5 {
        sim.step().unwrap();
        resumed.step().unwrap();
    }
    let (a, b) = (
        sim.grains().unwrap().dem.particles(),
        resumed.grains().unwrap().dem.particles(),
    );
    assert_eq!(a.position, b.position);
    assert_eq!(a.velocity, b.velocity);
}
