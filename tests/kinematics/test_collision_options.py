# SPDX-License-Identifier: GPL-3.0-or-later
"""collision_check's options only_links and terminate_on_first, against the full check.

The full check (no options) is verified against a brute-force oracle in test_collision.py;
here each option is compared with it on the same physical models (the paper's Bennett and
Eq. 4 6R, default and seeded random connection points, and a permanent contact found by the
sweep): only_links gives exactly the link-link contacts of the full check, terminate_on_first
one contact of the full check (the first in its documented order), and a collision-free
model gives [] with either option.  Curve parameters t as in DESIGN.md (t = inf: home).
"""

import math

import numpy as np
import pytest

import kinematics.collision as collision
from kinematics import physical
from kinematics.collision import collision_check
from kin_support import eq4_mechanism, feet_of_common_normal, fresh_mechanism


def seg_index(seg):
    """Position of a (kind, index) segment in segment order: joint 0, link 0, joint 1, ..."""
    kind, index = seg
    return 2 * index + (kind == "link")


def pair_key(rec):
    return tuple(sorted(seg_index(s) for s in rec["segments"]))


def is_link_link(rec):
    return all(kind == "link" for kind, _ in rec["segments"])


def same_record(a, b):
    return (a["segments"] == b["segments"] and a["t"] == b["t"]
            and a.get("interval") == b.get("interval")
            and np.allclose(a["point"], b["point"], rtol=0, atol=1e-12))


def check(m, **options):
    return collision_check(m, m.connection_points, records=True, **options)


def documented_first(full):
    """The contact terminate_on_first must report, from the full check's records: the first
    colliding pair in segment order, pairs found by the sweep (records with an interval)
    last; of its contacts the one of smallest t (t = inf last)."""
    if not full:
        return None
    pair = min({(("interval" in r),) + pair_key(r) for r in full})
    mine = [r for r in full if (("interval" in r),) + pair_key(r) == pair]
    return min(mine, key=lambda r: r["t"])


@pytest.fixture(scope="module")
def eq4():
    return eq4_mechanism()


def zero_length_joint(m, cp=None):
    """m with connection points cp (default: its own), but links 0 and 1 attached at one
    point of axis 1: a permanent contact, found by the sweep."""
    axes = m.joint_axes()
    g = axes[:, :3]
    f0, f1 = feet_of_common_normal(axes, np.roll(axes, -1, axis=0))
    if cp is None:
        cp = m.connection_points
        cp[1, 0] = 0.01
    else:
        cp = np.array(cp, dtype=float)
    cp[0, 1] = cp[1, 0] + (f0[1] - f1[0]) @ g[1]
    m.set_connection_points(cp)
    return m


def random_cp(m, seed):
    size = physical.mechanism_size(m.joint_axes())
    return np.random.default_rng(seed).uniform(-1.5, 1.5, size=(m.num_joints, 2)) * size


def only_a_swept_contact(bennett):
    """A Bennett model whose only contact is the permanent one of zero_length_joint: the
    first seed of random connection points that gives it."""
    for seed in range(200):
        m = zero_length_joint(fresh_mechanism(bennett), random_cp(bennett, seed))
        full = check(m)
        if len(full) == 1 and "interval" in full[0]:
            return m, full
    pytest.fail("no Bennett model with only a swept contact among 200 seeds")


def models(base, seeds):
    """The default model, then one with seeded random connection points per seed."""
    yield fresh_mechanism(base)
    for seed in seeds:
        m = fresh_mechanism(base)
        m.set_connection_points(random_cp(m, seed))
        yield m


@pytest.fixture(scope="module")
def cases(bennett, eq4):
    """(mechanism, full-check records) of every model compared here."""
    mechanisms = [*models(bennett, range(10)), *models(eq4, range(10)),
                  zero_length_joint(fresh_mechanism(bennett)),
                  zero_length_joint(fresh_mechanism(eq4)), only_a_swept_contact(bennett)[0]]
    return [(m, check(m)) for m in mechanisms]


def test_the_cases_have_collisions_of_every_kind(cases):
    """Not vacuous: link-link and joint contacts, and a swept permanent contact, occur."""
    records = [r for _, full in cases for r in full]
    assert sum(len(full) > 0 for _, full in cases) >= 15
    assert any(is_link_link(r) for r in records)
    assert any(not is_link_link(r) for r in records)
    assert any("interval" in r for r in records)


def test_only_links_gives_the_link_link_part_of_the_full_check(cases):
    for m, full in cases:
        links = check(m, only_links=True)
        expected = [r for r in full if is_link_link(r)]
        assert len(links) == len(expected)
        assert all(same_record(a, b) for a, b in zip(links, expected))
        ts = collision_check(m, m.connection_points, only_links=True)
        assert set(ts) <= set(collision_check(m, m.connection_points))


def test_only_links_leaves_out_joint_contacts(eq4):
    """Eq. 4's default model: joint segment 2 meets link 4, which only_links does not see."""
    m = fresh_mechanism(eq4)
    full = check(m)
    joint = [r for r in full if not is_link_link(r)]
    assert joint
    links = check(m, only_links=True)
    assert len(links) < len(full)
    assert not any(pair_key(r) == pair_key(j) for r in links for j in joint)


def test_only_links_is_no_certificate(bennett):
    """A model whose links never meet but whose joints hit links: only_links finds nothing,
    the full check finds those contacts (the first such seed of random connection points)."""
    for seed in range(100):
        m = fresh_mechanism(bennett)
        m.set_connection_points(random_cp(m, seed))
        full = check(m)
        if full and not any(is_link_link(r) for r in full):
            break
    else:
        pytest.fail("no Bennett model with only joint contacts among 100 seeds")
    assert check(m, only_links=True) == []
    assert collision_check(m, m.connection_points, only_links=True) == []


def test_terminate_on_first_gives_one_contact_of_the_full_check(cases):
    for m, full in cases:
        first = check(m, terminate_on_first=True)
        if not full:
            assert first == []
            continue
        assert len(first) == 1
        assert any(same_record(first[0], r) for r in full)
        assert same_record(first[0], documented_first(full))
        assert collision_check(m, m.connection_points, terminate_on_first=True) == [first[0]["t"]]


def test_terminate_on_first_decides_vanishing_conditions_as_the_full_check(eq4, monkeypatch):
    """terminate_on_first sees all conditions only at the end, so it leaves a pair whose
    condition is small but not surely vanishing to the end.  With a coarse VANISHING_RTOL
    such pairs occur, and the result must still be one of the full check's."""
    monkeypatch.setattr(collision, "VANISHING_RTOL", 0.1)
    unsure = 0
    for m in models(eq4, range(4)):
        segs = collision._segments_by_carrier(m, m.connection_points)
        pairs = collision._segment_pairs(segs, False)
        geometry = collision._pair_geometry(m, segs, pairs)
        bound = collision._condition_bound(geometry)
        conditions = collision._pair_conditions(geometry, slice(None), False)
        scale = np.abs(conditions).max(axis=1)
        # the largest coefficient known when a pair is decided: its batch's or all pairs'
        seen = np.where(np.arange(len(pairs)) < collision.FIRST_CONTACT_BATCH,
                        scale[:collision.FIRST_CONTACT_BATCH].max(), scale.max())
        unsure += int(np.sum((scale > 0.1 * seen) & (scale <= 0.1 * bound)))
        assert bound >= np.abs(conditions).max()
        full = check(m)
        first = check(m, terminate_on_first=True)
        assert len(first) == (1 if full else 0)
        assert all(any(same_record(f, r) for r in full) for f in first)
    assert unsure > 0


def test_both_options_together(cases):
    for m, full in cases:
        links = [r for r in full if is_link_link(r)]
        both = check(m, only_links=True, terminate_on_first=True)
        assert len(both) == (1 if links else 0)
        if links:
            assert same_record(both[0], documented_first(links))


def test_a_swept_contact_is_found_when_it_is_the_only_one(bennett):
    """Only a permanent contact and every other pair clear: terminate_on_first still finds
    it, after every pair found by its roots came out clear."""
    m, full = only_a_swept_contact(bennett)
    assert full[0]["segments"] == (("link", 0), ("link", 1))
    assert full[0]["interval"] == (-math.inf, math.inf)
    for options in ({"terminate_on_first": True}, {"only_links": True},
                    {"only_links": True, "terminate_on_first": True}):
        got = check(m, **options)
        assert len(got) == 1 and same_record(got[0], full[0])


def test_a_collision_free_design_gives_nothing_with_either_option(bennett):
    m = fresh_mechanism(bennett)
    for seed in range(400):
        m.set_connection_points(random_cp(m, seed))
        if collision_check(m, m.connection_points) == []:
            break
    else:
        pytest.fail("no collision-free Bennett model among 400 seeds")
    for options in ({"only_links": True}, {"terminate_on_first": True},
                    {"only_links": True, "terminate_on_first": True}):
        assert collision_check(m, m.connection_points, **options) == []
        assert collision_check(m, m.connection_points, records=True, **options) == []


def test_the_mechanism_method_passes_the_options_on(eq4):
    m = fresh_mechanism(eq4)
    for options in ({"only_links": True}, {"terminate_on_first": True}):
        assert m.collision_check(**options) == collision_check(m, m.connection_points,
                                                               **options)
