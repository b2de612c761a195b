"""Bodies from Python are the command line's rows, bit for bit."""

import ebullition as eb

from conftest import read_csv, run_cli, tube_scene


def test_bubble_rows_are_the_cli_csv_bit_for_bit(cli, tmp_path):
    scene = tube_scene(interval=10)
    path = tmp_path / "tube.toml"
    path.write_text(scene.to_toml())
    run_cli(cli, "run", path, "--steps", 200, "--out", tmp_path / "out", "--threads", 2)
    rows = read_csv(tmp_path / "out" / "bubbles.csv")
    steps = sorted({int(r["step"]) for r in rows})
    assert steps == list(range(0, 201, 10))

    sim = eb.Simulation(eb.Scene.from_file(path), threads=1)
    compared = 0
    for step in steps:
        sim.step(step - sim.step_count)
        b = sim.bubbles()
        expected = [r for r in rows if int(r["step"]) == step]
        assert len(b["id"]) == len(expected) == 2
        for k, row in enumerate(expected):
            for column, text in row.items():
                value = b[column][k]
                if column in ("step", "id"):
                    assert int(value) == int(text), (step, column)
                else:
                    # The CSV holds the shortest text that parses back to the same f64.
                    assert float(value).hex() == float(text).hex(), (step, column, value, text)
                compared += 1
    assert compared == 21 * 2 * 10


def test_grain_rows_columns_and_values_match_grains_csv(cli, tmp_path):
    run_cli(cli, "run", "sand-psm", "--steps", 12, "--out", tmp_path / "out", "--threads", 2)
    rows = read_csv(tmp_path / "out" / "grains.csv")
    last = max(int(r["step"]) for r in rows)
    assert last == 12
    expected = [r for r in rows if int(r["step"]) == last]

    sim = eb.Simulation(eb.Scene.preset("sand-psm"), threads=2)
    sim.step(12)
    g = sim.grains()
    assert list(g) == list(expected[0])
    assert len(g["id"]) == len(expected) > 100
    for k, row in enumerate(expected):
        for column, text in row.items():
            assert float(g[column][k]).hex() == float(text).hex(), (k, column)

    bonds = sim.bonds()
    assert set(bonds) == {"i", "j", "x", "y", "normal_force", "tangential_force", "damage", "broken"}
    assert len(bonds["i"]) > 0 and (bonds["i"] < bonds["j"]).all()
    assert ((bonds["damage"] >= 0) & (bonds["damage"] <= 1)).all()
    broken = sim.broken_bonds()
    assert list(broken) == ["t", "step", "i", "j", "x", "y", "mode"]
    assert len(broken["i"]) == int(bonds["broken"].sum())
    assert set(broken["mode"]) <= {"tension", "shear"}
