//! A scene's configuration of the fluid phase: the lattice (operator, relaxation, edges, with
//! a `"flow"` pair's inflow and outflow), the immersed boundary and its marker rule.

use crate::scene::{
    EdgePair, IbmMethod, InflowProfile as SceneInflow, KernelChoice, Operator, Scene,
};
use crate::units::SceneUnits;
use ebullition_ibm::{DeltaKernel, Forcing, IbmConfig, MarkerSpacing};
use ebullition_lbm::{Collision, EdgeKind, Edges, InflowProfile, LatticeConfig};

/// The lattice configuration of a scene (edges, operator, relaxation; gravity in the fluid
/// only in the scene's `gravity_in_fluid` mode).
pub fn lattice_config(scene: &Scene, units: &SceneUnits) -> Option<LatticeConfig> {
    let l = scene.lattice.as_ref()?;
    let (nx, ny) = scene.lattice_size()?;
    let collision = match l.collision {
        Operator::Bgk => Collision::Bgk,
        Operator::Trt => Collision::Trt {
            magic: l.trt_magic,
            tau_minus_max: l.tau_minus_max,
        },
        Operator::Mrt => Collision::Mrt {
            s_bulk: l.mrt_bulk_rate,
            s_epsilon: 1.0,
            magic: l.trt_magic,
            tau_minus_max: l.tau_minus_max,
        },
    };
    let edges = lattice_edges(scene, units);
    let force = if l.gravity_in_fluid {
        [0.0, -units.acceleration_lattice(scene.environment.gravity)]
    } else {
        [0.0, 0.0]
    };
    Some(
        LatticeConfig::new(nx, ny, l.tau)
            .with_collision(collision)
            .with_edges(edges)
            .with_force(force)
            .with_streaming(l.streaming)
            .with_storage(l.storage),
    )
}

/// The IBM configuration of a scene: kernel, method, per lattice depth (b is applied in
/// [`SceneUnits::force_si`]).
pub fn ibm_config(scene: &Scene) -> IbmConfig {
    let kernel = match scene.ibm.kernel {
        KernelChoice::Peskin4 => DeltaKernel::Peskin4,
        KernelChoice::Roma3 => DeltaKernel::Roma3,
        KernelChoice::Hat2 => DeltaKernel::Hat2,
    };
    let forcing = match scene.ibm.method {
        IbmMethod::Passes => Forcing::Passes {
            passes: scene.ibm.passes as usize,
        },
        // The reference speed only decides when a slip is round-off: 1e-2 lattice units is
        // well below any speed a scene runs at (Mach 0.02), so 1e-12 of it is round-off.
        IbmMethod::Cg => Forcing::Implicit {
            tolerance: scene.ibm.tolerance.min(0.5),
            reference_speed: 1e-2,
            max_iterations: scene.ibm.passes as usize,
        },
    };
    IbmConfig {
        kernel,
        forcing,
        thickness_lattice: 1.0,
    }
}

/// The marker count rule of a scene.
pub fn marker_spacing(scene: &Scene) -> MarkerSpacing {
    match scene.ibm.markers {
        Some(count) => MarkerSpacing::Count {
            count: count as usize,
        },
        None => MarkerSpacing::Target {
            spacing: scene.ibm.marker_spacing,
        },
    }
}

/// The lattice's four edges from the scene's pairs: walls, periodic pairs, and a `"flow"`
/// pair's velocity inflow (first edge) and pressure outflow (second).
fn lattice_edges(scene: &Scene, units: &SceneUnits) -> Edges {
    let d = &scene.domain;
    let inflow = |normal: [f64; 2]| {
        let speed = d.inflow.map_or(0.0, |i| units.speed_lattice(i.speed));
        let profile = match d.inflow.map(|i| i.profile).unwrap_or_default() {
            SceneInflow::Parabolic => InflowProfile::Parabolic { u_max: speed },
            SceneInflow::Uniform => InflowProfile::Uniform {
                velocity: [normal[0] * speed, normal[1] * speed],
            },
        };
        EdgeKind::Velocity { profile }
    };
    let outflow = EdgeKind::Pressure {
        rho: scene.outflow_density(),
    };
    let pair = |p: EdgePair, normal: [f64; 2]| match p {
        EdgePair::Wall => (EdgeKind::Wall, EdgeKind::Wall),
        EdgePair::Periodic => (EdgeKind::Periodic, EdgeKind::Periodic),
        EdgePair::Flow => (inflow(normal), outflow),
    };
    let (left, right) = pair(d.x_edges, [1.0, 0.0]);
    let (bottom, top) = pair(d.y_edges, [0.0, 1.0]);
    Edges {
        left,
        right,
        bottom,
        top,
    }
}
