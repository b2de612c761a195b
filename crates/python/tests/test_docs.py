"""The guide's Python page, the README's example and the example script run as written."""

import doctest
import os
import re
import subprocess
import sys

from conftest import REPO


def test_the_guide_page_runs_as_a_doctest(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # it writes tube.ckpt
    failures, tried = doctest.testfile(
        str(REPO / "docs" / "python.md"), module_relative=False, optionflags=doctest.ELLIPSIS
    )
    assert tried > 20 and failures == 0
    assert (tmp_path / "tube.ckpt").exists()


def test_the_readme_example_runs(tmp_path, monkeypatch):
    readme = (REPO / "README.md").read_text()
    section = readme[readme.index("## Python") :]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    monkeypatch.chdir(tmp_path)
    scope = {}
    exec(compile(code, "README.md", "exec"), scope)
    sim, rows = scope["sim"], scope["rows"]
    assert abs(sim.time - 0.05) < sim.dt and len(rows["id"]) == 2
    assert scope["speed"].shape == sim.shape


def test_the_example_script_draws_its_figure(tmp_path):
    out = tmp_path / "fig.png"
    script = REPO / "examples" / "python" / "rising_bubbles.py"
    p = subprocess.run(
        [sys.executable, str(script), "--steps", "60", "--threads", "2", "--out", str(out)],
        capture_output=True,
        text=True,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )
    assert p.returncode == 0, p.stderr
    assert out.read_bytes()[1:4] == b"PNG" and "60 steps" in p.stdout
