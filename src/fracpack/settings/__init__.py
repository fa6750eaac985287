"""The settings of every stage: one frozen dataclass each, every default and rule once.

Each class is built on :mod:`fracpack.settings.framework` (declared fields, checked once
when built; config blocks, ``fracpack`` options and the JSON schema from the same fields).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from ..cp.params import DT_FRACTION_MAX, EXECUTION, NEIGHBOR_STYLES, PRESSURE_MAX, STOP_ON
from ..disks import MAX_DISKS, RADII_READINGS, SEED_MAX, check_range, resolve_counts
from ..errors import ConfigError
from ..packing import BOUNDARY_CONDITIONS
from ..pores import COUNTS, EROSION_DEFAULTS, MAX_PIXELS, NEIGHBOURHOODS, READINGS
from .framework import NAMES, PAIR, Settings, document, setting

TRIANGULATIONS = ("power", "delaunay")
PLACEMENTS = ("uniform", "contact")
#: how placement uniform draws its candidates (fracpack.dt.place.pack)
SAMPLERS = ("boxes", "cells")
PHI_POLICIES = ("target", "highest")
#: most trials of one case: Snakemake's DAG holds a few jobs per trial (a dry run of one
#: case took 18 s at 3000 trials and did not finish in 190 s, 1.2 GB, at 30000)
MAX_TRIALS = 1000
#: case ids and sweep names: they name paths (a file name holds an id and a few letters)
ID_PATTERN = r"[A-Za-z0-9][A-Za-z0-9._-]{0,99}"
MAX_PHI_STEPS = 100_000   #: most phi values phi_policy highest tries (1e-17 steps never ended)
#: most points of an S(q) or M(r) grid (the default is 300; the pair counter keeps
#: 8 * threads * 4 histogram bins per r value)
MAX_GRID = 100_000


# ---------------------------------------------------------------------------- the stages


@document
@dataclass(frozen=True)
class DTSettings(Settings):
    """A DT packing: the disk set (docs/methods.md section 1) and the DT protocol (section 2)."""

    section = "dt"

    D: float = setting(help_text="exponent of N(r) ~ r^-D", low=0.0, high=2.0,
                       kind=float, case_level=True)
    N: int = setting(help_text="number of disks", low=1, high=MAX_DISKS, kind=int, case_level=True)
    bc: str = setting(help_text="boundary condition", choices=BOUNDARY_CONDITIONS, kind=str,
                      case_level=True)
    phi: float = setting(help_text="target packing fraction", low=0.0, high=1.0, kind=float,
                         case_level=True)
    ratio: float | None = setting(None, "size ratio R/a = N0^(1/D) (give ratio or m)",
                                  kind=float, low=1.0, optional=True, case_level=True)
    m: int | None = setting(None, "repeats of each distinct radius, N/m = N0 (give ratio or m)",
                            kind=int, low=1, optional=True, case_level=True)
    seed: int = setting(0, "seed of the case", low=0, high=SEED_MAX, case_level=True)
    trial: int = setting(0, "trial number: stream `trial` of SeedSequence(seed).spawn",
                         low=0, high=SEED_MAX, config=False)
    phi_policy: str = setting("target", "target: fail if phi is not reached; highest: lower "
                                        "phi in steps of phi_step until every disk is placed",
                              choices=PHI_POLICIES, case_level=True)
    phi_step: float = setting(0.005, "phi decrement of phi_policy highest (>= phi/1e5, 1e-9)",
                              low=0.0)
    triangulation: str = setting("power", "power (weighted Delaunay) or delaunay",
                                 choices=TRIANGULATIONS)
    placement: str = setting("uniform", "where a disk goes in a drawn gap: uniform (a uniform "
                                        "admissible point: RSA) or contact (touching two disks "
                                        "of the gap's triangle)", choices=PLACEMENTS)
    sampler: str = setting("cells", "how placement uniform draws a disk's candidates: cells "
                                    "(uniform points of the gaps' free regions until misses pile "
                                    "up, then refined cells of the admissible region, whose "
                                    "emptiness is decided exactly) or boxes (uniform points of "
                                    "the gaps' free boxes until one fits; the default before "
                                    "issue 28)", choices=SAMPLERS)
    rebuild_fraction: float = setting(0.5, "re-triangulate when the placed count grew by this "
                                           "fraction", low=0.0, high=10.0)
    max_failures: int = setting(200_000, "consecutive rejected candidates for one disk before "
                                         "giving up on a fresh triangulation", low=1)

    def _check(self) -> None:
        if (self.ratio is None) == (self.m is None):
            raise ConfigError("give one of ratio (R/a) or m, not both")
        resolve_counts(self.D, self.N, self.m, self.ratio)   # N a multiple of the m needed
        low = max(self.phi / MAX_PHI_STEPS, 1e-9)
        if not low <= self.phi_step < self.phi:
            raise ConfigError(f"dt.phi_step = {self.phi_step} is outside the allowed range "
                              f"[{low:.3g}, phi = {self.phi}): at most {MAX_PHI_STEPS} steps")


@document
@dataclass(frozen=True)
class DiskSettings(Settings):
    """The radii of every DT-made case (the scene's ``disks`` block; GAP makes its own)."""
    section = "disks"
    radii: str = setting("quantiles", "quantiles: the N0 quantiles k^(-1/D), m times each; random: "
                                      "N draws from the law on [a, R]", choices=RADII_READINGS)


@document
@dataclass(frozen=True)
class CPParams(Settings):
    """Parameters of one CP run (units and choices: :mod:`fracpack.cp`, docs/methods.md
    section 3)."""

    section = "cp"

    pressure: float = setting(1e-4, "target pressure p_a (kn/a); docs/methods.md: 1e-4",
                              low=0.0, high=PRESSURE_MAX, high_open=False)
    dt_fraction: float = setting(1.0 / 25.0, "timestep in units of t_c = pi sqrt(m_min/kn)",
                                 low=0.0, high=DT_FRACTION_MAX, high_open=False)
    pdamp: float = setting(5.0, "barostat damping time (LAMMPS time); only pdamp*modulus "
                                "matters", low=0.0)
    modulus: float = setting(1.0, "barostat bulk modulus (kn/a); only pdamp*modulus matters",
                             low=0.0)
    ke_threshold: float = setting(1e-9, "stop when the mean kinetic energy per disk is below "
                                        "this (kn a^2)", low=0.0)
    pressure_tol: float = setting(0.005, "stop when |P/p_a - 1| is below this", low=0.0,
                                  high=0.5)
    stop_on: str = setting("all", "disks whose kinetic energy the stop criterion averages: "
                                  "all, or contacts (disks with a contact)", choices=STOP_ON)
    check_every: int = setting(1000, "steps between evaluations of the stop criterion and "
                                     "rows of the thermo table", low=1)
    max_steps: int = setting(10_000_000, "hard cap on the steps; reaching it is an error", low=1)
    neighbor: str = setting("multi", "LAMMPS neighbour-list style", choices=NEIGHBOR_STYLES)
    skin: float = setting(0.5, "neighbour skin (a)", low=0.0, high=10.0, high_open=False)
    collection_ratio: float = setting(2.0, "multi: ratio of the upper diameter bounds of "
                                           "consecutive size collections", low=1.0)
    max_overlap: float = setting(0.05, "largest allowed overlap r_i + r_j - d_ij of the final "
                                       "state (a); a pair also passes within "
                                       "max_overlap_load p_a r / kn (r the larger radius)",
                                 low=0.0, high=1.0, high_open=False)
    max_overlap_load: float = setting(
        100.0, "largest allowed overlap of a pair of the final state in units of p_a r / kn, "
               "r its larger radius (the overlap of a contact carrying p_a over r), at most "
               "half its smaller radius",
        low=0.0, low_open=False, high=1e6, high_open=False)
    threads: int = setting(1, "OpenMP threads of LAMMPS (-sf omp); 1 runs the plain styles",
                           low=1)
    ranks: int = setting(1, "MPI ranks of LAMMPS; more than one runs it on this node under the "
                            "mpiexec of the mpich package (or under `launcher`)", low=1)
    launcher: str = setting("", "command prefix for MPI runs, e.g. 'srun -n {ranks}' across "
                                "nodes ({ranks} is replaced); empty: mpiexec -launcher fork -n "
                                "{ranks} when ranks > 1")
    restart_every: int = setting(20_000, "steps between LAMMPS restart files (a multiple of "
                                         "check_every; 0: none); an interrupted run resumes "
                                         "from the newest complete one", low=0)

    def _check(self) -> None:
        if self.restart_every % self.check_every:
            raise ConfigError(f"cp.restart_every = {self.restart_every} must be 0 or a multiple "
                              f"of cp.check_every = {self.check_every}")

    def attrs(self) -> dict:
        """The parameters as packing attributes (``cp_`` prefix), without the execution settings
        (threads, ranks, launcher, restart_every)."""
        return {f"cp_{k}": v for k, v in dataclasses.asdict(self).items() if k not in EXECUTION}


@document
@dataclass(frozen=True)
class TrimSettings(Settings):
    """The boundary-trimmed construction (docs/methods.md section 2)."""

    section = "trim"

    trim: float = setting(0.92, "edge of the kept centred square (zero BC); the kept disks "
                                "are rescaled to the unit square", low=0.0, high=1.0,
                          high_open=False, case_level=True)


@document
@dataclass(frozen=True)
class GapSettings(Settings):
    """The windowed space-filling bearing (docs/methods.md section 4); lengths in strip units."""

    section = "gap"

    ratio: float = setting(help_text="size ratio R/a (at most fracpack.gap.RATIO_MAX)",
                           kind=float, low=1.0, case_level=True)
    n1: int = setting(0, "family index n1 (at most fracpack.gap.N_MAX)", low=0)
    n2: int = setting(0, "family index n2 (n1 or n2 must be 0)", low=0)
    window_side: float = setting(1.0, "window edge (1: the strip height)", low=0.0, high=1.0,
                                 high_open=False)
    window_x: float = setting(0.0, "window centre x (0: the C1-C2 axis)")
    window_y: float = setting(0.5, "window centre y, side/2 <= y <= 1 - side/2", low=0.0,
                              high=1.0, low_open=False, high_open=False)
    keep: str = setting("inside", "inside: circles wholly inside the window; centre: circles "
                                  "whose centre is inside", choices=("inside", "centre"))

    def window(self):
        """The :class:`fracpack.gap.Window` of these (checked) settings."""
        from ..gap import Window

        return Window(side=self.window_side, x_centre=self.window_x, y_centre=self.window_y,
                      keep=self.keep)

    def _check(self) -> None:
        from ..gap import RATIO_MAX, bearing_geometry

        check_range("ratio", self.ratio, 1.0, RATIO_MAX, high_open=False)
        h = self.window_side / 2
        if not h <= self.window_y <= 1.0 - h:
            raise ConfigError(f"gap.window_y = {self.window_y} is outside the allowed range "
                              f"[window_side/2, 1 - window_side/2] = [{h}, {1.0 - h}]: the "
                              f"window must lie in the strip")
        bearing_geometry(self.n1, self.n2)


@document
@dataclass(frozen=True)
class StructureSettings(Settings):
    """Grids (in units of the largest radius R) and methods of S(q) and M(r) (section 5)."""

    section = "structure"

    nq: int = setting(300, "number of q values", low=2, high=MAX_GRID)
    qR_min: float = setting(0.1, "smallest q*R", low=0.0)
    qR_max: float = setting(3000.0, "largest q*R", low=0.0)
    nr: int = setting(300, "number of r values", low=2, high=MAX_GRID)
    rR_min: float = setting(1e-4, "smallest r/R", low=0.0)
    rR_max: float = setting(1.0, "largest r/R; pairs are counted only up to it (periodic BC "
                                 "needs rR_max * R < 0.5)", low=0.0)
    eps: float = setting(1e-6, "NUFFT tolerance", low=1e-15, high=0.1)
    max_vectors: int = setting(20000, "periodic BC: vector budget per q shell; a larger shell is "
                                      "averaged over the sub-lattice 2 pi m Z^2 that fits it",
                               low=1)
    sigma_r: float | None = setting(None, "relative width of the log-normal smoothing (none: "
                                          "the study's for the packing's protocol, "
                                          "fracpack.structure.smoothing.default_sigma_r)",
                                    kind=float, low=0.0, high=10.0, optional=True,
                                    case_level=True)

    def _check(self) -> None:
        for x in ("q", "r"):
            lo, hi = getattr(self, f"{x}R_min"), getattr(self, f"{x}R_max")
            if not lo < hi:
                raise ConfigError(f"structure.{x}R_min = {lo} must be below "
                                  f"structure.{x}R_max = {hi}")

    def sigma_r_for(self, protocol: str) -> float:
        """The smoothing width for a packing of ``protocol``: the given one, or the study's."""
        from ..structure.smoothing import default_sigma_r

        return self.sigma_r if self.sigma_r is not None else default_sigma_r(protocol)

    def check_packing(self, R: float, bc: str) -> None:
        """Periodic BC counts pairs by minimum image: the largest r must be below half the box."""
        if bc == "periodic" and self.rR_max * R >= 0.5:
            raise ConfigError(f"structure.rR_max = {self.rR_max} gives r = {self.rR_max * R:.4g} "
                              f"box; periodic BC needs r < 0.5 box, i.e. rR_max < {0.5 / R:.4g}")


@document
@dataclass(frozen=True)
class FitSettings(Settings):
    """Fit ranges of the exponents of Table I: alpha over q*R, D_f over r/R."""

    section = "fit"

    q: tuple | None = setting(None, "fit range of S(q) in q*R", kind=PAIR, low=0.0,
                              optional=True)
    r: tuple | None = setting(None, "fit range of M(r) in r/R", kind=PAIR, low=0.0,
                              optional=True)

    def check_grid(self, grid: StructureSettings) -> None:
        """Each range must lie inside the grid the curves are computed on."""
        for axis in ("q", "r"):
            rng = getattr(self, axis)
            lo_key, hi_key = f"{axis}R_min", f"{axis}R_max"
            lo_g, hi_g = getattr(grid, lo_key), getattr(grid, hi_key)
            if rng is not None and not lo_g <= rng[0] < rng[1] <= hi_g:
                raise ConfigError(f"fit.{axis} = [{rng[0]}, {rng[1]}] must lie inside the grid "
                                  f"[{lo_key}, {hi_key}] = [{lo_g}, {hi_g}] (set structure: "
                                  f"{{{hi_key}: ...}} in the case)")

    def check_defined(self, grid: StructureSettings, R: float, bc: str) -> None:
        """Periodic BC: the q range must lie where the shells hold lattice vectors."""
        from ..fit import check_defined
        from ..structure.grids import log_grid
        from ..structure.periodic import UNDEFINED_PERIODIC, shell_defined

        if bc != "periodic" or self.q is None:
            return
        qR = log_grid(grid.qR_min, grid.qR_max, grid.nq)
        check_defined(qR, shell_defined(qR / R), self.q, UNDEFINED_PERIODIC)


@document
@dataclass(frozen=True)
class PoreSettings(Settings):
    """The erosion pores of one packing and their parameters (docs/methods.md section 6)."""

    section = "pores"

    pixels: int = setting(2048, "raster edge P", low=8, high=MAX_PIXELS)
    neighbourhood: int = setting(8, "erosion neighbourhood: 8 (chessboard) or 4 (city block)",
                                 choices=NEIGHBOURHOODS)
    count: str = setting("pixels", "pixels: every vanishing pixel is a pore disk (the spec); "
                                   "islands: one disk per island that vanishes whole; "
                                   "sequential: a step's pixels leave one by one in row-major "
                                   "order, a pore disk where no neighbour is left",
                         choices=COUNTS)
    p_range: tuple | None = setting(None, "D_p fit range in units of a; HI 'auto' (null): the "
                                          "10th largest pore (none: 1 auto)", kind=PAIR,
                                    low=0.0, optional=True, auto=True)
    c_range: tuple | None = setting(None, "D_c fit range in units of a; HI 'auto' (null): R/a "
                                          "(none: 1 auto)", kind=PAIR, low=0.0, optional=True,
                                    auto=True)
    exact: bool = setting(False, "pixel-free pores: circles tangent to three disks or walls",
                          config=False)
    trials: int | None = setting(None, "pores of the first TRIALS trials of each case with "
                                       "pores (null: every trial)", kind=int, low=1,
                                 high=MAX_TRIALS, optional=True, cli=False)
    readings: list | None = setting(None, "further readings of the same trials, each with its "
                                          "own files and table rows: exact (the continuum "
                                          "pores) or a count other than `count`", kind=NAMES,
                                    choices=READINGS, optional=True, cli=False)

    def _check(self) -> None:
        if self.readings and self.count in self.readings:
            raise ConfigError(f"pores.readings = {list(self.readings)} repeats pores.count = "
                              f"{self.count!r}, the main reading")

    @property
    def reading(self) -> str:
        """This reading's name: ``exact`` or the count."""
        return "exact" if self.exact else self.count

    def for_reading(self, name: str):
        """The settings of one packing's reading ``name`` (one of :data:`READINGS`)."""
        return self.replace(exact=name == "exact", count=self.count if name == "exact" else name,
                            readings=None)

    def check_packing(self, a: float) -> None:
        """The raster must resolve the smallest disk (radius ``a``, box units): a >= 1 pixel.

        Below it the smallest disks fall between pixel centres, the pores are those of the
        raster, and d/a and D_p describe the pixels, not the packing.
        """
        if self.exact or a * self.pixels >= 1.0:
            return
        need = math.ceil(1.0 / a)
        fix = (f"pores.pixels must be at least {need}" if need <= MAX_PIXELS else
               f"no raster up to {MAX_PIXELS} pixels does; use the exact pores (--exact)")
        raise ConfigError(f"pores.pixels = {self.pixels} puts the smallest disk radius a = "
                          f"{a:.3g} box at {a * self.pixels:.3g} pixel, below one pixel: {fix}")

    def memory_mb(self) -> int:
        """Scheduler memory of one job: the uint16 distance map (2 bytes a pixel) and margin."""
        return int(3 * 2 * self.pixels * self.pixels / 2**20) + 1000


@document
@dataclass(frozen=True)
class ErosionSettings(Settings):
    """The erosion picture: the window of the distance map with the most pore disks."""

    section = "erosion"

    pixels: int = setting(EROSION_DEFAULTS["pixels"], "raster edge P of the picture", low=8,
                          high=MAX_PIXELS)
    size: int = setting(EROSION_DEFAULTS["size"], "window edge in pixels (<= pixels)", low=3)

    def _check(self) -> None:
        if self.size > self.pixels:
            raise ConfigError(f"erosion.size = {self.size} is outside the allowed range "
                              f"[3, pixels = {self.pixels}]")


@document
@dataclass(frozen=True)
class ReportSettings(Settings):
    """Figures of the report."""

    section = "report"

    packing_figures: list | None = setting(None, "case ids whose trial 0 is drawn (not given: "
                                                 "every listed case; []: none)", kind=NAMES, optional=True)
    paper: bool = setting(False, "also the paper's outputs: figures/paper/, the tables in the "
                                 "study's layout and the reproduction status (paper.smk)")
