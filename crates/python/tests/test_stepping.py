"""Checkpoints resume bit for bit, in Python and in the command line, and Ctrl-C leaves a
simulation that steps on."""

import os
import signal
import threading
import time

import pytest

import ebullition as eb

from conftest import read_csv, run_cli, tube_scene


def rows_every(sim, until, every):
    """The bubble columns at every `every`-th step up to `until`, as lists of hex floats."""
    out = {}
    while sim.step_count < until:
        sim.step(every - sim.step_count % every)
        b = sim.bubbles()
        out[sim.step_count] = [[float(v).hex() for v in b[c]] for c in ("x", "y", "vx", "vy", "fy_hydro")]
    return out


def test_checkpoint_and_resume_give_the_rows_of_one_run(cli, tmp_path):
    scene = tube_scene(interval=10)
    whole = eb.Simulation(scene, threads=2)
    reference = rows_every(whole, 160, 10)

    first = eb.Simulation(scene, threads=2)
    part = rows_every(first, 80, 10)
    path = tmp_path / "tube.ckpt"
    first.checkpoint(path)
    del first
    second = eb.Simulation.resume(path, threads=1)
    assert second.step_count == 80 and second.scene == scene
    part.update(rows_every(second, 160, 10))
    assert part == reference
    assert second.state_hash() == whole.state_hash()

    # The command line continues a Python checkpoint, row for row.
    run_cli(cli, "run", "--resume", path, "--steps", 80, "--out", tmp_path / "cli")
    rows = [r for r in read_csv(tmp_path / "cli" / "bubbles.csv") if int(r["step"]) > 80]
    assert {int(r["step"]) for r in rows} == set(range(90, 161, 10))
    for r in rows:
        k = int(r["id"])
        got = [float(r[c]).hex() for c in ("x", "y", "vx", "vy", "fy_hydro")]
        assert got == [col[k] for col in reference[int(r["step"])]]


def test_a_damaged_checkpoint_raises_checkpoint_error(tmp_path):
    sim = eb.Simulation(tube_scene(), threads=1)
    sim.step(3)
    path = tmp_path / "ck.bin"
    sim.checkpoint(path)
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    path.write_bytes(bytes(data))
    with pytest.raises(eb.CheckpointError) as caught:
        eb.Simulation.resume(path)
    assert caught.value.file == str(path) and isinstance(caught.value, OSError)
    with pytest.raises(eb.CheckpointError):
        sim.checkpoint(tmp_path)  # a folder, not a file


def test_keyboard_interrupt_leaves_a_simulation_that_steps_on():
    scene = tube_scene()
    sim = eb.Simulation(scene, threads=2)
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        sim.step(10_000_000)
    timer.join()
    assert time.monotonic() - started < 5.0  # stopped within a step, not at the end
    stopped = sim.step_count
    assert 0 < stopped < 10_000_000
    sim.step(25)
    reference = eb.Simulation(scene, threads=1)
    reference.step(stopped + 25)
    assert sim.state_hash() == reference.state_hash()
    assert sim.bubbles()["y"].tolist() == reference.bubbles()["y"].tolist()


def test_run_stops_at_the_time_asked_and_reports_progress(capsys):
    sim = eb.Simulation(tube_scene(), threads=2)
    sim.run(until=0.002, progress=True)
    assert sim.step_count == round(0.002 / sim.dt)
    err = capsys.readouterr().err
    assert f"step {sim.step_count}/{sim.step_count} (100.0 %)" in err
    sim.run(until=0.001)  # an earlier time: nothing to do
    assert sim.step_count == round(0.002 / sim.dt)
    sim.run(steps=5)
    assert sim.step_count == round(0.002 / sim.dt) + 5
    with pytest.raises(ValueError):
        sim.run(until=float("nan"))


def test_the_package_documents_itself():
    import doctest

    import ebullition

    failures, tried = doctest.testmod(ebullition)
    assert tried >= 4 and failures == 0
    for obj in (eb.Scene, eb.Simulation, eb.Simulation.step, eb.Scene.check, eb.SceneError):
        assert obj.__doc__ and len(obj.__doc__) > 40, obj
    assert "dotted" in eb.Scene.__doc__


def test_the_gil_is_released_while_stepping():
    sim = eb.Simulation(tube_scene(), threads=1)
    sim.step(5)
    done = threading.Event()
    ticks = []

    def count():
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    time.sleep(0.01)
    before = len(ticks)
    started = time.monotonic()
    sim.step(2000)
    stepped = time.monotonic() - started
    during = [x for x in ticks[before:] if started <= x <= started + stepped]
    done.set()
    t.join()
    # Python ran beside the stepping: a tick at least every few milliseconds of it.
    assert stepped > 0.05 and len(during) > 0.2 * stepped / 0.001
