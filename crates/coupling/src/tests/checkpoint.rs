//! Checkpoints: save → load → restore gives the saved state, and the restored simulation steps
//! bit for bit as the one that was saved (state hash, DEM state with its contact history).

use super::common::*;
use crate::checkpoint::{Checkpoint, CheckpointError, FORMAT_VERSION, HEADER_LEN};
use crate::scene::{Grain, Scene};
use crate::{Motion, RigidDisk, Simulation};
use glam::DVec2;

/// `sand-fast` shrunk, with a grain just above the driven bubble (contact after about ten
/// steps) and the packing's bonded pairs: fluid, IBM, grains with contact history, bonds and a
/// bubble pushing grains.
fn three_phase() -> Scene {
    let mut scene = sand_fast(80.0, 12);
    scene.bubble[0].drive_value = 0.05;
    let b = scene.bubble[0].clone();
    scene.grain = vec![Grain {
        x: b.x,
        y: b.y + b.radius + 1.5e-3 + 2e-5,
        radius: 1.5e-3,
    }];
    scene
}

fn saved_and_restored(scene: &Scene, steps: u64) -> (Simulation, Simulation) {
    let mut sim = Simulation::from_scene(scene).unwrap();
    for _ in 0..steps {
        sim.step().unwrap();
    }
    let bytes = Checkpoint::encode(&sim, "scene text");
    let saved = Checkpoint::decode(&bytes, "memory").unwrap();
    assert_eq!(saved.step, steps);
    assert_eq!(saved.scene, "scene text");
    assert_eq!(saved.time_s, sim.time_s());
    let restored = saved.restore(scene).unwrap();
    (sim, restored)
}

/// Contacts (grain pairs and grain–wall) that carry a tangential spring.
fn contact_history(s: &ebullition_dem::DemState) -> usize {
    s.pairs
        .iter()
        .filter(|p| p.history.tangential_m != 0.0)
        .count()
        + s.wall_contacts
            .iter()
            .filter(|w| w.history.tangential_m != 0.0)
            .count()
}

#[test]
fn a_restored_three_phase_run_continues_bit_for_bit() {
    let scene = three_phase();
    // Checkpoint at the first step where some contact carries a tangential spring (the
    // packing keeps a gap from the walls and between grains, so contacts form only as the
    // grains settle and the bubble pushes), so that the checkpoint must carry that history.
    let mut probe = Simulation::from_scene(&scene).unwrap();
    while contact_history(&probe.grains().unwrap().dem.state()) == 0 {
        assert!(
            probe.step_count() < 200,
            "no contact history within 200 steps"
        );
        probe.step().unwrap();
    }
    let at = probe.step_count();
    let (mut sim, mut restored) = saved_and_restored(&scene, at);
    assert_eq!(restored.step_count(), at);
    assert_eq!(restored.state_hash(), sim.state_hash());
    let (a, b) = (sim.grains().unwrap(), restored.grains().unwrap());
    assert_eq!(a.dem.state(), b.dem.state());
    assert!(
        contact_history(&a.dem.state()) > 0,
        "the checkpoint must carry DEM contact history"
    );
    let mut touched = false;
    for _ in 0..24 {
        sim.step().unwrap();
        restored.step().unwrap();
        assert_eq!(
            restored.state_hash(),
            sim.state_hash(),
            "step {}",
            sim.step_count()
        );
        touched |= sim.bubbles().unwrap().contact.force[0] != DVec2::ZERO;
    }
    assert_eq!(
        sim.grains().unwrap().dem.state(),
        restored.grains().unwrap().dem.state()
    );
    assert_eq!(sim.bubble_records(), restored.bubble_records());
    assert!(touched, "the bubble must push the grain after the restore");
    assert!(!sim.intact_bonds().is_empty(), "the scene must hold bonds");
}

/// Light grains take the implicit added mass too; the part of the response they get one step
/// later (`implicit_carry`) is state the checkpoint must hold.
#[test]
fn a_restored_run_with_light_grains_continues_bit_for_bit() {
    let mut scene = sand_fast(80.0, 12);
    scene.ibm.implicit_added_mass = true;
    scene.dem.as_mut().unwrap().density = 1100.0;
    let (mut sim, mut restored) = saved_and_restored(&scene, 7);
    let g = sim.grains().unwrap();
    assert!(g.implicit, "the grains must take the implicit added mass");
    assert!(
        g.implicit_carry.force.iter().any(|f| *f != DVec2::ZERO),
        "the test must carry an implicit load"
    );
    for _ in 0..10 {
        sim.step().unwrap();
        restored.step().unwrap();
        assert_eq!(
            restored.state_hash(),
            sim.state_hash(),
            "step {}",
            sim.step_count()
        );
    }
    assert_eq!(
        sim.grains().unwrap().dem.state(),
        restored.grains().unwrap().dem.state()
    );
    assert_eq!(sim.bubble_records(), restored.bubble_records());
}

#[test]
fn a_restored_tube_continues_bit_for_bit() {
    let scene = tube_fast(0.2);
    let (mut sim, mut restored) = saved_and_restored(&scene, 7);
    for _ in 0..10 {
        sim.step().unwrap();
        restored.step().unwrap();
    }
    assert_eq!(restored.state_hash(), sim.state_hash());
    assert_eq!(sim.bubble_records(), restored.bubble_records());
}

#[test]
fn a_checkpoint_at_step_zero_restores_the_fresh_build() {
    let scene = tube_fast(0.2);
    let (mut sim, mut restored) = saved_and_restored(&scene, 0);
    sim.step().unwrap();
    restored.step().unwrap();
    assert_eq!(restored.state_hash(), sim.state_hash());
}

#[test]
fn damaged_or_foreign_checkpoints_are_refused() {
    let scene = tube_fast(0.2);
    let mut sim = Simulation::from_scene(&scene).unwrap();
    sim.step().unwrap();
    let bytes = Checkpoint::encode(&sim, "s");
    // Truncated anywhere: refused with the offset where the file ends.
    for cut in [
        HEADER_LEN - 1,
        HEADER_LEN + 5,
        bytes.len() / 2,
        bytes.len() - 1,
    ] {
        let err = Checkpoint::decode(&bytes[..cut], "ck.bin").unwrap_err();
        assert!(
            matches!(err, CheckpointError::Format { offset, .. } if offset == cut as u64),
            "{err}"
        );
        assert!(err.to_string().contains("truncated"), "{err}");
    }
    // One flipped bit in the state: the checksum refuses it.
    let mut flipped = bytes.clone();
    let k = bytes.len() - 100;
    flipped[k] ^= 0x10;
    let err = Checkpoint::decode(&flipped, "ck.bin")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("ck.bin: byte 24") && err.contains("corrupt"),
        "{err}"
    );
    // Another format version: refused as such.
    let mut other = bytes.clone();
    other[8..12].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
    let err = Checkpoint::decode(&other, "ck.bin").unwrap_err();
    assert!(matches!(err, CheckpointError::Version { .. }), "{err}");
    // Restored into another scene: refused, naming what differs.
    let saved = Checkpoint::decode(&bytes, "ck.bin").unwrap();
    let err = saved.restore(&tube_fast(0.3)).unwrap_err().to_string();
    assert!(
        err.contains("does not fit its scene") && err.contains("lattice"),
        "{err}"
    );
}

/// Rigid disks come only from `SimulationBuilder::rigid_disks`, not from a scene: a checkpoint
/// of a simulation with some records how many, and the restore refuses it before it builds the
/// scene or decodes the state.
#[test]
fn a_checkpoint_with_rigid_disks_is_refused() {
    let scene = tube_fast(0.2);
    let disk = RigidDisk::new(DVec2::new(0.003, 0.008), 8e-4, 1000.0).with_motion(Motion::FIXED);
    let mut sim = Simulation::builder(&scene)
        .rigid_disks(vec![disk])
        .build()
        .unwrap();
    sim.step().unwrap();
    let bytes = Checkpoint::encode(&sim, "s");
    let saved = Checkpoint::decode(&bytes, "ck.bin").unwrap();
    assert_eq!(saved.step, 1);
    let err = saved.restore(&scene).unwrap_err();
    assert!(
        matches!(err, CheckpointError::RigidDisks { count: 1, .. }),
        "{err}"
    );
    let message = err.to_string();
    assert!(
        message.starts_with("ck.bin: ")
            && message.contains("holds 1 rigid disks, which a scene cannot describe yet"),
        "{message}"
    );
    // Without the disks the same scene saves and restores as before.
    let (_, restored) = saved_and_restored(&scene, 1);
    assert!(restored.rigid_disk_records().is_empty());
}
