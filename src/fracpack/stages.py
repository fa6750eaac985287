"""The workflow's stages: one function per stage, from input files to output files.

Each stage takes paths and one settings object (:mod:`fracpack.settings`), checks its
inputs before any expensive work, calls the science modules (arrays in, arrays out)
and writes its outputs atomically through :mod:`fracpack.io`. The ``fracpack`` command
line parses options into settings and calls these; the Snakemake rules call the command
line. Every stage logs what it wrote.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from .disks import check_bc
from .errors import ConfigError
from .io import layouts
from .io.atomic import check_outputs, check_workdir
from .io.gsd import gsd_beside
from .packing import CP_PROTOCOLS, Packing
from .settings import (DiskSettings, DTSettings, ErosionSettings, FitSettings, GapSettings,
                       PoreSettings, StructureSettings, TrimSettings)

log = logging.getLogger("fracpack")


def gsd_path(out, gsd=None, *, no_gsd: bool = False) -> Path | None:
    """Where the GSD copy of a packing goes: ``gsd``, else beside ``out`` (suffix .gsd)."""
    if no_gsd:
        return None
    return Path(gsd) if gsd else gsd_beside(out)


#: the label of a packing's GSD copy in output-path errors (it may be the default path)
GSD_OPTION = "--gsd (the GSD copy; default: --out with suffix .gsd)"


def _existing(path, what: str) -> Path:
    if not Path(path).is_file():
        raise ConfigError(f"{what} file {path} does not exist")
    return Path(path)


def packing_outputs(out, gsd: Path | None) -> dict:
    """The outputs of a packing command, for :func:`fracpack.io.atomic.check_outputs`."""
    return {"--out": out, GSD_OPTION: gsd}


def write_packing(packing: Packing, out, gsd: Path | None) -> None:
    """The one writer of packings: the HDF5 contract layout and, if ``gsd``, its GSD copy,
    as one set (:func:`fracpack.io.layouts.write_packing`, which checks the packing first)."""
    layouts.write_packing(out, packing, gsd=gsd)
    if "phi_square" in packing.attrs:      # trimmed: disks overhanging the square count whole
        log.info("wrote %s: N = %d, phi = %.6f (disks counted whole), phi_square = %.6f "
                 "(their area inside the kept square)", out, packing.N, packing.phi,
                 packing.attrs["phi_square"])
    else:
        log.info("wrote %s: N = %d, phi = %.6f", out, packing.N, packing.phi)


def use_threads(threads: int | None) -> None:
    """Check a thread count and give numba that many (None: leave numba's default)."""
    import numba

    if threads is None:
        return
    if not 1 <= threads <= numba.config.NUMBA_NUM_THREADS:
        raise ConfigError(f"threads = {threads} is outside the allowed range "
                          f"[1, {numba.config.NUMBA_NUM_THREADS}]")
    numba.set_num_threads(threads)


# ---------------------------------------------------------------- packings


def pack_dt(settings: DTSettings, out, *, gsd: Path | None = None,
            trim: TrimSettings | None = None, disks: DiskSettings = DiskSettings(),
            progress: bool = False) -> Packing:
    """A DT packing of a power-law disk set (docs/methods.md sections 1-2), optionally trimmed;
    ``disks`` says how its radii follow the law (random: the trial's radii stream).

    Raises
    ------
    fracpack.errors.PackingFailed
        When the target phi is not reached (``phi_policy: target``).
    """
    from .disks import power_law_disks, radii_rng, trial_rng
    from .dt.highest import pack_power_law
    from .dt.place import check_memory
    from .dt.trim import trim as trim_packing

    s = settings
    if trim is not None and s.bc != "zero":
        raise ConfigError("trim applies to bc = zero only")
    check_outputs({}, packing_outputs(out, gsd))
    check_memory(s.N)  # before the disk set itself is allocated
    rng = radii_rng(s.seed, s.trial) if disks.radii == "random" else None
    disk_set = power_law_disks(s.D, s.N, s.phi, m=s.m, ratio=s.ratio, reading=disks.radii, rng=rng)
    check_memory(s.N, disk_set.R, disk_set.a)
    attrs = dict(disk_set.attrs(), seed=s.seed, trial=s.trial, phi_target=s.phi)
    packing = pack_power_law(
        disk_set, s.bc, lambda: trial_rng(s.seed, s.trial), policy=s.phi_policy,
        phi_step=s.phi_step, progress=progress, attrs=attrs, rebuild_fraction=s.rebuild_fraction,
        max_failures=s.max_failures, triangulation=s.triangulation, placement=s.placement,
        sampler=s.sampler)
    if trim is not None:
        packing = trim_packing(packing, trim.trim)
    write_packing(packing, out, gsd)
    return packing


def cp_workdir(out) -> Path:
    """The LAMMPS run directory kept beside a CP packing: ``<out without suffix>.lammps/``."""
    out = Path(out)
    return out.with_name(out.stem + ".lammps")


def pack_cp(start, out, params, *, protocol: str = "cp", workdir=None, gsd: Path | None = None,
            keep_state: bool = False, progress: bool = False, others: dict | None = None):
    """A CP or DT+CP packing: the start packing compressed in LAMMPS (docs/methods.md section 3).

    Reads the start packing ``start`` (packing.h5 of a periodic packing, e.g. from
    ``fracpack pack dt``), runs :func:`fracpack.cp.run.run_cp` in ``workdir`` (default
    :func:`cp_workdir` of ``out``) and writes the packing to ``out`` and, if ``gsd``, its
    GSD copy. ``params`` is a :class:`fracpack.settings.CPParams`; ``protocol`` one of
    :data:`fracpack.packing.CP_PROTOCOLS`. The work directory must be new, empty or one a
    CP run made (:mod:`fracpack.cp.workdir`), and none of the command's files (``others``:
    those checked elsewhere, the CLI's ``--log``) may be it, lie in it or hold it. A
    finished run keeps its final dump there (a rerun takes it when the outputs were lost);
    ``keep_state`` also keeps the LAMMPS data file (large).

    Raises
    ------
    fracpack.errors.UnsafeOutput
        A work directory that is not fracpack's, is in use by another run, or collides
        with a file of the command (before any work).
    fracpack.errors.CPError
        When the LAMMPS run fails or its final state is unusable.
    """
    from .cp.run import run_cp

    _existing(start, "start packing")
    if workdir is None:
        workdir_path = cp_workdir(out)
        option = "the work directory (default: --out without suffix, plus .lammps)"
    else:
        workdir_path, option = Path(workdir), "--workdir"
    check_outputs({"--from": start}, packing_outputs(out, gsd), others=others)
    check_workdir(workdir_path, option, {"--from": start, **packing_outputs(out, gsd),
                                         **(others or {})})
    if protocol not in CP_PROTOCOLS:
        raise ConfigError(f"protocol = {protocol!r} is not allowed; choose one of {CP_PROTOCOLS}")
    start_path = Path(start)
    result = run_cp(layouts.read_packing(start_path), params, workdir_path, protocol=protocol,
                    keep_state=keep_state, progress=progress)
    result.packing.attrs["start_file"] = str(start_path)
    layouts.write_packing(out, result.packing, gsd=gsd)
    a = result.packing.attrs
    log.info("wrote %s: N = %d, phi %.6f -> %.6f, P/p_a = %.5f, %d steps in %.0f s",
             out, result.packing.N, a["phi_start"], result.packing.phi,
             a["cp_P_final"] / params.pressure, a["cp_steps"], result.wall_seconds)
    return result


def pack_gap(settings: GapSettings, out, *, gsd: Path | None = None,
             progress: bool = False) -> Packing:
    """The windowed space-filling bearing (docs/methods.md section 4)."""
    from . import gap

    s = settings
    check_outputs({}, packing_outputs(out, gsd))
    packing = gap.gap_packing(s.ratio, s.n1, s.n2, s.window(), progress=progress)
    write_packing(packing, out, gsd)
    return packing


def trim(packing_path, out, settings: TrimSettings, *, gsd: Path | None = None) -> Packing:
    """The boundary-trimmed copy of a zero-BC packing (docs/methods.md section 2)."""
    from .dt.trim import trim as trim_packing

    check_outputs({"packing": packing_path}, packing_outputs(out, gsd))
    packing = trim_packing(layouts.read_packing(packing_path), settings.trim)
    write_packing(packing, out, gsd)
    return packing


# ---------------------------------------------------------------- structure


def structure(packing_path, out, settings: StructureSettings, *, threads: int = 1) -> dict:
    """S(q), smoothed S(q) and M(r) of one packing (docs/methods.md section 5); the curves' attrs."""
    from .structure.curves import analyse
    from .structure.grids import log_grid
    from .structure.periodic import UNDEFINED_PERIODIC

    s = settings
    qR = log_grid(s.qR_min, s.qR_max, s.nq)
    rR = log_grid(s.rR_min, s.rR_max, s.nr)
    use_threads(threads)
    check_outputs({"packing": packing_path}, {"--out": out})
    packing = layouts.read_packing(packing_path)
    check_bc(packing.bc)
    R = float(packing.radii.max())
    s.check_packing(R, packing.bc)
    sigma_r = s.sigma_r_for(str(packing.attrs.get("protocol", "")))
    res = analyse(packing.positions, packing.radii, packing.bc, qR=qR, rR=rR,
                  sigma_r=sigma_r, eps=s.eps, max_vectors=s.max_vectors, nthreads=threads)
    attrs = dict(packing.attrs, R=R, sigma_r=sigma_r, eps=s.eps, max_vectors=s.max_vectors,
                 packing=str(packing_path))
    undefined = ~res["S_defined"]
    if undefined.any():
        attrs["S_undefined"] = UNDEFINED_PERIODIC
        log.info("S(q) is undefined at %d of %d q values, q*R up to %.4g: %s", undefined.sum(),
                 undefined.size, qR[undefined].max(), UNDEFINED_PERIODIC)
    layouts.write_h5(out, {k: v for k, v in res.items() if k != "R"}, attrs)
    log.info("wrote %s", out)
    return attrs


def case_id(path, attrs) -> str:
    """A case file's case id: its ``case`` attribute, else its directory's name."""
    return str(attrs.get("case", Path(path).resolve().parent.name))


#: the packing attributes the trials of one case share (their curves files carry them)
CASE_ATTRS = ("protocol", "bc", "D")


def average(curve_paths, out, fit: FitSettings, *, case: str | None = None) -> dict:
    """Trial means and standard errors of a case's curves, with its fit ranges; the attrs.

    The case's description (phi, N, R, and phi_square of trimmed packings) is the mean
    over trials, each trial's value kept as ``<key>_trials``; the per-trial labels
    (trial, seed, packing) are dropped.
    """
    from .structure.curves import average_trials

    check_outputs({"curves": list(curve_paths)}, {"--out": out})
    trials = [layouts.read_h5(c, layouts.CURVES) for c in curve_paths]
    for key in CASE_ATTRS:     # the trials must be of one case
        values = [str(a.get(key)) for _, a in trials]
        if len(set(values)) > 1:
            k = next(i for i, v in enumerate(values) if v != values[0])
            raise ConfigError(f"curves files {curve_paths[0]} and {curve_paths[k]} are of "
                              f"different cases: {key} = {values[0]} and {values[k]}; average "
                              f"the trials of one case")
    data = average_trials([d for d, _ in trials])
    attrs = dict(trials[0][1])
    for key in ("trial", "seed", "packing"):
        attrs.pop(key, None)
    for key in ("phi", "N", "R", "phi_square"):
        if not all(key in a for _, a in trials):     # phi_square: trimmed packings only
            continue
        vals = np.array([float(a[key]) for _, a in trials])
        attrs[key] = float(vals.mean())
        attrs[key + "_trials"] = vals
    attrs.update(trials=len(trials), case=case or Path(out).resolve().parent.name)
    if not data["S_defined"].all():
        attrs["S_undefined"] = str(next((a["S_undefined"] for _, a in trials
                                         if "S_undefined" in a), "S is NaN in a trial"))
    if fit.q is not None:
        attrs["fit_q"] = np.array(fit.q)
    if fit.r is not None:
        attrs["fit_r"] = np.array(fit.r)
    if fit.q is None or fit.r is None:
        log.warning("%s has no fit range of %s: fracpack table and sweep-table need both "
                    "(give --fit-q LO HI and --fit-r LO HI)", out,
                    " and ".join(k for k in ("q", "r") if getattr(fit, k) is None))
    layouts.write_h5(out, data, attrs)
    log.info("wrote %s: %d trials", out, len(trials))
    return attrs


def _read_cases(paths, layout: layouts.Layout) -> list[tuple[str, dict, dict]]:
    """(case id, datasets, attrs) of case files (case curves or pore summaries)."""
    cases = []
    for c in paths:
        data, attrs = layouts.read_h5(c, layout)
        cases.append((case_id(c, attrs), data, attrs))
    return cases


#: case curves with the fit ranges that Table I and the sweep tables fit over
FITTED_CURVES = layouts.Layout(
    layouts.CASE_CURVES.name, "fracpack average with --fit-q LO HI and --fit-r LO HI",
    layouts.CASE_CURVES.data, layouts.CASE_CURVES.attrs + (layouts.Attr("fit_q", "pair"),
                                                           layouts.Attr("fit_r", "pair")))


def _read_pore_summaries(paths) -> list[tuple[str, dict, dict]]:
    """(case id, datasets, attrs) of pore summaries, with the statuses of their D_p and D_c
    fits (``D_p_fit``, ``D_c_fit``: :data:`fracpack.pores.FIT_STATUSES`)."""
    from .pores import FIT_STATUS_KEYS, FIT_STATUSES

    return _read_cases(paths, layouts.PORE_SUMMARY.with_attrs(
        *(layouts.Attr(k, "str", FIT_STATUSES) for k in FIT_STATUS_KEYS)))


def table_paths(stem) -> list[Path]:
    """The files of a table: STEM.csv, STEM.md, STEM.tex."""
    return [Path(f"{stem}{suffix}") for suffix in (".csv", ".md", ".tex")]


def exponents_table(case_curves, stem) -> list[dict]:
    """Table I: alpha and D_f of each case, as STEM.csv, STEM.md and STEM.tex; the rows."""
    from . import tables

    outs = table_paths(stem)
    check_outputs({"cases": list(case_curves)}, {"--out": outs})
    rows = [tables.exponent_row(cid, data, attrs)
            for cid, data, attrs in _read_cases(case_curves, FITTED_CURVES)]
    stem = str(stem)
    tables.write_exponents(rows, *outs)
    for r in rows:
        log.info("%s: alpha = %.3f ± %.3f, D_f = %.3f ± %.3f", r["case"], r["alpha"],
                 r["alpha_err"], r["D_f"], r["D_f_err"])
    log.info("wrote %s (.md, .tex): %d cases", stem + ".csv", len(rows))
    return rows


def sweep_table(case_curves, stem, *, sweep: str, axes, values, pore_summaries=None,
                pores_per_point: int = 1, skipped=()) -> list[dict]:
    """A sweep's table, STEM.csv/.md/.tex: one row per point (and pore reading); the rows.

    Parameters
    ----------
    case_curves : list of path
        The points' case curves, in the order of ``values``.
    sweep : str
    axes : sequence of str
    values : sequence of sequence of str
        Each point's axis values as configured.
    pore_summaries : list of path, optional
        The points' pore summaries, ``pores_per_point`` for each point (its readings), in
        the points' order: the table gets Table II's columns, a row per point and reading.
    pores_per_point : int
    skipped : sequence of (values, why)
    """
    from . import tables

    if len(values) != len(case_curves) or any(len(v) != len(axes) for v in values):
        raise ConfigError(f"sweep {sweep}: give one point of {len(axes)} axis values per "
                          f"curves file ({len(case_curves)} files, {len(values)} points)")
    if pore_summaries and (pores_per_point < 1
                           or len(pore_summaries) != pores_per_point * len(case_curves)):
        raise ConfigError(f"sweep {sweep}: give {pores_per_point} pore summaries per curves "
                          f"file ({len(case_curves)} files, {len(pore_summaries)} summaries)")
    outs = table_paths(stem)
    check_outputs({"curves": list(case_curves), "pores": list(pore_summaries or [])},
                     {"--out": outs})
    cases = _read_cases(case_curves, FITTED_CURVES)
    pores = [[None]] * len(cases)
    if pore_summaries:
        read = [tables.pores_row(cid, attrs)
                for cid, _, attrs in _read_pore_summaries(pore_summaries)]
        pores = [read[k:k + pores_per_point] for k in range(0, len(read), pores_per_point)]
        for (cid, _, _), point in zip(cases, pores):
            other = [p["case"] for p in point if p["case"] != cid]
            if other:
                raise ConfigError(f"sweep {sweep}: the pore summaries of point {cid} are of "
                                  f"case {other[0]}: give them in the points' order")
    rows = [tables.sweep_row(sweep, axes, v, tables.exponent_row(cid, data, attrs), p)
            for v, (cid, data, attrs), point in zip(values, cases, pores) for p in point]
    tables.write_sweep(rows, axes, *outs, with_pores=bool(pore_summaries), skipped=skipped)
    log.info("wrote %s (.md, .tex): sweep %s, %d points, %d left out", outs[0], sweep,
             len(rows), len(skipped))
    return rows


# ---------------------------------------------------------------- pores


#: packing attributes copied into the pores file (labels for tables and plots)
PORE_COPIED_ATTRS = ("protocol", "bc", "D", "ratio", "N", "m", "seed", "trial")
#: packing attributes copied into a case's pore summary besides: the protocol's options,
#: for its label in Table II (:func:`fracpack.tables.protocol_label`)
PORE_LABEL_ATTRS = ("placement", "trim")


def _pore_fit_range(rng):
    """A D_p or D_c fit range (lo, hi or None) in units of a, as floats (checked by the
    settings). Whether it holds enough radii depends on the pores found: not an error,
    a "no range" result (:func:`fracpack.pores.pore_parameters`)."""
    if rng is None:
        return None
    lo, hi = rng
    return float(lo), None if hi is None else float(hi)


def pores(packing_path, out, settings: PoreSettings, *, threads: int | None = None) -> dict:
    """The pores of one packing and their parameters (docs/methods.md section 6); the attrs.

    The reading (:attr:`PoreSettings.reading`: ``exact``, or the erosion's count) picks
    the continuum pores (:func:`fracpack.pores.exact_pores`, either bc) or the pixels
    (:func:`fracpack.pores.find_pores`). The pores file's attributes: the pore set's
    (its ``count`` is the reading), the parameters, a, R, ``exact`` and the packing's
    labels (:data:`PORE_COPIED_ATTRS`).
    """
    from . import pores as pr

    s = settings
    use_threads(threads)
    check_outputs({"packing": packing_path}, {"--out": out})
    packing = layouts.read_packing(packing_path)
    s.check_packing(float(packing.radii.min()))
    radii = packing.radii
    reading = s.reading
    if reading == "exact":
        centres, rho = pr.exact_pores(packing.positions, radii, packing.bc).pores()
        ps = pr.pore_set(centres, rho, radii, bc=packing.bc, reading="exact")
    else:
        ps = pr.find_pores(packing.positions, radii, packing.bc, s.pixels, s.neighbourhood,
                           reading)
    par = pr.pore_parameters(ps, radii, p_range=_pore_fit_range(s.p_range),
                             c_range=_pore_fit_range(s.c_range))
    attrs = {k: packing.attrs[k] for k in PORE_COPIED_ATTRS if k in packing.attrs}
    attrs.update(ps.attrs())
    attrs.update(par)
    attrs.update(a=float(radii.min()), R=float(radii.max()), exact=reading == "exact")
    layouts.write_pores(out, ps.centers, ps.radii, attrs)
    log.info("wrote %s: %d pore disks, F_p = %.4g, d/a = %.4g, D_p = %.3f, D_c = %.3f",
             out, attrs["K"], attrs["F_p"], attrs["d_over_a"], attrs["D_p"], attrs["D_c"])
    return attrs


def summarize_pores(pore_files, packing_files) -> tuple[dict, dict]:
    """Trial means and standard errors of one case's pore parameters.

    Parameters
    ----------
    pore_files, packing_files : sequences of paths, one per trial, same order

    Returns
    -------
    datasets : dict
        ``trial_<param>`` (T,) per-trial values, ``r_over_a`` (CURVE_POINTS,),
        ``Np`` and ``Nc`` (T, CURVE_POINTS) per-trial N_p and N + N_p.
    attrs : dict
        ``<param>`` trial mean and ``<param>_sem`` its standard error, by
        :func:`fracpack.stats.trial_mean` (NaN for one trial; a parameter
        NaN in any trial, e.g. a D_p without a fit range, is NaN), for every
        parameter; ``D_p_fit`` and ``D_c_fit``, the statuses of the fits
        (:func:`fracpack.pores.case_status` of the trials'); ``trials``; the
        labels of the first trial, and of its packing those that name the
        protocol's options (:data:`PORE_LABEL_ATTRS`).
    """
    from .pores import (CURVE_POINTS, FIT_STATUS_KEYS, FIT_STATUSES, PARAMETERS, case_status,
                        distributions)
    from .stats import trial_mean

    layout = layouts.PORES.with_attrs(*(layouts.Attr(k, "number") for k in PARAMETERS),
                                      *(layouts.Attr(k, "str", FIT_STATUSES)
                                        for k in FIT_STATUS_KEYS))

    if len(pore_files) != len(packing_files) or not pore_files:
        raise ConfigError("summarize_pores needs one packing per pores file, at least one")
    rows, Np, Nc, statuses = [], [], [], []
    first = None
    for pf, kf in zip(pore_files, packing_files):
        data, attrs = layouts.read_h5(pf, layout)
        packing = layouts.read_packing(kf)
        radii = packing.radii
        _check_same_packing(pf, attrs, kf, packing)
        if first is None:
            first = attrs
            labels = {k: packing.attrs[k] for k in PORE_LABEL_ATTRS if k in packing.attrs}
            eps_over_a = 1.0 / (attrs["pixels"] * attrs["a"]) if attrs["pixels"] else 1.0
            r_over_a = np.geomspace(0.5 * min(1.0, eps_over_a), 2.0 * attrs["R"] / attrs["a"],
                                    CURVE_POINTS)
        rows.append([float(attrs[k]) for k in PARAMETERS])
        statuses.append([str(attrs[k]) for k in FIT_STATUS_KEYS])
        n_p, n_c = distributions(data["radii"], attrs["F_p"], radii, r_over_a * attrs["a"])
        Np.append(n_p)
        Nc.append(n_c)
    rows = np.array(rows)
    mean, sem = trial_mean(rows)
    out_attrs = {k: first[k] for k in PORE_COPIED_ATTRS + ("pixels", "neighbourhood", "count",
                                                           "a", "R", "p_lo", "p_hi", "c_lo",
                                                           "c_hi")
                 if k in first}
    out_attrs.update(labels, trials=len(rows))
    for k, m, s in zip(PARAMETERS, mean, sem):
        out_attrs[k] = float(m)
        out_attrs[k + "_sem"] = float(s)
    for k, trial_statuses in zip(FIT_STATUS_KEYS, zip(*statuses)):
        out_attrs[k] = case_status(trial_statuses)
    datasets = {f"trial_{k}": rows[:, i] for i, k in enumerate(PARAMETERS)}
    datasets.update(r_over_a=r_over_a, Np=np.array(Np), Nc=np.array(Nc))
    return datasets, out_attrs


def _check_same_packing(pores_path, pores_attrs: dict, packing_path, packing: Packing) -> None:
    """The pores file must be that of the packing: its copied labels and its a and R."""
    own = {k: packing.attrs[k] for k in PORE_COPIED_ATTRS if k in packing.attrs}
    own.update(a=float(packing.radii.min()), R=float(packing.radii.max()))
    other = [k for k, v in own.items() if k in pores_attrs and str(pores_attrs[k]) != str(v)]
    if other:
        k = other[0]
        raise ConfigError(f"pores file {pores_path} is not of packing {packing_path}: its {k} = "
                          f"{pores_attrs[k]!r}, the packing's {own[k]!r}; give each trial's "
                          f"pores with its own packing, in the same order")


def pores_summary(pores_paths, packing_paths, out, *, case: str) -> dict:
    """Trial means and standard errors of one case's pore parameters (:func:`summarize_pores`)
    written to ``out``; the attrs."""
    check_outputs({"pores": list(pores_paths), "--packings": list(packing_paths)},
                     {"--out": out})
    data, attrs = summarize_pores(list(map(str, pores_paths)), list(map(str, packing_paths)))
    attrs = dict(attrs, case=case)
    layouts.write_h5(out, data, attrs)
    log.info("wrote %s from %d trials: D_p = %.3f, D_c = %.3f", out, len(pores_paths),
             attrs["D_p"], attrs["D_c"])
    return attrs


def pores_table(summary_paths, alpha_csv, stem) -> None:
    """Table II from the cases' pore summaries (alpha from Table I's CSV), STEM.csv/.md/.tex."""
    from . import tables

    outs = table_paths(stem)
    check_outputs({"summaries": list(summary_paths), "--alpha": alpha_csv}, {"--out": outs})
    summaries = [(cid, attrs)
                 for cid, _, attrs in _read_pore_summaries(summary_paths)]
    stem = str(stem)
    tables.write_pore_table(summaries, *outs,
                            alpha=tables.read_alpha(_existing(alpha_csv, "Table I")))
    log.info("wrote %s (.md, .tex): %d cases", stem + ".csv", len(summaries))


# ---------------------------------------------------------------- figures


def figure_curves(case_curves, kind: str, outs) -> None:
    """S_smooth against qR (kind S) or M against r/R (kind M) of several cases.

    A trial's own curves file is drawn too, as one bare curve (no error band,
    no fit range: those are the averaged case file's).
    """
    from . import plots

    if kind not in ("S", "M"):
        raise ConfigError(f"kind = {kind!r} is not allowed; choose S or M")
    check_outputs({"cases": list(case_curves)}, {"--out": list(outs)})
    cases = []
    for path in case_curves:
        data, attrs = layouts.read_curves(path)
        cid = case_id(path, attrs)
        if "trial" in attrs and "case" not in attrs:       # a trial's own curves file
            cid = f"{trial_case(path)} {Path(path).resolve().parent.name}"
            log.info("%s: one trial's curves, drawn without error band or fit range (the "
                     "case's averaged curves.h5 has both)", path)
        cases.append((cid, data, attrs))
    plots.plot_curves(cases, outs, kind)
    log.info("wrote %s", ", ".join(map(str, outs)))


def trial_case(packing_path) -> str:
    """The case id of a trial's file: the directory above ``trial-<k>`` (else the file's own)."""
    parent = Path(packing_path).resolve().parent
    return parent.parent.name if parent.name.startswith("trial-") else parent.name


def figure_packing(packing_path, outs, *, window=None, pores_path=None, case=None) -> None:
    """A packing with its disks drawn, the pore space in colour (and the pores of ``pores_path``).

    The title names the case (``case``, default :func:`trial_case`) and its
    protocol, BC, D, R/a, phi and N; a trimmed packing's phi is that of the
    kept square (``phi_square``). A GAP window that keeps only the circles
    wholly inside it says under the figure why pore space lines its edges.
    """
    from . import plots
    from .disks import check_range

    if window:
        for name, value in zip(("window x0", "window y0"), window[:2]):
            check_range(name, value, 0.0, 1.0, low_open=False, high_open=False)
        check_range("window side", window[2], 0.0, 1.0, high_open=False)
    check_outputs({"packing": packing_path, "--pores": pores_path}, {"--out": list(outs)})
    packing = layouts.read_packing(packing_path)
    pore_disks = None
    if pores_path:
        d, _ = layouts.read_h5(pores_path, layouts.PORES)
        pore_disks = (d["centers"], d["radii"])
    attrs = dict(packing.attrs, N=packing.N, phi=packing.attrs.get("phi_square", packing.phi))
    title = plots.case_title(case or trial_case(packing_path), attrs)
    note = None
    if attrs.get("protocol") == "gap" and attrs.get("window_keep") == "inside":
        note = (f"GAP window ({attrs.get('window', 'keep inside')}): the circles that cross "
                "its edges are not kept, which leaves the pore-space strips along the edges "
                "that cut circles (docs/methods.md section 4).")
    plots.plot_packing(packing.positions, packing.radii, packing.bc, outs, window=window,
                       pores=pore_disks, title=title, note=note)
    log.info("wrote %s", ", ".join(map(str, outs)))


def figure_pore_distributions(summary_paths, outs) -> None:
    """N_p(r) and N(r) + N_p(r) of the cases' pore summaries."""
    from . import plots_pores

    check_outputs({"summaries": list(summary_paths)}, {"--out": list(outs)})
    plots_pores.plot_distributions(_read_pore_summaries(summary_paths), outs)
    log.info("wrote %s", ", ".join(map(str, outs)))


def figure_erosion(packing_path, outs, erosion: ErosionSettings, *,
                   neighbourhood: int = PoreSettings.neighbourhood,
                   count: str = PoreSettings.count, case=None) -> None:
    """The erosion picture: the window of the distance map with the most pore disks of
    at least as many steps as the picture has colours (so that it shows them all).

    The window and its pores are :func:`fracpack.pores.erosion_window`'s (the
    pores found on the picture's own raster, with ``neighbourhood`` and
    ``count``); the title names the case (default :func:`trial_case`) and P.
    """
    from . import plots_pores
    from . import pores as pr

    e = erosion
    PoreSettings.check_fields(neighbourhood=neighbourhood, count=count)
    check_outputs({"packing": packing_path}, {"--out": list(outs)})
    packing = layouts.read_packing(packing_path)
    steps = len(plots_pores.EROSION_COLOURS)
    win = pr.erosion_window(packing.positions, packing.radii, packing.bc,
                            neighbourhood=neighbourhood, pixels=e.pixels, size=e.size,
                            reading=count, min_steps=steps)
    name = case or trial_case(packing_path)
    title = (f"erosion of {name}, $P$ = {e.pixels}: the {e.size} x {e.size} pixel window "
             f"with the most pore disks of {steps} steps or more")
    plots_pores.plot_erosion(win.map, outs, eps=1.0 / e.pixels,
                             pores=(win.pore_yx, win.pore_steps), title=title,
                             origin=win.origin)
    log.info("wrote %s (erosion of %s, %d pixels, window at pixel (%d, %d) with %d pore disks)",
             ", ".join(map(str, outs)), packing_path, e.pixels, *win.origin,
             len(win.pore_steps))


def figure_sweep(table_csv, outs, *, x: str, series=(), panels=()) -> None:
    """The sweep figure from its table (:func:`fracpack.plots_sweep.plot_sweep`)."""
    from .plots_sweep import ROWS, plot_sweep
    from .tables import read_csv

    check_outputs({"table": table_csv}, {"--out": list(outs)})
    axes = [f"set_{a}" for a in (x, *series, *panels)]
    frame = read_csv(_existing(table_csv, "sweep table"), "sweep table",
                     ["sweep", "case", "D", *axes, *(c + e for c, _ in ROWS for e in ("", "_err"))],
                     dtype={a: str for a in axes[1:]})
    plot_sweep(frame, outs, x=x, series=series, panels=panels)
    log.info("wrote %s", ", ".join(map(str, outs)))
