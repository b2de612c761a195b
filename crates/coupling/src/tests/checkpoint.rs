//! Checkpoints: save → load → restore gives the saved state, and the restored simulation steps
//! bit for bit as the one that was saved (state hash, DEM state with its contact history).

use super::common::*;
use crate::checkpoint::{
    Checkpoint, CheckpointError, FORMAT_VERSION, HEADER_LEN, MAX_CHECKPOINT_BYTES, MAX_SCENE_BYTES,
};
use crate::scene::{Grain, Packing, Scene};
use crate::{Motion, RigidDisk, Simulation};
use glam::DVec2;

/// `sand-fast` shrunk, with a grain just above the driven bubble (contact after about ten
/// steps) and the packing's bonded pairs: fluid, IBM, grains with contact history, bonds and a
/// bubble pushing grains.
fn three_phase() -> Scene {
    let mut scene = sand_fast(80.0, 12);
    scene.bubble[0].drive_value = 0.05;
    let b = scene.bubble[0].clone();
    scene.grain = vec![Grain::new(b.x, b.y + b.radius + 1.5e-3 + 2e-5, 1.5e-3)];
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

/// FNV-1a 64, as the checkpoint's payload checksum (to patch a field and keep the file valid).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// `bytes` with the u64 at `at` set to `value` and the checksum made to match.
fn patched(bytes: &[u8], at: usize, value: u64) -> Vec<u8> {
    let mut out = bytes.to_vec();
    out[at..at + 8].copy_from_slice(&value.to_le_bytes());
    let sum = fnv1a(&out[HEADER_LEN..]);
    out[24..32].copy_from_slice(&sum.to_le_bytes());
    out
}

/// A fresh file name in the temporary folder, unique to this test process.
fn temp_file(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!(
        "ebullition-checkpoint-{}-{name}",
        std::process::id()
    ))
}

/// The state's length in a checkpoint's bytes: the payload after the scene text and the fixed
/// part.
fn state_bytes(bytes: &[u8], scene: &str) -> u64 {
    (bytes.len() - HEADER_LEN - 8 - scene.len() - 73) as u64
}

/// A header that announces 7 GB is refused at once: from the file's size when the file is
/// short; from the scene's state limit when the file is that long (sparse), after reading only
/// the header and the scene text; from the absolute cap above 16 GiB.
#[test]
fn a_header_announcing_7_gb_is_refused_without_allocating_it() {
    use std::time::{Duration, Instant};
    let scene = tube_fast(0.2);
    let sim = Simulation::from_scene(&scene).unwrap();
    let text = "name = \"tube-fast\"\n";
    let bytes = Checkpoint::encode(&sim, text);
    let seven = 7_000_000_000u64;
    let mut head = bytes.clone();
    head[16..24].copy_from_slice(&seven.to_le_bytes());
    // Short: the file ends long before the announced end.
    let path = temp_file("7gb-short.bin");
    std::fs::write(&path, &head).unwrap();
    let t = Instant::now();
    let err = Checkpoint::read(&path).unwrap_err();
    assert!(t.elapsed() < Duration::from_secs(1), "{:?}", t.elapsed());
    assert!(
        matches!(err, CheckpointError::Format { offset, .. } if offset == bytes.len() as u64),
        "{err}"
    );
    let message = err.to_string();
    assert!(
        message.contains(&path.display().to_string())
            && message.contains("7000000032")
            && message.contains("truncated"),
        "{message}"
    );
    let err = Checkpoint::decode(&head, "7gb.bin").unwrap_err();
    assert!(err.to_string().contains("truncated"), "{err}");
    std::fs::remove_file(&path).unwrap();
    // Over the absolute cap: refused from the header alone.
    let mut huge = bytes.clone();
    huge[16..24].copy_from_slice(&(17u64 << 30).to_le_bytes());
    let err = Checkpoint::decode(&huge, "17gib.bin").unwrap_err();
    assert!(
        matches!(
            err,
            CheckpointError::TooLarge { offset: 16, announced, limit, .. }
                if announced == 17 << 30 && limit == MAX_CHECKPOINT_BYTES
        ),
        "{err}"
    );
    // A scene text over 1 MiB: refused from its length.
    let long_scene = patched(&bytes, HEADER_LEN, 2 << 20);
    let err = Checkpoint::decode(&long_scene, "scene.bin").unwrap_err();
    assert!(
        matches!(err, CheckpointError::TooLarge { offset: 32, announced, limit, .. }
            if announced == 2 << 20 && limit == MAX_SCENE_BYTES),
        "{err}"
    );
    // As long as it says (a sparse file): the header and the scene are read, the state is
    // refused against what the scene can need.
    #[cfg(unix)]
    {
        let path = temp_file("7gb-sparse.bin");
        let fixed = HEADER_LEN + 8 + text.len() + 73;
        std::fs::write(&path, &head[..fixed]).unwrap();
        std::fs::OpenOptions::new()
            .write(true)
            .open(&path)
            .unwrap()
            .set_len(HEADER_LEN as u64 + seven)
            .unwrap();
        let t = Instant::now();
        let opened = Checkpoint::open(&path).unwrap();
        assert_eq!((opened.scene(), opened.payload_len()), (text, seven));
        let limit = Checkpoint::state_limit(&scene);
        let err = opened.finish(limit).unwrap_err();
        assert!(t.elapsed() < Duration::from_secs(1), "{:?}", t.elapsed());
        let state = seven - (fixed - HEADER_LEN) as u64;
        assert!(
            matches!(err, CheckpointError::TooLarge { offset: 16, announced, limit: l, .. }
                if announced == state && l == limit),
            "{err}"
        );
        let message = err.to_string();
        assert!(
            message.contains(&path.display().to_string())
                && message.contains(&format!("{state} bytes"))
                && message.contains(&format!("{limit} bytes")),
            "{message}"
        );
        std::fs::remove_file(&path).unwrap();
    }
}

#[test]
fn a_file_longer_than_its_header_announces_is_refused() {
    let scene = tube_fast(0.2);
    let sim = Simulation::from_scene(&scene).unwrap();
    let mut bytes = Checkpoint::encode(&sim, "s");
    let end = bytes.len() as u64;
    bytes.push(0);
    let err = Checkpoint::decode(&bytes, "long.bin").unwrap_err();
    assert!(
        matches!(err, CheckpointError::Format { offset, .. } if offset == end),
        "{err}"
    );
    let path = temp_file("long.bin");
    std::fs::write(&path, &bytes).unwrap();
    let err = Checkpoint::read(&path).unwrap_err();
    assert!(
        matches!(err, CheckpointError::Format { offset, .. } if offset == end),
        "{err}"
    );
    assert!(err.to_string().contains("1 bytes follow"), "{err}");
    // The same file without the extra byte reads back.
    std::fs::write(&path, &bytes[..end as usize]).unwrap();
    let ck = Checkpoint::read(&path).unwrap();
    let restored = ck.restore(&scene).unwrap();
    assert_eq!(restored.state_hash(), sim.state_hash());
    std::fs::remove_file(&path).unwrap();
}

/// The sizes in the fixed part are checked against the scene before the scene is built: a
/// scene that would not build still gets the size mismatch.
#[test]
fn sizes_that_differ_from_the_scene_are_refused_before_the_build() {
    let scene = tube_fast(0.2);
    let (nx, ny) = scene.lattice_size().unwrap();
    let mut sim = Simulation::from_scene(&scene).unwrap();
    sim.step().unwrap();
    let text = "s";
    let bytes = Checkpoint::encode(&sim, text);
    // The fixed part after the scene: step, time, Δt, hash, phases, then nx.
    let nx_at = HEADER_LEN + 8 + text.len() + 4 * 8 + 1;
    let other = patched(&bytes, nx_at, nx as u64 + 1);
    let saved = Checkpoint::decode(&other, "nx.bin").unwrap();
    let mut broken = scene.clone();
    broken.fluid.viscosity = -1.0;
    for s in [&scene, &broken] {
        let err = saved.restore(s).unwrap_err();
        let message = err.to_string();
        assert!(
            matches!(err, CheckpointError::Mismatch { .. })
                && message.contains(&format!(
                    "the checkpoint's lattice is {} × {ny}, the scene's {nx} × {ny}",
                    nx + 1
                )),
            "{message}"
        );
    }
    // The broken scene does not build: the size check came first.
    let saved = Checkpoint::decode(&bytes, "ok.bin").unwrap();
    let err = saved.restore(&broken).unwrap_err().to_string();
    assert!(err.contains("does not build"), "{err}");
    // Grains and bubbles likewise.
    let grains = patched(&bytes, nx_at + 16, 3);
    let err = Checkpoint::decode(&grains, "g.bin")
        .unwrap()
        .restore(&broken)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("the checkpoint has 3 grains, the scene 0"),
        "{err}"
    );
    let bubbles = patched(&bytes, nx_at + 24, 5);
    let err = Checkpoint::decode(&bubbles, "b.bin")
        .unwrap()
        .restore(&broken)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("the checkpoint has 5 bubbles, the scene 2"),
        "{err}"
    );
}

#[cfg(unix)]
#[test]
fn dev_zero_and_folders_are_refused() {
    let t = std::time::Instant::now();
    let err = Checkpoint::read(std::path::Path::new("/dev/zero")).unwrap_err();
    assert!(
        matches!(err, CheckpointError::Format { offset: 0, .. }),
        "{err}"
    );
    assert!(
        err.to_string()
            .starts_with("/dev/zero: byte 0: not a regular file"),
        "{err}"
    );
    let err = Checkpoint::read(&std::env::temp_dir()).unwrap_err();
    assert!(err.to_string().contains("not a regular file"), "{err}");
    assert!(t.elapsed() < std::time::Duration::from_secs(1));
}

/// The states of the presets' shrunk scenes, after some steps, stay within twice the build's
/// buffers plus 1 MiB (under half of `memory_bytes` in fact), and within
/// [`Checkpoint::state_limit`]; a grains-only bed, whose contact lists are not among the
/// buffers, stays within the limit without its 1 MiB.
#[test]
fn states_stay_within_the_state_limit() {
    let mut dense = empty("bed", 0.06, 0.06);
    dense.dem = Some(sand_dem());
    dense.packing = Some(Packing {
        seed: 1,
        count: 4000,
        radius_min: 4e-4,
        radius_max: 5e-4,
        region: None,
        gap: 0.01,
        settle: Default::default(),
    });
    dense.bonds = sand_fast(80.0, 12).bonds;
    dense.run.dt = Some(2e-5);
    for (scene, steps, slack) in [
        (tube_fast(0.2), 20, true),
        (three_phase(), 20, true),
        (silt_fast(40.0, 40), 20, true),
        (dense, 5, false),
    ] {
        let mut sim = Simulation::from_scene(&scene).unwrap();
        for _ in 0..steps {
            sim.step().unwrap();
        }
        let bytes = Checkpoint::encode(&sim, "s");
        let state = state_bytes(&bytes, "s");
        let memory = crate::derived(&scene).memory_bytes as u64;
        let limit = Checkpoint::state_limit(&scene);
        let name = &scene.name;
        eprintln!("{name}: state {state} B, memory_bytes {memory} B, limit {limit} B");
        if slack {
            assert!(state <= memory, "{name}: {state} > {memory}");
            assert!(limit >= 2 * memory + (1 << 20));
        } else {
            assert!(
                state <= limit - (1 << 20),
                "{name}: {state} > {limit} − 1 MiB"
            );
        }
        let saved = Checkpoint::decode(&bytes, "ck.bin").unwrap();
        assert_eq!(
            saved.restore(&scene).unwrap().state_hash(),
            sim.state_hash()
        );
    }
}
