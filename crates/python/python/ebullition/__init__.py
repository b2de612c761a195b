"""ebullition: gas bubbles migrating through water-saturated sediment, grain by grain.

A lattice Boltzmann fluid (D2Q9), an immersed boundary, discrete elements for the grains and
discrete bubbles, stepped together. This package reads scenes, steps them and gives the state as
numpy arrays in SI units; it is the same code as the ``ebullition`` command line, so a scene
behaves the same in both, row for row.

- :class:`Scene`: a validated scene (``Scene.preset``, ``Scene.from_file``,
  ``Scene.from_toml``, ``Scene.from_dict``), its keys by dotted path (``scene["lattice.tau"]``),
  and ``scene.check()``, the command line's ``check --json`` report.
- :class:`Simulation`: ``step(n)``, ``run(until=…, progress=True)``, ``checkpoint(path)`` and
  ``Simulation.resume(path)``; the fields ``density``, ``velocity``, ``pressure``,
  ``solid_fraction``; the bodies ``bubbles()``, ``grains()``, ``bonds()``,
  ``broken_bonds()``.
- :func:`presets`: the built-in scenes.
- :func:`read_frame`: a ParaView frame that ``ebullition run`` wrote, as numpy arrays.
- :mod:`ebullition.errors`: ``SceneError``, ``DivergedError``, ``CheckpointError``,
  ``SimulationError``.

>>> import ebullition as eb
>>> scene = eb.Scene.preset("tube-fast")
>>> scene["lattice.tau"]
0.502
>>> try:
...     scene["lattice.tau"] = 0.4
... except eb.SceneError as e:
...     print(e.key)
lattice.tau
>>> scene["lattice.tau"]
0.502
"""

from ebullition import errors
from ebullition._core import Scene, Simulation, __version__, read_frame
from ebullition._core import presets_list as _presets_list
from ebullition.errors import (
    CheckpointError,
    DivergedError,
    EbullitionError,
    SceneError,
    SimulationError,
)


def presets():
    """The built-in scenes: a list of dicts with ``name`` and ``description``.

    The paper's ``tube``, ``sand`` and ``silt`` as printed, the cheaper ``-fast`` forms, and the
    other presets the command line's ``ebullition scenes`` lists, in that order. Open one with
    :meth:`Scene.preset`.
    """
    return _presets_list()


__all__ = [
    "Scene",
    "Simulation",
    "presets",
    "read_frame",
    "errors",
    "EbullitionError",
    "SceneError",
    "DivergedError",
    "CheckpointError",
    "SimulationError",
    "__version__",
]
