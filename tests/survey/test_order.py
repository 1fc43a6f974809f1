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
