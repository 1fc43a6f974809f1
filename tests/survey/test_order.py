"""Each participant's seeded order and side swaps."""

from __future__ import annotations

from idfra.survey.order import participant_order


def test_order_is_a_seeded_permutation(pair_set):
    first = participant_order(pair_set.pairs, 7, swap=True)
    again = participant_order(pair_set.pairs, 7, swap=True)
    other = [participant_order(pair_set.pairs, s, swap=True) for s in range(8, 20)]
    ids = [s.pair.id for s in first]
    assert ids == [s.pair.id for s in again] and sorted(ids) == sorted(p.id for p in pair_set.pairs)
    assert any([s.pair.id for s in o] != ids for o in other)
    kept = participant_order(pair_set.pairs, 7, swap=False)
    assert not any(s.swapped for s in kept)
    assert all(s.left_key == s.pair.left.key for s in kept)


def test_a_swapped_pair_shows_the_other_method_on_the_left(pair_set):
    order = participant_order(pair_set.pairs, 3, swap=True)
    for showing in order:
        pair = showing.pair
        if showing.swapped:
            assert (showing.left_method, showing.right_method) == (
                pair.right_method,
                pair.left_method,
            )
            assert showing.left_key == pair.right.key
        else:
            assert (showing.left_method, showing.right_method) == (
                pair.left_method,
                pair.right_method,
            )
        assert showing.method_of("left") == showing.left_method
        assert showing.method_of("right") == showing.right_method


def test_the_order_and_the_coin_flips_are_the_seed_s_own(pair_set):
    import numpy as np

    rng = np.random.default_rng(11)
    permutation = rng.permutation(6)
    flips = rng.random(6) < 0.5
    order = participant_order(pair_set.pairs, 11, swap=True)
    assert [s.pair.id for s in order] == [pair_set.pairs[int(i)].id for i in permutation]
    assert [s.swapped for s in order] == [bool(f) for f in flips]
    assert {s.swapped for s in order} == {True, False}


def test_each_side_shows_its_own_method_and_image_both_ways(pair_set):
    from idfra.survey.order import Showing

    pair = pair_set.pairs[0]
    plain, mirrored = Showing(pair, swapped=False), Showing(pair, swapped=True)
    assert (plain.left_method, plain.right_method) == (pair.left_method, pair.right_method)
    assert (plain.left_key, plain.right_key) == (pair.left.key, pair.right.key)
    assert (mirrored.left_method, mirrored.right_method) == (pair.right_method, pair.left_method)
    assert (mirrored.left_key, mirrored.right_key) == (pair.right.key, pair.left.key)
    assert [mirrored.method_of("left"), mirrored.method_of("right")] == [
        pair.right_method,
        pair.left_method,
    ]
    assert plain.method_of("right") == pair.right_method != pair.left_method
