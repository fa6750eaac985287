"""One CP run in LAMMPS: :func:`run_cp` (docs/methods.md section 3; units: :mod:`fracpack.cp`)."""

from __future__ import annotations

import ctypes
import hashlib
import logging
import math
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ..disks import ConfigError
from ..geometry import contact_pairs
from ..io import Packing, gsd_beside, read_packing, write_packing

log = logging.getLogger(__name__)

#: the contact model of docs/methods.md section 3, fixed: kn, gamma_n
KN = 1.0
GAMMA_N = 0.5
PR_SET_PDEATHSIG = 1   # prctl option (linux/prctl.h)
PROTOCOLS = ("cp", "dt+cp")

INPUT_NAME = "in.lammps"
DATA_NAME = "start.data"
LOG_NAME = "log.lammps"
THERMO_NAME = "thermo.txt"
DUMP_NAME = "final.dump"
#: restart files are RESTART_PREFIX + step; FINGERPRINT_NAME says which run they belong to
RESTART_PREFIX = "restart."
FINGERPRINT_NAME = "run.sha256"
#: LAMMPS writes this string at the start and the end of every complete restart file
RESTART_MAGIC = b"LammpS RestartT"


class CPError(RuntimeError):
    """A LAMMPS run that failed or whose final state is unusable; the message names its log."""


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


def collision_time(m_min: float = math.pi, kn: float = KN) -> float:
    """t_c = pi sqrt(m_min/kn); in LAMMPS units the smallest disk has m_min = pi."""
    return math.pi * math.sqrt(m_min / kn)


def collection_bounds(ratio: float, factor: float) -> list[float]:
    """Upper diameter bounds (a) of the ``multi`` size collections.

    Geometric steps of ``factor`` from 2a; the last bound lies just above the
    largest diameter 2R so every disk falls in a collection.
    """
    bounds = []
    d = 2.0 * factor
    while d < 2.0 * ratio:
        bounds.append(d)
        d *= factor
    bounds.append(2.0 * ratio * (1.0 + 1e-6))
    return bounds


def _fmt(x: float) -> str:
    return f"{float(x):.10g}"


def _read_state(restart_file: str | None) -> str:
    if restart_file is None:
        return (f"read_data       {DATA_NAME}\n"
                "# read_data gives sphere masses (4/3 pi r^3 rho) even in 2-d: set disk masses "
                "pi r^2\nset             type 1 density/disc 1.0")
    return ("# resumed: positions, velocities, masses, box and step from the restart file\n"
            f"read_restart    {restart_file}")


def _template() -> str:
    return resources.files("fracpack").joinpath("templates/cp.lammps.in").read_text()


def render_input(params, ratio: float, *, restart_file: str | None = None) -> str:
    """The LAMMPS input of one run: the template with ``params`` filled in.

    Parameters
    ----------
    params : fracpack.settings.CPParams
    ratio : float
        R/a of the disk set (sets the ``multi`` collections).
    restart_file : str, optional
        Resume from this restart file of the run directory (positions, velocities, box and
        step) and append to the thermo table; default: start from the data file.

    Returns
    -------
    str
        Deterministic text; file names in it are relative to the run directory.
    """
    if params.neighbor == "multi":
        bounds = collection_bounds(ratio, params.collection_ratio)
        collections = f" collection/interval {len(bounds)} " + " ".join(_fmt(b) for b in bounds)
    else:
        collections = ""
    values = {
        "summary": " ".join(f"{k}={v}" for k, v in sorted(params.attrs().items())),
        "read_state": _read_state(restart_file),
        "thermo_mode": "file" if restart_file is None else "append",
        "restart": (f"restart         {params.restart_every} {RESTART_PREFIX}*"
                    if params.restart_every else "# no restart files (cp.restart_every = 0)"),
        "thermo_file": THERMO_NAME,
        "dump_file": DUMP_NAME,
        "skin": _fmt(params.skin),
        "neighbor": params.neighbor,
        "collections": collections,
        "comm_mode": "multi" if params.neighbor == "multi" else "single",
        "timestep": _fmt(params.dt_fraction * collision_time()),
        "pressure": _fmt(params.pressure),
        "pdamp": _fmt(params.pdamp),
        "modulus": _fmt(params.modulus),
        "stop_ke": "ke_all" if params.stop_on == "all" else "ke_contact",
        "ke_threshold": _fmt(params.ke_threshold),
        "pressure_tol": _fmt(params.pressure_tol),
        "thermo_every": str(int(params.check_every)),
        "max_steps": str(int(params.max_steps)),
    }
    text = _template()
    missing = sorted(set(re.findall(r"@(\w+)@", text)) - set(values))
    if missing:
        raise KeyError(f"template placeholders without a value: {missing}")
    return re.sub(r"@(\w+)@", lambda m: values[m.group(1)], text)


def check_start(start: Packing) -> None:
    """Refuse a start packing the CP run cannot use (before LAMMPS starts)."""
    if start.attrs.get("bc") != "periodic":
        raise ConfigError(f"the CP start packing must have bc = 'periodic', got "
                          f"{start.attrs.get('bc')!r}")
    pos = np.asarray(start.positions)
    rad = np.asarray(start.radii)
    if pos.shape != (len(rad), 2) or len(rad) < 2:
        raise ConfigError(f"start packing: positions {pos.shape} and radii {rad.shape} "
                          "must be (N, 2) and (N,), N >= 2")
    if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(rad)) and np.all(rad > 0)):
        raise ConfigError("start packing: positions and radii must be finite, radii > 0")
    # minimum-image checks need R < box/4 until the end: at phi -> 1 the box edge is
    # sqrt(phi_start) times the start edge
    r_end = rad.max() / math.sqrt(start.phi)
    if r_end >= 0.25:
        raise ConfigError(f"start packing: largest radius {rad.max():.4g} would reach "
                          f"{r_end:.4g} >= 0.25 of the box when compressed to phi = 1; "
                          "use more disks for this size ratio")


def data_text(positions: np.ndarray, radii: np.ndarray, box: float) -> str:
    """A LAMMPS data file (atom_style sphere) of disks in [0, box)^2, LAMMPS units.

    The z extent is +-2R: LAMMPS needs a finite thickness for its bins even in 2-d.
    """
    n = len(radii)
    zext = 2.0 * float(radii.max())
    lines = [
        "fracpack CP start (lj units, a = 1)", "",
        f"{n} atoms", "1 atom types", "",
        f"0 {box:.17g} xlo xhi", f"0 {box:.17g} ylo yhi", f"{-zext:.17g} {zext:.17g} zlo zhi", "",
        "Atoms # sphere", "",
    ]
    body = "\n".join(f"{i + 1} 1 {2.0 * r:.17g} 1 {x:.17g} {y:.17g} 0"
                     for i, (r, x, y) in enumerate(zip(radii, positions[:, 0], positions[:, 1])))
    return "\n".join(lines) + "\n" + body + "\n"


def lammps_command(params) -> tuple[list[str], dict]:
    """argv and environment of the LAMMPS run.

    The executable is ``$FRACPACK_LMP`` if set, else the console of the PyPI ``lammps``
    package, started directly (not through its Python wrapper) so that it is a child of
    fracpack and dies with it; the environment gets what that wrapper would add: the mpich
    package's ``libmpi`` on ``LD_LIBRARY_PATH`` and the LAMMPS plugin path. More than one
    rank runs it under ``params.launcher`` (``{ranks}`` replaced), by default the ``mpiexec``
    beside the Python interpreter (the mpich package's).
    """
    env = dict(os.environ)
    exe = os.environ.get("FRACPACK_LMP")
    if exe:
        cmd = _split_command("FRACPACK_LMP", exe)
    else:
        cmd = [str(_console_path())]
        env.update(_console_environment())
    if params.threads > 1:
        cmd += ["-sf", "omp", "-pk", "omp", str(int(params.threads))]
    launcher = params.launcher
    if not launcher and params.ranks > 1:
        mpiexec = Path(sys.executable).with_name("mpiexec")
        # fork: the ranks run on this node, also inside a Slurm job (hydra would otherwise
        # start them through srun as a job step the allocation may not allow)
        launcher = (f"{shlex.quote(str(mpiexec)) if mpiexec.exists() else 'mpiexec'} "
                    "-launcher fork -n {ranks}")
    prefix = _split_command("cp.launcher", launcher.replace("{ranks}", str(int(params.ranks))))
    return prefix + cmd, env


def _split_command(name: str, text: str) -> list[str]:
    """Split a command prefix and check that its program exists and is executable."""
    try:
        argv = shlex.split(text)
    except ValueError as err:
        raise ConfigError(f"{name} = {text!r} cannot be split into words: {err}") from None
    if argv and shutil.which(argv[0]) is None:
        raise ConfigError(f"{name} = {text!r}: {argv[0]!r} is not an executable program "
                          "(not found, or not executable)")
    return argv


def _is_thermo_row(line: str) -> bool:
    """A data row of the thermo table (not blank, not its title or a header)."""
    return bool(line.strip()) and not line.startswith("#") and not line.startswith("step")


def read_thermo(path) -> np.ndarray:
    """The thermo table as an array of shape (T, 7); empty (0, 7) if no row was written.

    A last line without its newline is one a killed run was writing: it is left out.
    """
    rows = []
    path = Path(path)
    if path.exists():
        text = path.read_text()
        lines = text.splitlines()
        if lines and not text.endswith("\n"):
            lines.pop()
        for line in lines:
            if _is_thermo_row(line):
                rows.append([float(v) for v in line.split()])
    return np.array(rows, dtype=np.float64).reshape(-1, 7)


def read_dump(path):
    """Parse the final ``write_dump`` (columns id radius mass x y vx vy), sorted by id.

    Returns
    -------
    step : int
    box : ndarray, shape (3, 2)
        lo, hi per dimension.
    cols : dict of ndarray
    """
    text = Path(path).read_text().splitlines()
    step = int(text[text.index("ITEM: TIMESTEP") + 1])
    n = int(text[text.index("ITEM: NUMBER OF ATOMS") + 1])
    ib = next(i for i, s in enumerate(text) if s.startswith("ITEM: BOX BOUNDS"))
    box = np.array([[float(v) for v in text[ib + 1 + k].split()[:2]] for k in range(3)])
    ia = next(i for i, s in enumerate(text) if s.startswith("ITEM: ATOMS"))
    names = text[ia].split()[2:]
    data = np.array([line.split() for line in text[ia + 1: ia + 1 + n]], dtype=np.float64)
    data = data.reshape(-1, len(names))
    if len(data) != n:
        raise ValueError(f"{len(data)} atom rows where the header says {n}")
    data = data[np.argsort(data[:, names.index("id")], kind="stable")]
    return step, box, {k: data[:, j] for j, k in enumerate(names)}


def granular_pressure(positions, radii, box: float, velocities=None, masses=None) -> float:
    """Pressure of frictionless damped Hookean disks in a periodic square, LAMMPS units.

    P = (2 KE + sum_pairs d_ij F_ij) / (2 A), with F_ij = kn delta - Meff gn v_n
    clipped at zero (``limit_damping``): the 2-d virial pressure LAMMPS reports.

    Parameters
    ----------
    positions : ndarray, shape (N, 2)
        Centres in [0, box)^2.
    radii : ndarray, shape (N,)
    box : float
        Edge of the square.
    velocities : ndarray, shape (N, 2), optional
        Zero if not given.
    masses : ndarray, shape (N,), optional
        Default pi r^2.

    Returns
    -------
    float
        Pressure in kn/a.
    """
    positions = np.asarray(positions, dtype=np.float64)
    radii = np.asarray(radii, dtype=np.float64)
    masses = np.pi * radii**2 if masses is None else np.asarray(masses, dtype=np.float64)
    vel = np.zeros_like(positions) if velocities is None else np.asarray(velocities, np.float64)
    i, j, gap = contact_pairs(positions / box, radii / box, "periodic")
    over = gap < 0
    i, j, gap = i[over], j[over], gap[over] * box
    delta = positions[i] - positions[j]
    delta -= box * np.round(delta / box)
    dist = np.hypot(delta[:, 0], delta[:, 1])
    vn = np.einsum("ij,ij->i", vel[i] - vel[j], delta) / dist
    meff = masses[i] * masses[j] / (masses[i] + masses[j])
    force = np.maximum(KN * (-gap) - meff * GAMMA_N * vn, 0.0)
    kinetic = 0.5 * np.sum(masses * np.sum(vel**2, axis=1))
    return float((2.0 * kinetic + np.sum(dist * force)) / (2.0 * box * box))


def _console_path() -> Path:
    from importlib.util import find_spec

    spec = find_spec("lammps")
    if spec is None or spec.origin is None:
        raise ConfigError("LAMMPS is not installed: pip install 'fracpack[cp]' (PyPI lammps "
                          "and mpich), or set FRACPACK_LMP to a LAMMPS executable")
    return Path(spec.origin).with_name("lmp")


def _console_environment() -> dict:
    """LD_LIBRARY_PATH and LAMMPS_PLUGIN_PATH as ``lammps.executable`` sets them."""
    from importlib import metadata

    env = {}
    try:
        libmpi = next(p for p in metadata.files("mpich") if "libmpi.so" in str(p))
        mpi_dir = str(libmpi.locate().parent)
        old = os.environ.get("LD_LIBRARY_PATH", "")
        env["LD_LIBRARY_PATH"] = f"{old}:{mpi_dir}" if old else mpi_dir
    except (metadata.PackageNotFoundError, StopIteration, TypeError):
        pass    # a LAMMPS build without the mpich package runs serially
    plugins = [ep.load()() for ep in metadata.entry_points(group="lammps.plugins")]
    if plugins:
        old = os.environ.get("LAMMPS_PLUGIN_PATH", "")
        env["LAMMPS_PLUGIN_PATH"] = ":".join(plugins + ([old] if old else []))
    return env


def _die_with_parent(parent: int):
    """preexec_fn of the LAMMPS process: SIGKILL when fracpack dies, however it dies."""
    def setup():
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        if os.getppid() != parent:     # fracpack died before prctl took effect
            os._exit(1)
    return setup


class CPInterrupted(CPError):
    """SIGTERM (Slurm's scancel or time limit, a job cancel) while LAMMPS ran."""


def _raise_interrupted(signum, frame):
    raise CPInterrupted(f"CP interrupted by signal {signum}; LAMMPS stopped. Run the same "
                        "command again to resume from the newest restart file")


def _step_named(workdir) -> list[tuple[int, Path]]:
    """Every file ``restart.<step>`` of a run directory, complete or not, as (step, path)."""
    found = []
    for path in Path(workdir).glob(RESTART_PREFIX + "*"):
        step = path.name[len(RESTART_PREFIX):]
        if step.isdigit():
            found.append((int(step), path))
    return found


def restart_files(workdir) -> list[tuple[int, Path]]:
    """The complete restart files of a run directory, newest first, as (step, path).

    A restart file is complete when it ends with LAMMPS's magic string (it writes it last);
    one cut short by a kill is left out.
    """
    return sorted(((step, path) for step, path in _step_named(workdir)
                   if _is_complete_restart(path)), reverse=True)


def _is_complete_restart(path: Path) -> bool:
    try:
        size = path.stat().st_size
        with open(path, "rb") as f:
            head = f.read(len(RESTART_MAGIC))
            f.seek(max(0, size - len(RESTART_MAGIC) - 1))
            tail = f.read()
    except OSError:
        return False
    return head == RESTART_MAGIC and RESTART_MAGIC in tail


def _prune_restarts(workdir: Path, keep: int = 2) -> None:
    """Delete all but the ``keep`` newest complete restart files, and incomplete ones older
    than the newest complete one (a newer incomplete one may be being written)."""
    complete = restart_files(workdir)
    kept = {path for _, path in complete[:keep]}
    complete_paths = {path for _, path in complete}
    newest = complete[0][0] if complete else -1
    for step, path in _step_named(workdir):
        if path not in kept and (step < newest or path in complete_paths):
            path.unlink(missing_ok=True)


def _run_lammps(cmd, env, workdir: Path, max_steps: int, progress: bool,
                first_step: int = 0) -> float:
    """Run LAMMPS in ``workdir``, showing progress from the thermo table; return wall seconds.

    LAMMPS runs in a session of its own, killed whole when this function leaves by an
    exception (Ctrl-C, SIGTERM) and sent SIGKILL by the kernel if fracpack dies (SIGKILL,
    the OOM killer), so no LAMMPS outlives a killed ``fracpack pack cp``.
    """
    logpath = workdir / LOG_NAME
    t0 = time.perf_counter()
    in_main = threading.current_thread() is threading.main_thread()
    old_handler = signal.signal(signal.SIGTERM, _raise_interrupted) if in_main else None
    try:
        with open(workdir / "screen.txt", "w") as screen:
            proc = subprocess.Popen(cmd + ["-in", INPUT_NAME, "-log", LOG_NAME, "-screen", "none",
                                           "-nocite"], cwd=workdir, stdout=screen, env=env,
                                    stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                    start_new_session=True,
                                    preexec_fn=_die_with_parent(os.getpid()))
            bar = tqdm(total=max_steps, initial=first_step, disable=not progress, unit="step",
                       desc="CP (LAMMPS)")
            try:
                while True:
                    try:
                        rc = proc.wait(timeout=2.0)
                        break
                    except subprocess.TimeoutExpired:
                        _prune_restarts(workdir)
                        rows = read_thermo(workdir / THERMO_NAME)
                        if len(rows):
                            bar.n = int(rows[-1, 0])
                            bar.set_postfix(phi=f"{rows[-1, 1]:.4f}", P=f"{rows[-1, 2]:.3g}")
                            bar.refresh()
            finally:
                if proc.poll() is None:
                    os.killpg(proc.pid, signal.SIGKILL)
                    proc.wait()
                bar.close()
    finally:
        if in_main:
            signal.signal(signal.SIGTERM, old_handler)
    wall = time.perf_counter() - t0
    if rc != 0:
        tail = _error_lines(logpath) or _error_lines(workdir / "screen.txt")
        raise CPError(f"LAMMPS exited with status {rc}{_explain(tail, workdir)}; see its log "
                      f"{logpath}: {tail}")
    return wall


def _explain(errors: str, workdir: Path) -> str:
    """The known LAMMPS failures of this input, in words."""
    if "Non-numeric variable value" in errors:
        rows = read_thermo(workdir / THERMO_NAME)
        last = f" after step {int(rows[-1, 0])}" if len(rows) else ""
        return (f": the barostat diverged{last} (box or pressure no longer a number); raise "
                "cp.pdamp * cp.modulus (a slower compression) or lower cp.dt_fraction")
    if "Lost atoms" in errors:
        return (": disks were lost (moved too far in one step); lower cp.dt_fraction or raise "
                "cp.pdamp * cp.modulus")
    return ""


def _error_lines(path: Path) -> str:
    if not path.exists():
        return ""
    lines = [s for s in path.read_text(errors="replace").splitlines() if "ERROR" in s]
    return " | ".join(lines[-3:])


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
        Label stored with the result.
    progress : bool
        Show a tqdm bar fed from the thermo table.

    Returns
    -------
    CPResult

    Raises
    ------
    ConfigError
        Invalid parameters or start packing (nothing is run).
    CPError
        LAMMPS failed, did not meet the stop criterion within ``max_steps``,
        or left a final state with NaN, missing disks or overlaps above
        ``params.max_overlap``; the message names the log.
    """
    if protocol not in PROTOCOLS:
        raise ConfigError(f"protocol = {protocol!r} is not allowed; choose one of {PROTOCOLS}")
    check_start(start)
    rad0 = np.asarray(start.radii, dtype=np.float64)
    a = float(rad0.min())
    ratio = float(rad0.max() / a)
    cmd, env = lammps_command(params)
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    fresh_input = render_input(params, ratio)
    data = data_text(np.mod(start.positions, 1.0) / a, rad0 / a, 1.0 / a)
    fingerprint = hashlib.sha256((fresh_input + data).encode()).hexdigest()
    log.info("CP: N = %d, R/a = %.4g, phi %.4f -> p_a = %g in %s", len(rad0), ratio,
             start.phi, params.pressure, workdir)
    logpath = workdir / LOG_NAME
    wall, resumed_from = None, 0
    for step0, restart in _resumable(workdir, fingerprint):
        log.info("CP: resuming from %s (step %d)", restart, step0)
        _truncate_thermo(workdir / THERMO_NAME, step0)
        (workdir / INPUT_NAME).write_text(render_input(params, ratio, restart_file=restart.name))
        try:
            wall = _run_lammps(cmd, env, workdir, params.max_steps, progress, first_step=step0)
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
        _clear_run(workdir)
        (workdir / DATA_NAME).write_text(data)
        (workdir / INPUT_NAME).write_text(fresh_input)
        (workdir / FINGERPRINT_NAME).write_text(fingerprint + "\n")
        wall = _run_lammps(cmd, env, workdir, params.max_steps, progress)
    thermo = read_thermo(workdir / THERMO_NAME)
    if not (workdir / DUMP_NAME).exists() or not len(thermo):
        raise CPError(f"LAMMPS wrote no final state or thermo table; see its log {logpath}")
    packing, checks = _read_back(workdir / DUMP_NAME, rad0 / a, params, logpath)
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
    # a finished run has nothing to resume
    for _, path in restart_files(workdir):
        path.unlink()
    (workdir / FINGERPRINT_NAME).unlink(missing_ok=True)
    return CPResult(packing=packing, thermo=thermo, workdir=workdir, wall_seconds=wall)


def _resumable(workdir: Path, fingerprint: str) -> list[tuple[int, Path]]:
    """Complete restart files of an earlier run of the same input and start, newest first."""
    try:
        same = (workdir / FINGERPRINT_NAME).read_text().strip() == fingerprint
    except OSError:
        same = False
    return restart_files(workdir) if same else []


def _clear_run(workdir: Path) -> None:
    """Remove what an earlier run left in ``workdir`` (its thermo table, dump, log, restarts)."""
    for name in (THERMO_NAME, DUMP_NAME, LOG_NAME, FINGERPRINT_NAME):
        (workdir / name).unlink(missing_ok=True)
    for path in workdir.glob(RESTART_PREFIX + "*"):
        path.unlink()


def _truncate_thermo(path: Path, step: int) -> None:
    """Drop the thermo rows from ``step`` on: the resumed run writes the row of its first step
    again, and the rows after it came from the interrupted run."""
    if not path.exists():
        return
    keep = [line for line in path.read_text().splitlines()
            if not _is_thermo_row(line) or float(line.split()[0]) < step]
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text("".join(line + "\n" for line in keep))
    tmp.replace(path)


def _read_back(dump: Path, rad_a: np.ndarray, params, logpath: Path):
    """Read the final dump, check it, rescale to the unit square."""
    try:
        step, box, cols = read_dump(dump)
    except (ValueError, IndexError, KeyError, StopIteration) as err:
        raise CPError(f"the final dump {dump} is incomplete or not a LAMMPS dump of this run "
                      f"({type(err).__name__}: {err}); see its log {logpath}") from None
    n = len(rad_a)
    ids = cols["id"]
    if not np.array_equal(ids, np.arange(1, n + 1)):
        unique = np.unique(ids)
        inside = unique[(unique >= 1) & (unique <= n)]
        raise CPError(f"final state has {len(ids)} disk rows for {n} disks: "
                      f"{n - len(inside)} ids missing (lost atoms), "
                      f"{len(ids) - len(unique)} repeated, {len(unique) - len(inside)} "
                      f"outside 1..{n}; see its log {logpath}")
    arrays = np.stack([cols[k] for k in ("radius", "mass", "x", "y", "vx", "vy")])
    if not np.all(np.isfinite(arrays)) or not np.all(np.isfinite(box)):
        raise CPError(f"final state contains NaN or inf; see its log {logpath}")
    if not np.allclose(cols["radius"], rad_a, rtol=1e-12, atol=0.0):
        raise CPError(f"radii read back differ from the start radii; see its log {logpath}")
    lx, ly = box[0, 1] - box[0, 0], box[1, 1] - box[1, 0]
    if abs(lx / ly - 1.0) > 1e-9:
        raise CPError(f"final box is not square ({lx} x {ly}); see its log {logpath}")
    pos = np.stack([np.mod(cols["x"] - box[0, 0], lx), np.mod(cols["y"] - box[1, 0], lx)], 1)
    vel = np.stack([cols["vx"], cols["vy"]], axis=1)
    p_final = granular_pressure(pos, rad_a, lx, vel, cols["mass"])
    unit_pos = np.mod(pos / lx, 1.0)
    unit_rad = rad_a / lx
    _, _, gap = contact_pairs(unit_pos, unit_rad, "periodic")
    overlap = float(max(0.0, -gap.min()) * lx) if len(gap) else 0.0
    if overlap > params.max_overlap:
        raise CPError(f"final state has an overlap of {overlap:.4g} a, above the bound "
                      f"cp.max_overlap = {params.max_overlap} a; see its log {logpath}")
    mass_dev = float(np.max(np.abs(cols["mass"] / (np.pi * rad_a**2) - 1.0)))
    if mass_dev > 1e-9:
        raise CPError(f"masses read back are not pi r^2 (relative deviation {mass_dev:.3g}); "
                      f"see its log {logpath}")
    checks = {"step": step, "attrs": {
        "cp_P_final": p_final, "cp_max_overlap_a": overlap, "cp_box_a": float(lx),
        "cp_mass_rel_dev": mass_dev}}
    return Packing(positions=unit_pos, radii=unit_rad, attrs={}), checks


def workdir_for(out) -> Path:
    """The directory kept beside ``out``: ``<out without suffix>.lammps/``."""
    out = Path(out)
    return out.with_name(out.stem + ".lammps")


def pack_file(start_path, out, params, *, protocol: str = "cp", workdir=None,
              gsd=True, progress: bool = False, keep_state: bool = False) -> CPResult:
    """Run CP from a start packing file and store the result (HDF5 + GSD).

    Parameters
    ----------
    start_path : path
        packing.h5 of a periodic start packing (e.g. ``fracpack pack dt``).
    out : path
        Output packing.h5.
    params : fracpack.settings.CPParams
    protocol : {"cp", "dt+cp"}
    workdir : path, optional
        Default :func:`workdir_for` (out).
    gsd : True, path or None
        GSD copy: True beside ``out`` (suffix ``.gsd``), a path, or None for none.
    keep_state : bool
        Keep the LAMMPS data file and final dump (large) after a successful run.
    """
    if protocol not in PROTOCOLS:
        raise ConfigError(f"protocol = {protocol!r} is not allowed; choose one of {PROTOCOLS}")
    start_path = Path(start_path)
    if not start_path.is_file():
        raise ConfigError(f"start packing {start_path} does not exist")
    start = read_packing(start_path)
    workdir = workdir_for(out) if workdir is None else Path(workdir)
    result = run_cp(start, params, workdir, protocol=protocol, progress=progress)
    result.packing.attrs["start_file"] = str(start_path)
    if gsd is True:
        gsd = gsd_beside(out)
    write_packing(out, result.packing, gsd=gsd or None)
    if not keep_state:
        for name in (DATA_NAME, DUMP_NAME):
            (workdir / name).unlink(missing_ok=True)
    return result
