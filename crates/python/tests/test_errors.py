"""Every class of scene error raises SceneError with its key, and the message is the command
line's, word for word."""

import pytest

import ebullition as eb

from conftest import run_cli

MINIMAL = """name = "box"

[domain]
width = 0.01
height = 0.02

[run]
end_time = 0.001

[lattice]
spacing = 5.0e-4
dt = 1.0e-4
tau = 0.53
"""

# (what is wrong, the text, the key the error names, its line)
CASES = [
    ("unknown key", MINIMAL.replace("tau = 0.53", "tau = 0.53\ntaux = 1"), "lattice.taux", 14),
    ("wrong type", MINIMAL.replace("tau = 0.53", 'tau = "half"'), "lattice.tau", 13),
    ("out of its domain", MINIMAL.replace("tau = 0.53", "tau = 0.4"), "lattice.tau", 13),
    ("not finite", MINIMAL.replace("width = 0.01", "width = nan"), "domain.width", 4),
    ("missing key", MINIMAL.replace("height = 0.02\n", ""), "domain.height", 3),
    ("unknown variant", MINIMAL + 'collision = "lbgk"\n', "lattice.collision", 14),
    ("duplicate key", MINIMAL.replace("tau = 0.53", "tau = 0.53\ntau = 0.6"), "lattice.tau", 14),
    (
        "missing key in an array entry",
        MINIMAL + "\n[[bubble]]\nx = 0.005\ny = 0.005\nradius = 0.001\n\n[[bubble]]\nx = 0.005\ny = 0.012\n",
        "bubble[1].radius",
        None,
    ),
    ("TOML syntax", MINIMAL.replace("tau = 0.53", "tau = = 0.53"), "", 13),
]


@pytest.mark.parametrize("what,text,key,line", CASES, ids=[c[0] for c in CASES])
def test_scene_errors_name_the_key_as_the_cli_does(cli, tmp_path, what, text, key, line):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(eb.SceneError) as caught:
        eb.Scene.from_file(path)
    e = caught.value
    assert isinstance(e, ValueError) and isinstance(e, eb.EbullitionError)
    assert e.key == key, what
    assert e.file == str(path)
    if line is not None:
        assert e.line == line, what
    p = run_cli(cli, "check", path, check=False)
    assert p.returncode == 2
    assert p.stderr.strip() == f"error: {e}", what
    # The same text from a string names the same key and line.
    with pytest.raises(eb.SceneError) as again:
        eb.Scene.from_toml(text, name="inline")
    assert (again.value.key, again.value.line, again.value.file) == (key, e.line, "inline")


def test_file_level_errors_have_an_empty_key(tmp_path):
    missing = tmp_path / "missing.toml"
    with pytest.raises(eb.SceneError) as caught:
        eb.Scene.from_file(missing)
    assert caught.value.key == "" and "cannot read" in caught.value.reason
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b'name = "\xff"\n')
    with pytest.raises(eb.SceneError) as caught:
        eb.Scene.from_file(binary)
    assert caught.value.key == "name" and caught.value.line == 1 and "UTF-8" in str(caught.value)
    huge = tmp_path / "huge.toml"
    huge.write_text("# " + "x" * (1 << 20))
    with pytest.raises(eb.SceneError) as caught:
        eb.Scene.from_file(huge)
    assert caught.value.key == "" and "MiB" in str(caught.value)
    with pytest.raises(eb.SceneError) as caught:
        eb.Scene.preset("no-such-preset")
    assert "tube-fast" in str(caught.value)


def test_setting_a_bad_value_names_the_key_and_keeps_the_scene():
    scene = eb.Scene.preset("tube-fast")
    before = scene.to_dict()
    for key, value in [
        ("lattice.tau", 0.4),
        ("lattice.tau", "half"),
        ("lattice.taux", 1.0),
        ("bubble[0].radius", -1.0),
        ("run.end_time", float("nan")),
        ("lattice.collision", "lbgk"),
    ]:
        with pytest.raises(eb.SceneError) as caught:
            scene[key] = value
        assert caught.value.key == key, (key, value, str(caught.value))
        assert caught.value.file == "tube-fast" and caught.value.line is None
    with pytest.raises(eb.SceneError) as caught:
        scene["bubble[9].radius"] = 1e-3
    assert caught.value.key == "bubble[9].radius"
    assert scene.to_dict() == before
    with pytest.raises(KeyError):
        scene["lattice.no_such_key"]


def test_dicts_round_trip_and_validate():
    scene = eb.Scene.preset("sand-fast")
    d = scene.to_dict()
    assert eb.Scene.from_dict(d) == scene
    d["lattice"]["tau"] = 0.3
    with pytest.raises(eb.SceneError) as caught:
        eb.Scene.from_dict(d)
    assert caught.value.key == "lattice.tau" and caught.value.file == "<dict>"
    d["lattice"]["tau"] = object()
    with pytest.raises(eb.SceneError) as caught:
        eb.Scene.from_dict(d)
    assert caught.value.key == "" and "lattice.tau" in caught.value.reason
    # None leaves a key out: its default applies.
    d = scene.to_dict()
    d["lattice"]["tau_minus_max"] = None
    default = eb.Scene.from_toml(MINIMAL)["lattice.tau_minus_max"]
    assert scene["lattice.tau_minus_max"] != default
    assert eb.Scene.from_dict(d)["lattice.tau_minus_max"] == default


def test_check_is_the_cli_report(cli):
    import json

    scene = eb.Scene.preset("sand-fast")
    mine = scene.check()
    p = run_cli(cli, "check", "sand-fast", "--json", "--trial-steps", 0, check=False)
    theirs = json.loads(p.stdout)
    assert mine == theirs
    assert {"code", "severity", "message"} <= set(mine["findings"][0])
    assert mine["derived"]["tau"] == scene["lattice.tau"]


def test_a_scene_with_error_findings_needs_force():
    scene = eb.Scene.preset("tube-fast")
    scene["lattice.dt"] = scene.dt * 40  # Mach far above the limit
    report = scene.check()
    assert any(f["severity"] == "error" for f in report["findings"])
    with pytest.raises(eb.SimulationError) as caught:
        eb.Simulation(scene, threads=1)
    assert "force=True" in str(caught.value)
    sim = eb.Simulation(scene, threads=1, force=True)
    with pytest.raises(eb.DivergedError) as caught:
        sim.step(1000)
    e = caught.value
    # The step that failed is the one after the last the simulation counts.
    assert e.cell is not None and e.step == sim.step_count + 1 and e.step < 1000
    assert e.time == sim.time
    assert "lattice.dt" in e.cause and str(e.step) in str(e)
