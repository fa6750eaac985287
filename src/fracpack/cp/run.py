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
from .checks import check_start, check_stop, read_final_state
from .parse import read_thermo
from .process import lammps_command, run_lammps
from .render import (DATA_NAME, DUMP_NAME, FINISHED_NAME, INPUT_NAME, LOG_NAME, THERMO_NAME,
                     data_text, render_input)
from .restart import (clear_run, fingerprint, finished_run, record_finished, resumable,
                      set_aside_restart, start_record, truncate_thermo)
from .workdir import claimed, set_aside, write_run_file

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


def run_cp(start: Packing, params, workdir, *, protocol: str = "cp", keep_state: bool = False,
           progress: bool = False) -> CPResult:
    """Compress a periodic start packing to the pressure ``params.pressure`` in LAMMPS.

    Parameters
    ----------
    start : Packing
        Periodic packing on the unit square (radii in box units).
    params : fracpack.settings.CPParams
    workdir : path
        Directory for the rendered input, data file, log, thermo table, restart files and
        dump: new, empty or one a CP run made, locked while the run holds it
        (:mod:`fracpack.cp.workdir`). A finished run leaves its final dump and thermo
        table there, checksummed: the same run again takes them without LAMMPS.
    protocol : {"cp", "dt+cp"}
        Label stored with the result (:data:`fracpack.packing.CP_PROTOCOLS`).
    keep_state : bool
        Keep the LAMMPS data file of the start (large) after a finished run.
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
    UnsafeOutput
        A work directory that is not fracpack's or is in use by another run (nothing run).
    CPError
        LAMMPS failed, did not meet the stop criterion within ``max_steps``, left a final
        state with NaN, missing disks or overlaps above their bound, or one whose pressure,
        kinetic energy or phi by fracpack's own account disagree with the stop
        (:func:`fracpack.cp.checks.check_stop`); the message names the log.
    """
    assert protocol in CP_PROTOCOLS, protocol
    check_start(start)
    rad0 = np.asarray(start.radii, dtype=np.float64)
    a = float(rad0.min())
    ratio = float(rad0.max() / a)
    cmd, env = lammps_command(params)
    fresh_input = render_input(params, ratio)
    data = data_text(np.mod(start.positions, 1.0) / a, rad0 / a, 1.0 / a)
    run_id = fingerprint(fresh_input, data)
    with claimed(workdir) as workdir:
        log.info("CP: N = %d, R/a = %.4g, phi %.4f -> p_a = %g in %s", len(rad0), ratio,
                 start.phi, params.pressure, workdir)
        logpath = workdir / LOG_NAME
        resumed_from = finished_run(workdir, run_id)
        if resumed_from is None:
            wall, resumed_from = _run(cmd, env, workdir, params, ratio, run_id, fresh_input,
                                      data, progress)
        else:
            log.info("CP: %s holds this run finished (its final state and thermo table, "
                     "checksummed); taken without running LAMMPS again", workdir)
            wall = 0.0
        try:
            thermo = read_thermo(workdir / THERMO_NAME)
        except ValueError as err:
            raise CPError(f"LAMMPS left a damaged thermo table: {err}; see its log "
                          f"{logpath}") from None
        if not (workdir / DUMP_NAME).exists() or not len(thermo):
            raise CPError(f"LAMMPS wrote no final state or thermo table; see its log {logpath}")
        packing = final_packing(workdir / DUMP_NAME, thermo, start, params, logpath,
                                protocol=protocol, resumed_from=resumed_from)
        # a finished run keeps its result, not its restart files: a rerun takes the result
        record_finished(workdir, run_id, resumed_from)
        if not keep_state:
            (workdir / DATA_NAME).unlink(missing_ok=True)
    return CPResult(packing=packing, thermo=thermo, workdir=workdir, wall_seconds=wall)


def final_packing(dump: Path, thermo: np.ndarray, start: Packing, params, logpath: Path, *,
                  protocol: str = "cp", resumed_from: int = 0) -> Packing:
    """The final state of a CP run as the packing to store, accepted only if it meets the stop.

    Parameters
    ----------
    dump : Path
        LAMMPS dump of the final state (id, radius, mass, x, y, vx, vy; LAMMPS units).
    thermo : ndarray, shape (T, 7)
        The run's thermo rows up to the dump's step, the last at that step.
    start : Packing
        The start packing the run began from (unit square).
    params : fracpack.settings.CPParams
        The run's parameters: the stop and the overlap bounds it is checked against, and
        the settings recorded in the packing's attributes.
    logpath : Path
        The run's log, named in the errors.
    protocol : {"cp", "dt+cp"}
    resumed_from : int
        Step the last invocation resumed from (0: it ran from the start).

    Returns
    -------
    Packing
        On the unit square, with the start's description, the run's final measurements and
        ``params.attrs()`` as attributes.

    Raises
    ------
    CPError
        The state fails :func:`fracpack.cp.checks.read_final_state` or
        :func:`fracpack.cp.checks.check_stop`.
    """
    rad0 = np.asarray(start.radii, dtype=np.float64)
    packing, checks = read_final_state(dump, rad0 / rad0.min(), params, logpath)
    last = thermo[-1]
    check_stop(last, checks, params, logpath)
    step = int(checks["step"])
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
    return packing


def _run(cmd, env, workdir: Path, params, ratio: float, run_id: str, fresh_input: str,
         data: str, progress: bool) -> tuple[float, int]:
    """Run LAMMPS to the stop: resumed from the newest intact restart file of this run if
    there is one, else from the start; (wall seconds, step resumed from or 0)."""
    restarts = resumable(workdir, run_id)
    thermo_path = workdir / THERMO_NAME
    if restarts:
        try:
            read_thermo(thermo_path)
        except ValueError as err:
            log.warning("CP: the thermo table is damaged (%s); set aside as %s, and the run "
                        "starts again from step 0", err, set_aside(thermo_path))
            restarts = []
    for step0, restart in restarts:
        log.info("CP: resuming from %s (step %d)", restart, step0)
        (workdir / FINISHED_NAME).unlink(missing_ok=True)
        truncate_thermo(thermo_path, step0)
        write_run_file(workdir / INPUT_NAME, render_input(params, ratio,
                                                      restart_file=restart.name))
        try:
            wall = run_lammps(cmd, env, workdir, params.max_steps, progress, first_step=step0)
        except CPInterrupted:
            raise
        except CPError as err:
            # the rest of the input ran before: a resume that fails before its first thermo
            # row failed on the restart file (LAMMPS may not say so: a garbled one can end
            # in std::bad_alloc)
            try:
                rows = read_thermo(thermo_path)
            except ValueError:
                raise err from None
            if len(rows) and rows[-1, 0] >= step0:
                raise
            log.warning("CP: LAMMPS could not read %s (%s); trying the previous one",
                        restart.name, err)
            set_aside_restart(restart)
            continue
        return wall, step0
    clear_run(workdir)
    write_run_file(workdir / DATA_NAME, data)
    write_run_file(workdir / INPUT_NAME, fresh_input)
    start_record(workdir, run_id)
    return run_lammps(cmd, env, workdir, params.max_steps, progress), 0
