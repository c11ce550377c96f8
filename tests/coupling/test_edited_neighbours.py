"""The whole band's neighbour list kept through the exchange (``EDIT_NEIGHBOURS``)
against the same run searching afresh at every change."""

import numpy as np
import pytest

from coupling.layouts import oblique_channel


def test_edited_list_gives_the_searched_run_to_round_off():
    """The oblique channel (births, removals, merges, periodic wrap), 300 steps: the
    same particles at every step, positions and masses within 1e-13 of the run that
    searches after every change, with a fifth of its searches (19 against 93)."""
    edited, searched = oblique_channel(None, 20, (0.3, 0.5)), oblique_channel(None, 20, (0.3, 0.5))
    assert edited.sph.edit_rows
    searched.sph.edit_rows = False
    worst = 0.0
    for _ in range(300):
        dt = searched.stable_dt()
        assert edited.stable_dt() == pytest.approx(dt, rel=1e-12)
        edited.advance(dt)
        searched.advance(dt)
        a, b = edited.sph.particles, searched.sph.particles
        assert a.n == b.n and np.array_equal(a.gid[:a.n], b.gid[:b.n])
        worst = max(worst, float(np.abs(a.x[:a.n] - b.x[:b.n]).max()),
                    float(np.abs(a.m[:a.n] - b.m[:b.n]).max()))
    assert worst <= 1e-13
    for k in ("created", "removed", "merged", "merged_close"):
        assert edited.stats[k] == searched.stats[k]
    assert edited.stats["created"] > 40 and edited.stats["removed"] > 40
    assert edited.sph.nl.edits > 100
    assert 4 * edited.sph.nl.builds < searched.sph.nl.builds  # measured 19 against 93
