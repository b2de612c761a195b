"""The fields: shapes, SI units, and the values of the ParaView frame of the same step."""

import numpy as np
import pytest

import ebullition as eb

from conftest import read_frame, run_cli, tube_scene


def test_fields_match_the_frame_of_the_same_step(cli, tmp_path):
    scene = tube_scene(interval=1000)
    path = tmp_path / "tube.toml"
    path.write_text(scene.to_toml())
    run_cli(cli, "run", path, "--steps", 200, "--out", tmp_path / "out", "--threads", 2)
    frame = read_frame(tmp_path / "out" / "fluid_00000200.vti")

    sim = eb.Simulation(scene, threads=2)
    sim.step(200)
    ny, nx = sim.shape
    assert (ny, nx) == (300, 150)
    h = sim.spacing
    assert np.allclose(sim.x, (np.arange(nx) + 0.5) * h) and sim.y.shape == (ny,)

    rho, u, p = sim.density, sim.velocity, sim.pressure
    assert rho.shape == (ny, nx) and p.shape == (ny, nx) and u.shape == (ny, nx, 2)
    assert rho.dtype == u.dtype == p.dtype == np.float64
    # SI: water at about 1000 kg/m³, not the lattice's 1.
    assert abs(rho.mean() - 1000.0) < 1.0

    for name, unit, mine in [("density", "kg/m^3", rho), ("pressure", "Pa", p)]:
        values, attrs = frame[name]
        assert attrs.get("Units") == unit, attrs
        # The frame's cells run x fastest: index i + nx j is row j, column i.
        assert np.array_equal(values[:, 0].reshape(ny, nx), mine), name
    values, attrs = frame["velocity"]
    assert attrs.get("Units") == "m/s" and values.shape == (nx * ny, 3)
    assert np.array_equal(values[:, :2].reshape(ny, nx, 2), u)
    assert np.all(values[:, 2] == 0.0)
    # A spot value, by index: the fluid moves near the rising bubbles.
    j, i = np.unravel_index(np.argmax(np.hypot(u[..., 0], u[..., 1])), (ny, nx))
    assert u[j, i, 1] == values[i + nx * j, 1] and np.hypot(*u[j, i]) > 1e-3

    fields = sim.fields()
    assert np.array_equal(fields["density"], rho) and fields["solid_fraction"] is None
    assert sim.solid_fraction is None  # no grains in the tube


def test_solid_fraction_of_grains_on_partially_saturated_cells():
    sim = eb.Simulation(eb.Scene.preset("sand-psm"), threads=2)
    sim.step(2)
    eps = sim.solid_fraction
    assert eps.shape == sim.shape
    assert eps.min() >= 0.0 and eps.max() <= 1.0
    # The packing covers a band of the box: some cells are fully solid, most are fluid.
    assert (eps == 1.0).any() and (eps == 0.0).mean() > 0.3
    # The covered area is the grains' area at κR (exact disk areas; no grain leaves the box).
    g = sim.grains()
    kappa = sim.scene["ibm.hydraulic_radius_factor"]
    area = np.sum(np.pi * (kappa * g["radius"]) ** 2)
    assert abs(eps.sum() * sim.spacing**2 - area) < 1e-9 * area + 1e-12


def test_read_frame_gives_the_frames_as_the_simulation_has_them(cli, tmp_path):
    scene = tube_scene(interval=1000)
    path = tmp_path / "tube.toml"
    path.write_text(scene.to_toml())
    run_cli(cli, "run", path, "--steps", 50, "--out", tmp_path / "out", "--threads", 2)
    frame = eb.read_frame(tmp_path / "out" / "fluid_00000050.vti")
    sim = eb.Simulation(scene, threads=2)
    sim.step(50)
    assert frame["kind"] == "ImageData" and frame["time"] == sim.time
    a = frame["arrays"]
    assert np.array_equal(a["density"], sim.density) and np.array_equal(a["pressure"], sim.pressure)
    assert a["velocity"].shape == (300, 150, 3) and np.array_equal(a["velocity"][..., :2], sim.velocity)
    assert frame["units"]["density"] == "kg/m^3" and frame["units"]["velocity"] == "m/s"
    # The same values as the independent reader of conftest, array by array.
    for name, (values, _) in read_frame(tmp_path / "out" / "fluid_00000050.vti").items():
        if name != "TimeValue":
            assert np.array_equal(a[name].reshape(values.shape), values), name

    bubbles = eb.read_frame(tmp_path / "out" / "bubbles_00000050.vtp")
    assert bubbles["kind"] == "PolyData"
    b = sim.bubbles()
    assert np.array_equal(bubbles["arrays"]["radius"], b["radius"])
    assert np.array_equal(bubbles["arrays"]["points"][:, :2], np.stack([b["x"], b["y"]], axis=1))


def test_read_frame_refuses_what_it_cannot_read(tmp_path):
    with pytest.raises(OSError):
        eb.read_frame(tmp_path / "missing.vti")
    text = tmp_path / "text.vti"
    text.write_text('<VTKFile type="ImageData"><ImageData></ImageData></VTKFile>')
    with pytest.raises(ValueError):
        eb.read_frame(text)
