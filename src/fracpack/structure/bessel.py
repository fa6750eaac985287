"""Bessel J0 for numba code: a port of Cephes j0.c (absolute error ~1e-16).

numba cannot call scipy.special.j0 from compiled code; the Debye-sum reference
(:func:`fracpack.structure.references.structure_factor_debye`) needs J0 in its pair loop.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# Cephes j0.c coefficients
_RP = np.array([-4.79443220978201773821E9, 1.95617491946556577543E12,
                -2.49248344360967716204E14, 9.70862251047306323952E15])
_RQ = np.array([1.0, 4.99563147152651017219E2, 1.73785401676374683123E5,
                4.84409658339962045305E7, 1.11855537045356834862E10,
                2.11277520115489217587E12, 3.10518229857422583814E14,
                3.18121955943204943306E16, 1.71086294081043136091E18])
_PP = np.array([7.96936729297347051624E-4, 8.28352392107440799803E-2,
                1.23953371646414299388E0, 5.44725003058768775090E0,
                8.74716500199817011941E0, 5.30324038235394892183E0,
                9.99999999999999997821E-1])
_PQ = np.array([9.24408810558863637013E-4, 8.56288474354474431428E-2,
                1.25352743901058953537E0, 5.47097740330417105182E0,
                8.76190883237069594232E0, 5.30605288235394617618E0,
                1.00000000000000000218E0])
_QP = np.array([-1.13663838898469149931E-2, -1.28252718670509318512E0,
                -1.95539544257735972385E1, -9.32060152123768231369E1,
                -1.77681167980488050595E2, -1.47077505154951170175E2,
                -5.14105326766599330220E1, -6.05014350600728481186E0])
_QQ = np.array([1.0, 6.43178256118178023184E1, 8.56430025976980587198E2,
                3.88240183605401609683E3, 7.24046774195652478189E3,
                5.93072701187316984827E3, 2.06209331660327847417E3,
                2.42005740240291393179E2])
_DR1 = 5.78318596294678452118E0
_DR2 = 3.04712623436620863991E1


@njit(cache=True, inline="always")
def _polevl(x, c):
    s = c[0]
    for i in range(1, c.shape[0]):
        s = s * x + c[i]
    return s


@njit(cache=True)
def j0(x):
    """Bessel function J0(x) (Cephes algorithm), callable from numba code."""
    x = abs(x)
    if x <= 5.0:
        z = x * x
        if x < 1.0e-5:
            return 1.0 - z / 4.0
        return (z - _DR1) * (z - _DR2) * _polevl(z, _RP) / _polevl(z, _RQ)
    w = 5.0 / x
    z = 25.0 / (x * x)
    p = _polevl(z, _PP) / _polevl(z, _PQ)
    qq = _polevl(z, _QP) / _polevl(z, _QQ)
    xn = x - 0.78539816339744830962
    p = p * math.cos(xn) - w * qq * math.sin(xn)
    return p * 0.79788456080286535588 / math.sqrt(x)
