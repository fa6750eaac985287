"""The packing fraction of a DT packing: its target phi, or the highest phi reachable
(``phi_policy``), and the search for it (:func:`pack_power_law`).
"""

from __future__ import annotations

import logging
import time

import numpy as np

from ..errors import PackingFailed
from .place import MAX_FAILURES, pack

log = logging.getLogger("fracpack.dt")

#: max_failures of the continued packings that guess phi_policy highest's phi, as a
#: fraction of the packing's: a failure burns max_failures candidates (twice, on a stale
#: and a fresh triangulation), which dominated the guess's cost
CONTINUED_FAILURES = 0.1


def phi_steps(phi: float, phi_step: float) -> list[float]:
    """The packing fractions phi_policy highest may try: phi, phi - phi_step, ... > 0.

    Each is the previous one less ``phi_step``, rounded to 12 decimals (so a phi reads as
    written: 0.915, not 0.9149999999999999); the last is the first whose next would not
    be positive.
    """
    steps = [float(phi)]
    while steps[-1] - phi_step > 0.0:
        steps.append(round(steps[-1] - phi_step, 12))
    return steps


def pack_power_law(disks, bc, make_rng, *, policy="target", phi_step=0.005, progress=False,
                   attrs=None, **options):
    """Pack a :class:`~fracpack.disks.DiskSet` at its phi, or at the highest phi reachable.

    Parameters
    ----------
    disks : DiskSet
        Radii scaled to the target phi.
    bc : {"zero", "periodic"}
    make_rng : callable
        Returns a fresh ``numpy.random.Generator``; called once per attempt, so
        that every attempt (and a rerun) draws the same stream.
    policy : {"target", "highest"}
        ``target``: raise :class:`PackingFailed` if phi is not reached;
        ``highest``: the highest phi of :func:`phi_steps` at which every disk is
        placed by a packing from scratch (each with the same stream, so the packing
        at a phi is the same whichever were tried before, and each phi is packed
        from scratch at most once). The failed packing at phi is continued at lower
        phi (:func:`_continued_step`) to guess that step cheaply, from scratch where
        a try would cost about that; packings from scratch at the guess and the
        step above it confirm it (:func:`_highest_step` searches on if the guess
        was wrong). Stepping down one phi_step at a time took k + 1 packings for k
        steps. Where success is monotone in phi (more room helps: every sweep shape
        and 6 of the 7 cases of benchmarks/results/phi-highest.md) the phi, and so
        the bits, are those of stepping down; where it is not (N = 2000 in steps of
        0.0005 there) the search can stop below an isolated success that only
        stepping down finds.
    options
        Passed to :func:`fracpack.dt.place.pack`.

    Returns
    -------
    Packing
        With attributes ``phi_target`` (the requested phi) and ``phi_policy``.
    """
    assert policy in ("target", "highest"), policy
    steps = phi_steps(disks.phi, phi_step) if policy == "highest" else [disks.phi]
    t0 = time.perf_counter()
    failures = {}  # step index -> its PackingFailed
    tried = []     # step indices in the order tried
    made = {}      # step index -> its packing from scratch, or None

    def attempt(k):
        """The packing at steps[k], or None (its failure kept in ``failures``); each step
        is packed from scratch once."""
        if k not in made:
            made[k] = _from_scratch(k)
        return made[k]

    def _from_scratch(k):
        phi = steps[k]
        tried.append(k)
        radii = disks.radii * np.sqrt(phi / disks.phi)
        log.info("DT %s: N = %d, D = %g, R/a = %.4g, phi = %.4f", bc, disks.N, disks.D,
                 disks.ratio, phi)
        try:
            packing, stats = pack(radii, bc, make_rng(), progress=progress, **options)
        except PackingFailed as err:
            log.warning("%s", err)
            failures[k] = err
            return None
        log.info("placed %d disks in %.2f s: %d triangulations (%.2f s), %d candidates "
                 "(%.1f per disk)", disks.N, stats.wall_seconds, stats.triangulations,
                 stats.triangulation_seconds, stats.attempts, stats.attempts / disks.N)
        return packing

    found = attempt(0)
    if found is None:
        if len(steps) == 1:
            raise failures[0]
        guess = _continued_step(disks, bc, steps, failures[0], make_rng(), options,
                                lambda k: failures[k] if attempt(k) is None else None)
        best, found = _highest_step(attempt, len(steps), guess, failures)
        log.info("phi_policy highest: phi = %.4f reached (target %.4f) with %d packings "
                 "from scratch (continuing the failed one pointed at phi = %.4f), %.1f s",
                 steps[best], steps[0], len(tried), steps[guess], time.perf_counter() - t0)
    found.attrs.update(attrs or {})
    found.attrs.update(phi_policy=policy)
    return found


def _continued_step(disks, bc, steps, failure, rng, options, scratch) -> int:
    """A guess of the first step of ``steps`` at which a packing from scratch places every
    disk, from continuations of the failed packing (the last step if none places them).

    The disks placed before a failure shrink (about their centres, so they still do not
    overlap) to a lower phi and the packing goes on from where it stopped, to its own
    failure or to the last disk: a try that places only the disks the last one did not.
    Only the step is used: the packing returned is always one made from scratch. Each
    failure says how close its step is: the log radius ratio g of its failed disk to the
    smallest (0 where every disk fits) falls with phi, faster the nearer the threshold
    (benchmarks/results/phi-highest.md), so the line through the last two failures
    meets g = 0 no higher than the threshold does (a parabola through three, nearer).
    :func:`_next_step` takes half that distance while it is long and, once it is at most
    :data:`GUESS_WITHIN` steps, returns the first step at or past it as the guess without
    continuing: near the threshold a try places most of the disks at nearly the cost of a
    packing from scratch, and the packings from scratch that confirm the guess are made
    anyway. A try that places every disk more than a step below the last failure is
    bisected back to that failure.

    A try whose failure the fit puts at more than :data:`SCRATCH_PAST` times the disks
    placed so far is made from scratch instead (``scratch(k)``: its PackingFailed, or None
    where it places every disk): such a continuation would cost nearly a packing from
    scratch, and one from scratch decides the result where a continuation only guesses
    (the step above the result is one of those packed from scratch).
    """
    positions = failure.positions
    # a guess: a failure here need not be as certain as one from scratch
    options = dict(options, max_failures=max(1, int(options.get(
        "max_failures", MAX_FAILURES) * CONTINUED_FAILURES)))
    log_ratio = np.log(disks.radii / disks.radii[-1])
    failed = [(0, float(log_ratio[failure.placed]))]  # (step, g) of each failure, in turn

    def places_all(k):
        """True if the try at steps[k] places every disk (else None)."""
        nonlocal positions
        # the disks the fit expects this try to place before it fails
        expected = (np.searchsorted(-log_ratio, -np.polyval(_g_fit(failed), k))
                    if len(failed) > 1 else 0)
        err = None
        if expected > SCRATCH_PAST * len(positions):
            err = scratch(k)
        else:
            try:
                pack(disks.radii * np.sqrt(steps[k] / disks.phi), bc, rng,
                     placed_positions=positions, **options)
            except PackingFailed as stop:
                err = stop
        if err is None:
            return True
        positions = err.positions
        failed.append((k, float(log_ratio[err.placed])))
        return None

    assert len(steps) >= 2, "step 0 failed: a guess needs a step below it"
    k, jump = 1, 1
    while places_all(k) is None:
        if k == len(steps) - 1:
            return k
        guess, k, jump = _next_step(failed, jump, len(steps))
        if guess:
            return k
    last = failed[-1][0]
    return k if k == last + 1 else _bisect(places_all, last, k, True)[0]


#: the extrapolated steps to the threshold within which :func:`_continued_step` guesses
GUESS_WITHIN = 2.0
#: a try of :func:`_continued_step` is made from scratch where its failure is predicted
#: past this many times the disks placed so far
SCRATCH_PAST = 2.0


def _g_fit(failed):
    """g against the step (polynomial coefficients, highest first): the line through the
    last two failures, or the parabola through the last three where it bends down."""
    (k_a, g_a), (k_b, g_b) = failed[-2:]
    if len(failed) > 2:
        c = np.polyfit(*np.array(failed[-3:], dtype=float).T, 2)
        if c[0] < 0:
            return c
    slope = (g_b - g_a) / (k_b - k_a)
    return np.array([slope, g_b - slope * k_b])


def _next_step(failed, jump, n):
    """(guess, k, jump) after a failed continuation: ``guess`` True if k is the guess itself.

    ``failed``: (step, g) of the failures so far, the last at the lowest phi; ``jump``: the
    last step taken. The line through the last two failures, or the parabola through the
    last three where it bends down (g falling faster ahead, as measured), reaches g = 0
    after d steps below the last one: within GUESS_WITHIN, the guess is the first step at
    or past it; else the next try is d / 2 below (at least 1, at most 4 times the last
    jump, and never past step n - 1), or 4 times the last jump where g did not fall.
    """
    (k_a, g_a), (k_b, g_b) = failed[-2:]
    c = _g_fit(failed)
    if len(c) == 3:  # g falls faster ahead: the parabola meets 0 first, at its larger root
        d = float(np.roots(c).real.max()) - k_b
    else:  # the line's zero, written as its two failures give it (no rounding of c)
        d = g_b * (k_b - k_a) / (g_a - g_b) if g_a > g_b else np.inf
    if d <= GUESS_WITHIN:
        return True, min(n - 1, k_b + max(1, int(np.ceil(d)))), jump
    jump = min(4 * jump, max(1, int(d / 2))) if np.isfinite(d) else 4 * jump
    return False, min(n - 1, k_b + jump), jump


def _gallop(attempt, failed, k, n, d=1):
    """(failed, k, attempt(k)): tries step k, then after each failure the failed step + d
    with d doubling (never past n - 1), until a success; attempt(k) is None where the
    last step failed too. ``failed`` is the last step that failed before k."""
    while (got := attempt(k)) is None and k < n - 1:
        failed, k = k, min(k + d, n - 1)
        d *= 2
    return failed, k, got


def _bisect(attempt, failed, best, found):
    """(k, attempt(k)): the first success of ``attempt`` between step ``failed``, a failure,
    and step ``best``, a success that gave ``found`` (None: a failure)."""
    while best - failed > 1:
        mid = (failed + best) // 2
        got = attempt(mid)
        if got is None:
            failed = mid
        else:
            best, found = mid, got
    return best, found


def _highest_step(attempt, n, guess, failures):
    """(k, packing): the first step of 0..n-1 at which ``attempt`` succeeds; step 0 failed.

    From the guess: if it fails, gallop down (guess + 1, + 2, + 4, ...) to a success; then
    gallop up from the success (- 1, - 2, - 4, ...) to a failure; then bisect between
    the two. A good guess costs two packings (itself and the step above it). Raises the
    last step's PackingFailed if no step succeeds.
    """
    failed, best, found = _gallop(attempt, 0, max(1, min(guess, n - 1)), n)
    if found is None:
        raise failures[best]
    d = 1
    while best - failed > 1:
        k = max(failed + 1, best - d)
        packing = attempt(k)
        if packing is None:
            failed = k
            break
        best, found, d = k, packing, 2 * d
    return _bisect(attempt, failed, best, found)
