"""One CP run in LAMMPS, start packing to final packing: :func:`run_cp`.

The physics, units and choices: :mod:`fracpack.cp` (docs/methods.md section 3). The
file stage around it (reading the start, writing the packing, the run directory beside
the output) is :func:`fracpack.stages.pack_cp`.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import CPError, CPInterrupted
from ..packing import CP_PROTOCOLS, Packing
from .checks import check_start, read_final_state
from .parse import read_thermo
from .process import lammps_command, run_lammps
from .render import DATA_NAME, DUMP_NAME, INPUT_NAME, LOG_NAME, THERMO_NAME, data_text, render_input
from .restart import (FINGERPRINT_NAME, clear_run, fingerprint, forget, resumable,
                      truncate_thermo)

#: the package's logger (its messages read "fracpack.cp" as they did before the split)
log = logging.getLogger("fracpack.cp")


@dataclass
class CPResult:
    """A finished CP run.

    Attributes
    ----------
    packing : Packing
        Final state on the unit square with the attributes to be stored.
    thermo : ndarray, shape (T, 7)
        Rows of (step, phi, P, KE, KE_contact, n_contact, L), LAMMPS units.
    workdir : Path
        Directory holding the rendered input, the log and the thermo table.
    wall_seconds : float
        Wall time of the LAMMPS run of this call (since the resume, if it resumed); logged,
        not stored in the packing, so that the same start and settings give the same bytes.
    """

    packing: Packing
    thermo: np.ndarray
    workdir: Path
    wall_seconds: float


def run_cp(start: Packing, params, workdir, *, protocol: str = "cp",
           progress: bool = False) -> CPResult:
    """Compress a periodic start packing to the pressure ``params.pressure`` in LAMMPS.

    Parameters
    ----------
    start : Packing
        Periodic packing on the unit square (radii in box units).
    params : fracpack.settings.CPParams
    workdir : path
        Directory for the rendered input, data file, log, thermo table and dump.
    protocol : {"cp", "dt+cp"}
        Label stored with the result (:data:`fracpack.packing.CP_PROTOCOLS`).
    progress : bool
        Show a tqdm bar fed from the thermo table.

    Returns
    -------
    CPResult

    Raises
    ------
    ConfigError
        A start packing CP cannot use, or a LAMMPS command that cannot run (nothing is
        run). The parameters were checked when the CPParams were built.
    CPError
        LAMMPS failed, did not meet the stop criterion within ``max_steps``,
        or left a final state with NaN, missing disks or overlaps above
        ``params.max_overlap``; the message names the log.
    """
    assert protocol in CP_PROTOCOLS, protocol
    check_start(start)
    rad0 = np.asarray(start.radii, dtype=np.float64)
    a = float(rad0.min())
    ratio = float(rad0.max() / a)
    cmd, env = lammps_command(params)
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    fresh_input = render_input(params, ratio)
    data = data_text(np.mod(start.positions, 1.0) / a, rad0 / a, 1.0 / a)
    run_id = fingerprint(fresh_input, data)
    log.info("CP: N = %d, R/a = %.4g, phi %.4f -> p_a = %g in %s", len(rad0), ratio,
             start.phi, params.pressure, workdir)
    logpath = workdir / LOG_NAME
    wall, resumed_from = None, 0
    for step0, restart in resumable(workdir, run_id):
        log.info("CP: resuming from %s (step %d)", restart, step0)
        truncate_thermo(workdir / THERMO_NAME, step0)
        (workdir / INPUT_NAME).write_text(render_input(params, ratio, restart_file=restart.name))
        try:
            wall = run_lammps(cmd, env, workdir, params.max_steps, progress, first_step=step0)
        except CPInterrupted:
            raise
        except CPError as err:
            # the rest of the input ran before: a resume that fails before its first thermo
            # row failed on the restart file (LAMMPS may not say so: a garbled one can end
            # in std::bad_alloc)
            rows = read_thermo(workdir / THERMO_NAME)
            if len(rows) and rows[-1, 0] >= step0:
                raise
            log.warning("CP: LAMMPS could not read %s (%s); trying the previous one",
                        restart.name, err)
            restart.rename(restart.with_name(restart.name + ".unreadable"))
            continue
        resumed_from = step0
        break
    if wall is None:
        clear_run(workdir)
        (workdir / DATA_NAME).write_text(data)
        (workdir / INPUT_NAME).write_text(fresh_input)
        (workdir / FINGERPRINT_NAME).write_text(run_id + "\n")
        wall = run_lammps(cmd, env, workdir, params.max_steps, progress)
    thermo = read_thermo(workdir / THERMO_NAME)
    if not (workdir / DUMP_NAME).exists() or not len(thermo):
        raise CPError(f"LAMMPS wrote no final state or thermo table; see its log {logpath}")
    packing, checks = read_final_state(workdir / DUMP_NAME, rad0 / a, params, logpath)
    step = int(checks["step"])
    last = thermo[-1]
    ke_stop = last[3] if params.stop_on == "all" else last[4]
    converged = (int(last[0]) == step and ke_stop < params.ke_threshold
                 and abs(last[2] / params.pressure - 1.0) < params.pressure_tol)
    if not converged:
        raise CPError(
            f"CP did not meet the stop criterion within max_steps = {params.max_steps} "
            f"(step {step}: P/p_a = {last[2] / params.pressure:.4g}, KE per disk "
            f"{ke_stop:.3g}, threshold {params.ke_threshold:g}); see its log {logpath}")
    # drift of phi over the last tenth of the run (a jammed state has stopped compressing)
    earlier = thermo[thermo[:, 0] <= 0.9 * step]
    phi_ref = earlier[-1, 1] if len(earlier) else thermo[0, 1]
    attrs = {k: start.attrs[k] for k in ("D", "ratio", "m", "seed", "trial", "N0")
             if k in start.attrs}
    attrs.update({
        "protocol": protocol, "bc": "periodic",
        "start_protocol": start.attrs.get("protocol", "unknown"),
        "phi_start": start.phi,
        "cp_steps": step, "cp_resumed_from_step": resumed_from,
        "cp_P_lammps": float(last[2]), "cp_ke_per_disk": float(last[3]),
        "cp_ke_contact": float(last[4]),
        "cp_rattler_fraction": 1.0 - float(last[5]) / len(rad0),
        "cp_phi_drift_last_tenth": float(last[1] - phi_ref),
        **checks["attrs"], **params.attrs(),
    })
    packing.attrs = attrs
    forget(workdir)     # a finished run has nothing to resume
    return CPResult(packing=packing, thermo=thermo, workdir=workdir, wall_seconds=wall)
