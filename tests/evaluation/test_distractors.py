"""The distractor pool: big enough, and never a second right answer."""

from __future__ import annotations

import numpy as np
import pytest

from idfra.errors import InputError
from idfra.evaluation.distractors import all_names, distractor_pool, normalise, sample_candidates
from idfra.evaluation.recognition import trial_rng


def test_pool_has_sixty_distinct_names_at_least():
    names = all_names()
    assert len(names) >= 60
    assert len({normalise(n) for n in names}) == len(names)


@pytest.mark.parametrize("target", [*all_names(), "Couch", "GIRAFFE", "Hamburger", "tower"])
def test_target_is_shown_once_and_never_as_its_own_distractor(target: str):
    pool = distractor_pool(target)
    names = sample_candidates(target, len(pool), np.random.default_rng(0))
    assert [n for n in names if normalise(n) == normalise(target)] == [target]
    assert len(names) == len(set(names)) == len(pool) + 1


def test_synonyms_and_names_containing_the_target_are_left_out():
    assert "sofa" not in distractor_pool("couch")
    assert "Eiffel Tower" not in distractor_pool("tower")
    assert "table" not in distractor_pool("dining table set")
    assert "sailboat" not in distractor_pool("Ship")
    assert "giraffe" in distractor_pool("zebra")


def test_same_seed_repeats_the_sample_and_another_seed_changes_it():
    first = [sample_candidates("giraffe", 9, trial_rng(7, t)) for t in range(3)]
    again = [sample_candidates("giraffe", 9, trial_rng(7, t)) for t in range(3)]
    other = [sample_candidates("giraffe", 9, trial_rng(8, t)) for t in range(3)]
    assert first == again
    assert first != other
    assert first[0] != first[1]  # trials differ among themselves


def test_too_many_distractors_is_bad_input():
    with pytest.raises(InputError, match=r"--distractors must be 1\.\."):
        sample_candidates("giraffe", 1000, np.random.default_rng(0))


def test_the_target_lands_anywhere_in_the_list_and_the_distractors_vary():
    samples = [sample_candidates("giraffe", 4, trial_rng(0, t)) for t in range(60)]
    places = [names.index("giraffe") for names in samples]
    assert set(places) == {0, 1, 2, 3, 4}
    assert max(places.count(p) for p in range(5)) < 30  # no place is the usual one
    distractors = {name for names in samples for name in names if name != "giraffe"}
    assert len(distractors) > 20


def test_a_plural_is_the_same_object_but_short_words_keep_their_s():
    from idfra.evaluation.distractors import related

    assert related("Giraffes", "giraffe") and related("cats", "cat")
    assert not related("bus", "bu")  # three letters: no plural is taken off


def test_one_distractor_is_enough_and_none_is_bad_input():
    assert len(sample_candidates("giraffe", 1, np.random.default_rng(0))) == 2
    with pytest.raises(InputError, match=r"--distractors must be 1\.\."):
        sample_candidates("giraffe", 0, np.random.default_rng(0))
    with pytest.raises(InputError, match="--target is empty"):
        sample_candidates(" ?! ", 3, np.random.default_rng(0))
