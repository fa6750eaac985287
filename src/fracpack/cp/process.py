"""The LAMMPS process of a CP run: its command, environment and life.

LAMMPS runs as a child process in a session of its own, killed whole when fracpack
leaves by an exception, Ctrl-C or SIGTERM, or when the workflow that started it ends, and
by a guard process (and the kernel's parent-death signal) when fracpack dies otherwise
(:mod:`fracpack.cp`, "Running LAMMPS").
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import shlex
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

from tqdm import tqdm

from ..errors import ConfigError, CPError, CPInterrupted
from .parse import read_thermo
from .render import INPUT_NAME, LOG_NAME, SCREEN_NAME, THERMO_NAME
from .restart import prune_restarts, record_checksums

PR_SET_PDEATHSIG = 1   # prctl option (linux/prctl.h)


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


#: the guard of a LAMMPS session: a process of its own (no signal of fracpack's group or
#: terminal reaches it) that reads the session id, then waits for the end of its standard
#: input: "done" from fracpack after it stopped LAMMPS itself, or end-of-file when fracpack
#: died, then the session is killed whole (a launcher that does not exec LAMMPS leaves it
#: a grandchild, which the kernel's parent-death signal does not reach)
GUARD = """
import os, signal, sys
for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
    signal.signal(s, signal.SIG_IGN)
line = sys.stdin.buffer.readline()
if line.strip().isdigit() and sys.stdin.buffer.read() != b"done":
    try:
        os.killpg(int(line), signal.SIGKILL)
    except OSError:
        pass
"""


def _start_guard() -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-c", GUARD], stdin=subprocess.PIPE, cwd="/",
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)


def _stat_fields(pid: int) -> list[str] | None:
    """The fields of /proc/PID/stat after the command name (state, ppid, pgrp, ...)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return None


def workflow_processes() -> list[tuple[int, str]]:
    """The processes that started this one within its process group, nearest first, as
    (pid, start time): a workflow and its job's shell (Snakemake runs each job's shell
    in its group). Empty for a command typed in an interactive shell (job control gives
    it a group of its own), one started with ``setsid`` or ``nohup`` (SIGHUP ignored: meant
    to outlive what started it), or without /proc."""
    if signal.getsignal(signal.SIGHUP) == signal.SIG_IGN:
        return []
    group = os.getpgid(0)
    found = []
    pid = os.getppid()
    while pid > 1:
        fields = _stat_fields(pid)
        if fields is None or int(fields[2]) != group:
            break
        found.append((pid, fields[19]))
        pid = int(fields[1])
    return found


def _ended(processes) -> int | None:
    """The first of ``processes`` (:func:`workflow_processes`) that has ended, or None."""
    for pid, started in processes:
        fields = _stat_fields(pid)
        if fields is None or fields[19] != started or fields[0] in "ZX":
            return pid
    return None


def _raise_interrupted(signum, frame):
    raise CPInterrupted(f"CP interrupted by {signal.Signals(signum).name}; LAMMPS stopped. "
                        "Run the same command again to resume from the newest restart file")


#: seconds between looks at the run directory (restart files to checksum, the workflow)
POLL = 0.25
#: seconds between progress updates from the thermo table
PROGRESS_EVERY = 2.0


def run_lammps(cmd, env, workdir: Path, max_steps: int, progress: bool,
                first_step: int = 0) -> float:
    """Run LAMMPS in ``workdir``, showing progress from the thermo table; return wall seconds.

    LAMMPS runs in a session of its own, killed whole when this function leaves by an
    exception (Ctrl-C and SIGTERM raise :class:`CPInterrupted`), when the workflow that
    started fracpack ends (:func:`workflow_processes`), and by a guard process when
    fracpack dies (SIGKILL, the OOM killer); the kernel also sends LAMMPS's own process
    SIGKILL then. So no LAMMPS outlives a killed ``fracpack pack cp``, also under a
    launcher that does not exec it. Restart files get their checksums while it runs.
    """
    logpath = workdir / LOG_NAME
    t0 = time.perf_counter()
    in_main = threading.current_thread() is threading.main_thread()
    handlers = ({s: signal.signal(s, _raise_interrupted) for s in (signal.SIGINT, signal.SIGTERM)}
                if in_main else {})
    workflow = workflow_processes()
    guard = _start_guard()
    try:
        with open(workdir / SCREEN_NAME, "w") as screen:
            proc = subprocess.Popen(cmd + ["-in", INPUT_NAME, "-log", LOG_NAME, "-screen", "none",
                                           "-nocite"], cwd=workdir, stdout=screen, env=env,
                                    stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                    start_new_session=True,
                                    preexec_fn=_die_with_parent(os.getpid()))
            guard.stdin.write(f"{proc.pid}\n".encode())
            guard.stdin.flush()
            bar = tqdm(total=max_steps, initial=first_step, disable=not progress, unit="step",
                       desc="CP (LAMMPS)")
            shown = time.perf_counter()
            try:
                while True:
                    try:
                        rc = proc.wait(timeout=POLL)
                        break
                    except subprocess.TimeoutExpired:
                        pass
                    prune_restarts(workdir)
                    record_checksums(workdir)
                    ended = _ended(workflow)
                    if ended is not None:
                        raise CPInterrupted(
                            f"CP stopped: process {ended}, of the workflow that started this "
                            "job, has ended; LAMMPS stopped. Run the workflow again to resume "
                            "from the newest restart file")
                    if progress and time.perf_counter() - shown > PROGRESS_EVERY:
                        shown = time.perf_counter()
                        _show(bar, workdir)
                record_checksums(workdir)
            finally:
                with contextlib.suppress(OSError):     # the session, launched children too
                    os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
                bar.close()
    finally:
        with contextlib.suppress(OSError):
            guard.stdin.write(b"done")
            guard.stdin.close()
        guard.wait()
        for s, old in handlers.items():
            signal.signal(s, old)
    wall = time.perf_counter() - t0
    if rc != 0:
        tail = _error_lines(logpath) or _error_lines(workdir / SCREEN_NAME)
        raise CPError(f"LAMMPS exited with status {rc}{_explain(tail, workdir)}; see its log "
                      f"{logpath}: {tail}")
    return wall


def _show(bar, workdir: Path) -> None:
    """Progress from the thermo table (a row being written, or a damaged one: skipped)."""
    try:
        rows = read_thermo(workdir / THERMO_NAME)
    except ValueError:
        return
    if len(rows):
        bar.n = int(rows[-1, 0])
        bar.set_postfix(phi=f"{rows[-1, 1]:.4f}", P=f"{rows[-1, 2]:.3g}")
        bar.refresh()


def _explain(errors: str, workdir: Path) -> str:
    """The known LAMMPS failures of this input, in words."""
    if "Non-numeric variable value" in errors:
        try:
            rows = read_thermo(workdir / THERMO_NAME)
        except ValueError:
            rows = []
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
