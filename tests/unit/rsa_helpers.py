"""A reference RSA for the DT tests (test_dt, test_dt_sampler)."""

import numpy as np


def brute_force_rsa(radii, bc, rng, max_tries=100000):
    """Reference O(N^2) random sequential addition: uniform proposals over the whole box."""
    pos = np.empty((len(radii), 2))
    for k, rho in enumerate(radii):
        for _ in range(max_tries):
            p = rng.random(2) if bc == "periodic" else rho + (1 - 2 * rho) * rng.random(2)
            d = p - pos[:k]
            if bc == "periodic":
                d -= np.round(d)
            if np.all(np.einsum("ij,ij->i", d, d) >= (rho + radii[:k]) ** 2):
                pos[k] = p
                break
        else:
            raise RuntimeError("brute-force RSA stuck")
    return pos
