from types import SimpleNamespace

import numpy as np
import pytest
from scipy import stats

from fracpack import stages
from fracpack.disks import power_law_disks, trial_rng
from fracpack.dt import highest, place
from fracpack.dt.trim import trim
from fracpack.errors import ConfigError, PackingFailed
from fracpack.geometry import contact_pairs
from fracpack.settings import DTSettings
from rsa_helpers import brute_force_rsa


def _rng(seed=0):
    return np.random.default_rng(seed)


@pytest.mark.parametrize("bc", ["zero", "periodic"])
@pytest.mark.parametrize("triangulation", ["power", "delaunay"])
def test_packing_is_valid_and_reaches_phi(bc, triangulation, valid_packing):
    ds = power_law_disks(1.5, 3000, 0.9, m=10)  # R/a = 44.8
    packing, st = place.pack(ds.radii, bc, _rng(1), triangulation=triangulation)
    valid_packing(packing.positions, packing.radii, bc)
    assert packing.phi == pytest.approx(0.9, rel=1e-12)
    assert packing.phi == pytest.approx(np.pi * np.sum(packing.radii**2), rel=1e-15)
    assert packing.attrs["bc"] == bc and packing.attrs["protocol"] == "dt"
    assert st.triangulations >= 2


def test_periodic_packing_uses_the_seam(valid_packing):
    ds = power_law_disks(1.5, 2000, 0.85, ratio=100)
    packing, _ = place.pack(ds.radii, "periodic", _rng(3))
    p, r = packing.positions, packing.radii
    crossing = np.any((p - r[:, None] < 0) | (p + r[:, None] > 1), axis=1)
    assert crossing.sum() > 10  # disks do wrap around the seam
    valid_packing(p, r, "periodic")
    # the check really sees across the seam: shifting by half a box keeps it valid
    valid_packing(np.mod(p + 0.5, 1.0), r, "periodic")


def _touching_earlier(packing, bc):
    """Per disk, how many disks placed before it (larger index = later) it touches."""
    i, j, _ = contact_pairs(packing.positions, packing.radii, bc, slack=1e-9)
    return np.bincount(np.maximum(i, j), minlength=packing.N)


@pytest.mark.parametrize("bc", ["zero", "periodic"])
def test_contact_placement_touches_two_earlier_disks(bc, valid_packing):
    ds = power_law_disks(1.5, 3000, 0.9, m=10)
    contact, _ = place.pack(ds.radii, bc, _rng(4), placement="contact")
    valid_packing(contact.positions, contact.radii, bc)
    assert contact.attrs["placement"] == "contact"
    # after the first batch (placed before any disk is triangulated): every disk
    # touches an earlier one, most touch two
    touching = _touching_earlier(contact, bc)[64:]
    assert np.mean(touching >= 1) > 0.95
    assert np.mean(touching >= 2) > 0.75
    uniform, _ = place.pack(ds.radii, bc, _rng(4))
    assert np.mean(_touching_earlier(uniform, bc) >= 1) < 0.01
    again, _ = place.pack(ds.radii, bc, _rng(4), placement="contact")
    assert again.positions.tobytes() == contact.positions.tobytes()


def _random_triangle_disks(rng):
    """Three non-overlapping disks with centres forming a triangle."""
    while True:
        c = rng.random((3, 2))
        d = np.hypot(*(c[[0, 1, 2]] - c[[1, 2, 0]]).T)
        rmax = d.min() / 2
        r = rng.random(3) * rmax
        if all(d[k] > r[k] + r[(k + 1) % 3] for k in range(3)):
            return c, r


def _free_points(c, r, rho, npts, rng):
    u, v = rng.random((2, npts))
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    p = c[0] + u[:, None] * (c[1] - c[0]) + v[:, None] * (c[2] - c[0])
    clear = np.min(np.hypot(*(p[:, None, :] - c[None]).transpose(2, 0, 1)) - r[None], axis=1)
    return p, clear


@pytest.mark.slow
def test_triangle_bound_is_an_upper_bound():
    rng = _rng(5)
    gaps = []
    for _ in range(300):
        c, r = _random_triangle_disks(rng)
        g = place._triangle_bounds(c.reshape(1, 6), r.reshape(1, 3), False)[0]
        _, clear = _free_points(c, r, 0.0, 20000, rng)
        assert clear.max() <= g
        gaps.append(g - clear.max())


def test_tangent_circle_is_solved_exactly():
    rng = _rng(8)
    for _ in range(200):
        p, t = rng.random(2), 0.05 + 0.1 * rng.random()
        ang = np.sort(rng.random(3)) * 2 * np.pi
        if np.max(np.diff(np.r_[ang, ang[0] + 2 * np.pi])) >= np.pi:
            continue  # p must lie inside the triangle of centres
        r = 0.05 + 0.2 * rng.random(3)
        c = p + (r + t)[:, None] * np.stack([np.cos(ang), np.sin(ang)], axis=1)
        got = place._tangent_clearance(*np.column_stack([c, r]).ravel())
        assert got == pytest.approx(t, rel=1e-9)


@pytest.mark.slow
def test_free_box_contains_every_free_point():
    rng = _rng(6)
    nonempty = 0
    for _ in range(300):
        c, r = _random_triangle_disks(rng)
        txy, tr = c.reshape(1, 6), r.reshape(1, 3)
        g = place._triangle_bounds(txy, tr, False)[0]
        rho = rng.random() * max(g, 1e-6)
        box = place._free_boxes(txy, tr, 1, rho, False)[0]
        p, clear = _free_points(c, r, rho, 20000, rng)
        free = p[(clear >= rho) & np.all((p >= 0) & (p <= 1), axis=1)]
        if len(free):
            nonempty += 1
            assert np.all(free[:, 0] >= box[0]) and np.all(free[:, 0] <= box[0] + box[2])
            assert np.all(free[:, 1] >= box[1]) and np.all(free[:, 1] <= box[1] + box[3])
            # and the box is not much larger than the free region's own extent
            assert box[2] <= np.ptp(free[:, 0]) + 0.05 and box[3] <= np.ptp(free[:, 1]) + 0.05
    assert nonempty > 100


def _observables(pos, radii, bc):
    """Surface gap of each of the last 40 disks to its nearest earlier disk, and wall distance."""
    out = []
    for k in range(len(radii) - 40, len(radii)):
        d = pos[k] - pos[:k]
        if bc == "periodic":
            d -= np.round(d)
        out.append(np.min(np.hypot(d[:, 0], d[:, 1]) - radii[:k]) - radii[k])
    wall = np.minimum(pos[-40:], 1 - pos[-40:]).min(axis=1)
    return np.array(out), wall


@pytest.mark.slow
@pytest.mark.parametrize("bc", ["zero", "periodic"])
def test_dt_has_the_statistics_of_brute_force_rsa(bc):
    # the box sampler's (the cell sampler's, the default: test_dt_sampler.py)
    ds = power_law_disks(1.5, 200, 0.6, m=1)
    ref_gap, ref_wall, dt_gap, dt_wall = [], [], [], []
    for trial in range(150):
        rng = trial_rng(11, trial)
        p_ref = brute_force_rsa(ds.radii, bc, rng)
        p_dt = place.pack(ds.radii, bc, rng, rebuild_fraction=0.5, sampler="boxes")[0].positions
        for p, gaps, walls in ((p_ref, ref_gap, ref_wall), (p_dt, dt_gap, dt_wall)):
            g, w = _observables(p, ds.radii, bc)
            gaps.append(g)
            walls.append(w)
    assert stats.ks_2samp(np.concatenate(ref_gap), np.concatenate(dt_gap)).pvalue > 1e-3
    if bc == "zero":
        assert stats.ks_2samp(np.concatenate(ref_wall), np.concatenate(dt_wall)).pvalue > 1e-3


def test_same_seed_same_bits_and_trials_differ():
    ds = power_law_disks(1.5, 1000, 0.85, ratio=100)
    a = place.pack(ds.radii, "zero", trial_rng(4, 0))[0].positions
    b = place.pack(ds.radii, "zero", trial_rng(4, 0))[0].positions
    c = place.pack(ds.radii, "zero", trial_rng(4, 1))[0].positions
    assert a.tobytes() == b.tobytes()
    assert not np.array_equal(a, c)


def test_unreachable_target_reports_and_highest_policy_lowers_phi():
    ds = power_law_disks(1.5, 1000, 0.97, m=25)  # R/a = 11.7: far too dense for RSA
    with pytest.raises(PackingFailed) as err:
        place.pack(ds.radii, "zero", _rng(0), max_failures=2000)
    assert "placed" in str(err.value) and "radius" in str(err.value)
    assert 0 < err.value.placed < 1000
    packing = highest.pack_power_law(ds, "zero", lambda: _rng(0), policy="highest", phi_step=0.1,
                                max_failures=2000)
    assert packing.phi < 0.97 and packing.N == 1000
    assert packing.attrs["phi_policy"] == "highest"


@pytest.mark.parametrize("kwargs,field", [
    (dict(bc="walls"), "bc"),
    (dict(rebuild_fraction=0.0), "rebuild_fraction"),
    (dict(max_failures=0), "max_failures"),
    (dict(triangulation="voronoi"), "triangulation"),
    (dict(placement="tangent"), "placement"),
])
def test_bad_options_name_the_field(kwargs, field, tmp_path):
    # the options' ranges are checked once, by the settings the DT stage is given
    # (fracpack.dt takes them as they are)
    options = {"bc": "zero", **kwargs}
    with pytest.raises(ConfigError, match=field):
        stages.pack_dt(DTSettings(D=1.5, N=100, m=1, phi=0.5, **options), tmp_path / "p.h5")
    assert not (tmp_path / "p.h5").exists()


def test_trim_keeps_the_centred_square_and_rescales(valid_packing):
    ds = power_law_disks(1.5, 2000, 0.85, ratio=100)
    packing, _ = place.pack(ds.radii, "zero", _rng(2))
    packing.attrs.update(ds.attrs())
    t = trim(packing, 0.92)
    inside = np.all((packing.positions >= 0.04) & (packing.positions < 0.96), axis=1)
    assert t.N == inside.sum() < packing.N
    np.testing.assert_allclose(t.positions * 0.92 + 0.04, packing.positions[inside])
    np.testing.assert_allclose(t.radii, packing.radii[inside] / 0.92)
    assert np.all((t.positions >= 0) & (t.positions < 1))
    assert t.attrs["trim"] == 0.92 and t.attrs["N_untrimmed"] == 2000
    # phi counts overhanging disks whole; phi_square only their part inside the square
    over = (t.positions - t.radii[:, None] < 0) | (t.positions + t.radii[:, None] > 1)
    assert over.any()
    whole_inside = np.pi * np.sum(t.radii[~over.any(axis=1)] ** 2)
    assert whole_inside < t.attrs["phi_square"] < t.phi
    # an independent estimate: the fraction of a fine grid of the square inside a disk
    h = 1.0 / 2000
    g = (np.arange(2000) + 0.5) * h
    covered = np.zeros((2000, 2000), dtype=bool)
    for (x, y), r in zip(t.positions, t.radii):
        ix = slice(max(int((x - r) / h), 0), min(int((x + r) / h) + 2, 2000))
        iy = slice(max(int((y - r) / h), 0), min(int((y + r) / h) + 2, 2000))
        covered[iy, ix] |= (g[iy, None] - y) ** 2 + (g[None, ix] - x) ** 2 <= r * r
    assert t.attrs["phi_square"] == pytest.approx(covered.mean(), abs=1e-3)
    # trimming keeps the disks apart
    i, j, gap = contact_pairs(t.positions, t.radii, "zero")
    assert len(gap) == 0 or gap.min() >= -1e-9 * t.radii.min()


def test_trim_refuses_a_periodic_packing():
    ds = power_law_disks(1.5, 500, 0.8, m=5)
    packing, _ = place.pack(ds.radii, "periodic", _rng(3))
    with pytest.raises(ConfigError, match="bc = zero only"):
        trim(packing, 0.92)


def test_highest_policy_finds_the_phi_of_stepping_down_in_fewer_packings(monkeypatch):
    # R/a = 11.7 at max_failures 2000: phi 0.97 is far out of reach, the highest reached is
    # some steps of 0.01 lower
    ds = power_law_disks(1.5, 1000, 0.97, m=25)
    step, opts = 0.01, {"max_failures": 2000}
    # the reference: step down one phi_step at a time, from scratch, as fracpack did before
    for k, phi in enumerate(highest.phi_steps(ds.phi, step)):
        try:
            ref, _ = place.pack(ds.radii * np.sqrt(phi / ds.phi), "zero", _rng(3), **opts)
            break
        except PackingFailed:
            continue
    assert k >= 4, "the case must need several steps down"
    fresh = []  # packings from scratch (not continuations of a failed one)
    pack = place.pack
    monkeypatch.setattr(highest, "pack", lambda *a, **kw: fresh.append(
        kw.get("placed_positions") is None) or pack(*a, **kw))
    got = highest.pack_power_law(ds, "zero", lambda: _rng(3), policy="highest", phi_step=step,
                            **opts)
    assert got.phi == ref.phi
    assert got.positions.tobytes() == ref.positions.tobytes()
    assert sum(fresh) <= k // 2


@pytest.mark.parametrize("failed, jump, n, want", [
    # g linear in the step, 0 at step 20: the line is exact; half the way while far
    ([(0, 2.0), (1, 1.9)], 1, 40, (False, 5, 4)),       # d = 19: half, at most 4 x 1
    ([(1, 1.9), (5, 1.5)], 4, 40, (False, 12, 7)),      # d = 15: half
    ([(12, 0.8), (16, 0.4)], 4, 40, (False, 18, 2)),    # d = 4
    ([(16, 0.4), (18, 0.19)], 2, 40, (True, 20, 2)),    # d = 1.8: the guess, the step past 0
    ([(36, 0.4), (38, 0.19)], 2, 39, (True, 38, 2)),    # a guess past the last step: the last
    ([(16, 0.4), (18, 0.25)], 2, 40, (False, 19, 1)),   # d = 3.3: one step
    ([(3, 0.5), (4, 0.1)], 1, 40, (True, 5, 1)),        # d = 0.25: the next step
    ([(2, 0.6), (4, 0.24)], 2, 40, (True, 6, 2)),       # d = 1.33: the first step past it
    ([(3, 0.5), (4, 0.5)], 2, 40, (False, 12, 8)),      # g did not fall: 4 x the jump
    ([(0, 2.0), (1, 1.9)], 1, 4, (False, 3, 4)),        # never past the last step
    ([(30, 0.2), (38, 0.1)], 8, 40, (False, 39, 4)),
    # three failures with g bending down: the parabola's root, 1.82 steps on (the line's:
    # 2.57, one more continuation)
    ([(0, 1.0), (2, 0.8), (4, 0.45)], 2, 40, (True, 6, 2)),
    # bending up: the line, d = 3
    ([(0, 1.0), (2, 0.5), (4, 0.3)], 2, 40, (False, 5, 1)),
    # d = 1 to the last digit as the two failures give it: the next step (the zero of the
    # fitted line's coefficients rounds to just above 1, which would give step 5)
    ([(0, 1.4905952934441955), (3, 0.3726488233610489)], 2, 40, (True, 4, 2)),
])
def test_the_guess_halves_the_extrapolation_and_stops_within_two_steps(failed, jump, n, want):
    assert highest._next_step(failed, jump, n) == want


def _fake_continuations(monkeypatch, steps, ds, places_at, g_of):
    """A stand-in pack: a try at step k places every disk where k >= places_at, else fails
    at the first disk whose log radius ratio to the smallest is below g_of(k). Returns the
    steps tried, in order (a try from scratch as -k - 1), and the stand-in ``scratch``."""
    log_ratio = np.log(ds.radii / ds.radii[-1])
    seen = []

    def outcome(k):
        if k >= places_at:
            return None
        assert g_of(k) > 0, "a failure's g is positive"
        j = int(np.argmax(log_ratio < g_of(k)))
        return PackingFailed("stuck", placed=j, radius=0.0, positions=np.zeros((j, 2)))

    def fake_pack(radii, bc, rng, *, placed_positions, **options):
        k = min(range(len(steps)), key=lambda j: abs(steps[j] - np.pi * np.sum(radii**2)))
        seen.append(k)
        if (err := outcome(k)) is not None:
            raise err
        return None, None

    def scratch(k):
        seen.append(-k - 1)
        return outcome(k)

    monkeypatch.setattr(highest, "pack", fake_pack)
    return seen, scratch


@pytest.mark.parametrize("places_at, g_of, tried, guess, n", [
    # g falls linearly to 0 at step 21.5: half the way, then the guess 22, without a
    # continuation that places every disk
    (22, lambda k: 0.05 * (21.5 - k), [1, 5, 13, 17, 19, 20], 22, 30),
    # the same g but every disk fits from step 14 on: the try at 17 places them all and is
    # bisected back to the failure at 13
    (14, lambda k: 0.05 * (21.5 - k), [1, 5, 13, 17, 15, 14], 14, 30),
    # every disk fits from step 2 on: the try at 5 is bisected back to the failure at 1
    (2, lambda k: 0.05 * (21.5 - k), [1, 5, 3, 2], 2, 30),
    # g does not fall (a flat stand-in): 4 x the jump each time, to the last step
    (99, lambda k: 1.0, [1, 5, 21, 29], 29, 30),
    # two steps only: the one below step 0, though it fails too
    (99, lambda k: 1.0, [1], 1, 2),
    # g bending down from 1.69 at step 1: the line puts the try at step 5 at g 0.85, 3.5 x
    # the disks placed (more than SCRATCH_PAST): it is made from scratch (-6), and the next
    # one (at 1.6 x) is continued from where it failed
    (9, lambda k: 1.9 - 0.2 * k - 0.01 * k * k, [1, -6, 6], 8, 30),
    # the same, but the one from scratch at step 5 places every disk: bisected back by
    # continuations from the failure at step 1
    (5, lambda k: 1.9 - 0.2 * k - 0.01 * k * k, [1, -6, 3, 4], 5, 30),
])
def test_the_continued_guess(monkeypatch, places_at, g_of, tried, guess, n):
    ds = power_law_disks(1.5, 20000, 0.9, m=1)
    steps = [0.9 - 0.01 * k for k in range(n)]
    seen, scratch = _fake_continuations(monkeypatch, steps, ds, places_at, g_of)
    log_ratio = np.log(ds.radii / ds.radii[-1])
    first = int(np.argmax(log_ratio < g_of(0)))
    failure = PackingFailed("stuck", placed=first, radius=0.0, positions=np.zeros((first, 2)))
    got = highest._continued_step(ds, "zero", steps, failure, _rng(0), {}, scratch)
    assert seen == tried and got == guess


def test_a_step_tried_from_scratch_by_the_guess_is_not_packed_again(monkeypatch):
    # the stand-in places every disk from step 6 on, from scratch or continued; the guess
    # tries step 5 from scratch (a failure) and continues at 6 (a success); the search then
    # needs steps 6 and 5 from scratch, and packs only 6
    ds = power_law_disks(1.5, 20000, 0.9, m=1)
    steps = highest.phi_steps(0.9, 0.01)
    seen, scratch = _fake_continuations(monkeypatch, steps, ds, 6,
                                        lambda k: 1.9 - 0.2 * k - 0.01 * k * k)
    continued = highest.pack

    def fake_pack(radii, bc, rng, *, placed_positions=None, **options):
        if placed_positions is not None:
            return continued(radii, bc, rng, placed_positions=placed_positions, **options)
        k = min(range(len(steps)), key=lambda j: abs(steps[j] - np.pi * np.sum(radii**2)))
        if (err := scratch(k)) is not None:
            raise err
        return SimpleNamespace(attrs={}, phi=steps[k]), SimpleNamespace(
            wall_seconds=0.0, triangulations=0, triangulation_seconds=0.0, attempts=0)

    monkeypatch.setattr(highest, "pack", fake_pack)
    got = highest.pack_power_law(ds, "zero", lambda: _rng(0), policy="highest",
                                 phi_step=0.01)
    assert got.phi == steps[6]
    assert seen == [-1, 1, -6, 6, -7]


def test_phi_steps_are_the_rounded_decrements():
    assert highest.phi_steps(0.955, 0.005)[:9] == [0.955, 0.95, 0.945, 0.94, 0.935, 0.93, 0.925,
                                              0.92, 0.915]
    steps = highest.phi_steps(0.05, 0.02)
    assert steps == [0.05, 0.03, 0.01]
