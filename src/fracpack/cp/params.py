"""The limits and choices of a CP run's parameters (units: :mod:`fracpack.cp`).

The parameters themselves are :class:`fracpack.settings.CPParams`, declared on the settings
framework with every stage's settings; the cp package takes a built (so checked) one.
"""

import math

from ..packing import SOFT_BOUND_LIMITS

#: timestep bound in units of t_c: velocity-Verlet stability, omega**2 <= 12 kn/m_min
DT_FRACTION_MAX = 2.0 / (math.pi * math.sqrt(12.0))
#: the disks whose kinetic energy the stop criterion averages
STOP_ON = ("all", "contacts")
#: LAMMPS neighbour-list styles
NEIGHBOR_STYLES = ("multi", "bin")
#: largest target pressure p_a (kn/a); also the loosest a packing file may record
PRESSURE_MAX = SOFT_BOUND_LIMITS["cp_pressure"]
#: the fields that say how LAMMPS runs, not what it computes: not stored with the packing
EXECUTION = ("threads", "ranks", "launcher", "restart_every")
