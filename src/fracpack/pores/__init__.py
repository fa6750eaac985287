"""Pore-size analysis of a packing (docs/methods.md section 6), along PoreSpy's lines.

Submodules
----------
:mod:`.pixels`
    Rasterisation, the chessboard / city-block distance transform and the
    erosion's pore disks (its readings ``"pixels"``, ``"islands"`` and
    ``"sequential"``).
:mod:`.literal`
    The literal step-by-step erosion (the test reference of :mod:`.pixels`).
:mod:`.window`
    The erosion picture's window, where the pores are densest.
:mod:`.exact`
    The exact, pixel-free continuum pores: local maxima of the Euclidean
    clearance; :mod:`.tangent` solves for the circles tangent to three disks or walls.
:mod:`.metrics`
    :class:`PoreSet`, the distributions N_p(r) and N(r) + N_p(r) and the pore
    parameters (S_pcov, F_p, d, N_p(d), <r>_p/d, S_d, D_p, D_c).

The submodules take arrays and return arrays or small dataclasses; the file work
(a packing to its pores file, a case's pores files to a summary) is
:func:`fracpack.stages.pores` and :func:`fracpack.stages.summarize_pores`. A pore
reading is one of :data:`READINGS` (config keys ``pores.count`` and ``pores.exact``;
the pores file's ``count`` attribute). Every public name is importable from
:mod:`fracpack.pores` itself.
"""

from .exact import WALLS, ExactPores, exact_pores
from .literal import erosion_pores_literal
from .metrics import (CURVE_POINTS, FIT_CURVED, FIT_DISKS, FIT_MIN_RADII, FIT_MIN_SPAN,
                      FIT_POINTS, FIT_POWER_LAW, FIT_SHORT, FIT_STATUS_KEYS, FIT_STATUSES,
                      FIT_TOP_COUNT, MAX_SLOPE_SPREAD, PARAMETERS, PoreExponent, PoreSet,
                      case_status, combined_distribution, cumulative_count, distributions,
                      exponent_fit, mean_gap, pore_distribution, pore_parameters, pore_set,
                      slope_spread)
# the private names are for benchmarks/bench_pores.py
from .pixels import (COUNTS, MAX_PIXELS, NEIGHBOURHOODS, READINGS,
                     _local_maxima, _raster_kernel, _transform_checked, distance_transform,
                     erosion_pores, find_pores, rasterize)
from .window import EROSION_DEFAULTS, ErosionWindow, densest_window, erosion_window, window_starts

__all__ = ["COUNTS", "CURVE_POINTS", "EROSION_DEFAULTS", "ErosionWindow",
           "ExactPores",
           "FIT_CURVED", "FIT_DISKS", "FIT_MIN_RADII", "FIT_MIN_SPAN", "FIT_POINTS",
           "FIT_POWER_LAW", "FIT_SHORT", "FIT_STATUS_KEYS", "FIT_STATUSES", "FIT_TOP_COUNT",
           "MAX_PIXELS", "MAX_SLOPE_SPREAD", "NEIGHBOURHOODS", "PARAMETERS", "PoreExponent",
           "PoreSet", "READINGS", "WALLS", "case_status",
           "combined_distribution", "cumulative_count", "densest_window", "distance_transform",
           "distributions",
           "erosion_pores", "erosion_pores_literal", "erosion_window", "exact_pores",
           "exponent_fit", "find_pores", "mean_gap", "pore_distribution", "pore_parameters",
           "pore_set", "rasterize", "slope_spread", "window_starts"]
