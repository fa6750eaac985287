"""finufft options shared by the zero-BC and the periodic S(q)."""

from __future__ import annotations

import math

#: finufft upsampling factor for eps >= FINE_EPS: 1.25 keeps the fine grids 2.6 times
#: smaller than the default 2, measured 4-10 times faster on large grids at equal error;
#: below FINE_EPS its kernel would need more than finufft's 16 points, so 2 is used
UPSAMPFAC = 1.25
FINE_EPS = 1e-8


def upsampling(eps):
    """finufft upsampling factor and its kernel width (points per dimension) for ``eps``."""
    if eps >= FINE_EPS:
        sigma = UPSAMPFAC
        w = math.ceil(-math.log(eps) / (math.pi * math.sqrt(1.0 - 1.0 / sigma)))
    else:
        sigma = 2.0
        w = math.ceil(-math.log10(eps)) + 1
    return sigma, max(2, min(16, w))
