"""The parameters of a CP run (:class:`CPParams`); units and choices: :mod:`fracpack.cp`."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from ..disks import _check_int, check_range
from ..errors import ConfigError
from ..settings import Settings

#: timestep bound in units of t_c: velocity-Verlet stability, omega**2 <= 12 kn/m_min
DT_FRACTION_MAX = 2.0 / (math.pi * math.sqrt(12.0))
STOP_ON = ("all", "contacts")
NEIGHBOR_STYLES = ("multi", "bin")


def _param(default, help_text):
    return dataclasses.field(default=default, metadata={"help": help_text})


@dataclass(frozen=True)
class CPParams(Settings):
    """Parameters of one CP run (units: see the module docstring).

    The attributes and their meaning are listed below (generated from the
    field help that the command line shows too).
    """

    section = "cp"

    pressure: float = _param(1e-4, "target pressure p_a (kn/a); docs/methods.md: 1e-4")
    dt_fraction: float = _param(
        1.0 / 25.0, f"timestep in units of t_c = pi sqrt(m_min/kn), in (0, {DT_FRACTION_MAX:.4f}]")
    pdamp: float = _param(5.0, "barostat damping time (LAMMPS time); only pdamp*modulus matters")
    modulus: float = _param(1.0, "barostat bulk modulus (kn/a); only pdamp*modulus matters")
    ke_threshold: float = _param(1e-9, "stop when the mean kinetic energy per disk is below "
                                       "this (kn a^2)")
    pressure_tol: float = _param(0.005, "stop when |P/p_a - 1| is below this")
    stop_on: str = _param("all", "disks whose kinetic energy the stop criterion averages: "
                                 "all | contacts (disks with a contact)")
    check_every: int = _param(1000, "steps between evaluations of the stop criterion and "
                                    "rows of the thermo table")
    max_steps: int = _param(10_000_000, "hard cap on the steps; reaching it is an error")
    neighbor: str = _param("multi", "LAMMPS neighbour-list style: multi | bin")
    skin: float = _param(0.5, "neighbour skin (a)")
    collection_ratio: float = _param(2.0, "multi: ratio of the upper diameter bounds of "
                                          "consecutive size collections")
    max_overlap: float = _param(0.05, "largest allowed overlap r_i + r_j - d_ij of the final "
                                      "state (a)")
    threads: int = _param(1, "OpenMP threads of LAMMPS (-sf omp); 1 runs the plain styles")
    ranks: int = _param(1, "MPI ranks of LAMMPS; more than one runs it on this node under the "
                           "mpiexec of the mpich package (or under `launcher`)")
    launcher: str = _param("", "command prefix for MPI runs, e.g. 'srun -n {ranks}' across "
                               "nodes ({ranks} is replaced); empty: mpiexec -launcher fork -n "
                               "{ranks} when ranks > 1")
    restart_every: int = _param(20_000, "steps between LAMMPS restart files (a multiple of "
                                         "check_every; 0: none); an interrupted run resumes "
                                         "from the newest complete one")

    def validated(self) -> "CPParams":
        """Return self after checking every field; raise :class:`ConfigError` naming the field."""
        check_range("cp.pressure", self.pressure, 0.0, 1e-2, high_open=False)
        check_range("cp.dt_fraction", self.dt_fraction, 0.0, DT_FRACTION_MAX, high_open=False)
        check_range("cp.pdamp", self.pdamp, 0.0, math.inf)
        check_range("cp.modulus", self.modulus, 0.0, math.inf)
        check_range("cp.ke_threshold", self.ke_threshold, 0.0, math.inf)
        check_range("cp.pressure_tol", self.pressure_tol, 0.0, 0.5)
        if self.stop_on not in STOP_ON:
            raise ConfigError(f"cp.stop_on = {self.stop_on!r} is not allowed; choose one of {STOP_ON}")
        if self.neighbor not in NEIGHBOR_STYLES:
            raise ConfigError(f"cp.neighbor = {self.neighbor!r} is not allowed; "
                              f"choose one of {NEIGHBOR_STYLES}")
        _check_int("cp.check_every", self.check_every, 1)
        _check_int("cp.max_steps", self.max_steps, 1)
        check_range("cp.skin", self.skin, 0.0, 10.0, high_open=False)
        check_range("cp.collection_ratio", self.collection_ratio, 1.0, math.inf)
        check_range("cp.max_overlap", self.max_overlap, 0.0, 1.0, high_open=False)
        _check_int("cp.threads", self.threads, 1)
        _check_int("cp.ranks", self.ranks, 1)
        if not isinstance(self.launcher, str):
            raise ConfigError(f"cp.launcher = {self.launcher!r} must be a string")
        _check_int("cp.restart_every", self.restart_every, 0)
        if self.restart_every % self.check_every:
            raise ConfigError(f"cp.restart_every = {self.restart_every} must be 0 or a multiple "
                              f"of cp.check_every = {self.check_every}")
        return self

    def attrs(self) -> dict:
        """The parameters as packing attributes (``cp_`` prefix), without the execution settings
        (threads, ranks, launcher, restart_every)."""
        skip = {"threads", "ranks", "launcher", "restart_every"}
        return {f"cp_{k}": v for k, v in dataclasses.asdict(self).items() if k not in skip}


CPParams.__doc__ += "\n    Attributes\n    ----------\n" + "".join(
    f"    {f.name} : {f.type}\n        {f.metadata['help']}; default {f.default!r}.\n"
    for f in dataclasses.fields(CPParams))
