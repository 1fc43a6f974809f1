"""`idfra.lp.minimise`: HiGHS through scipy's binding, without linprog's front end."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.sparse import csc_matrix

from idfra.errors import SimulationError
from idfra.lp import minimise


def test_the_optimum_is_linprogs_with_bounds_and_free_columns():
    # min x0 + 2 x1 - x2, x0 + x1 + x2 = 4, x0 - x2 = 1, 0 <= x0 <= 3, x1 >= 0, x2 in [0, inf)
    cost = np.array([1.0, 2.0, -1.0])
    a_eq = csc_matrix(np.array([[1.0, 1.0, 1.0], [1.0, 0.0, -1.0]]))
    b_eq = np.array([4.0, 1.0])
    lower = np.array([0.0, 0.0, 0.0])
    upper = np.array([3.0, np.inf, np.inf])
    x = minimise(cost, a_eq, b_eq, lower, upper, what="test")
    reference = linprog(cost, A_eq=a_eq, b_eq=b_eq, bounds=list(zip(lower, upper, strict=True)))
    assert reference.status == 0
    np.testing.assert_allclose(x, reference.x, atol=1e-9)
    np.testing.assert_allclose(x, [2.5, 0.0, 1.5], atol=1e-9)  # x0 at x2 + 1, x1 unused


def test_an_upper_bound_holds():
    # min -x0 - x1, x0 + x1 = 10: any split; with x0 <= 2 and x1 <= 8 only (2, 8) is left
    x = minimise(
        np.array([-1.0, -1.0]), csc_matrix(np.array([[1.0, 1.0]])), np.array([10.0]),
        np.array([0.0, 0.0]), np.array([2.0, 8.0]), what="test",
    )  # fmt: skip
    np.testing.assert_allclose(x, [2.0, 8.0], atol=1e-9)


def test_an_lp_without_an_optimum_names_itself():
    # x0 = 5 with 0 <= x0 <= 1: infeasible
    with pytest.raises(SimulationError, match=r"^the contact LP could not be solved: "):
        minimise(
            np.array([1.0]), csc_matrix(np.array([[1.0]])), np.array([5.0]),
            np.array([0.0]), np.array([1.0]), what="contact",
        )  # fmt: skip


def test_an_lp_that_does_not_fit_together_is_refused_naming_itself():
    # one cost for two columns: HiGHS refuses the model before solving it
    with pytest.raises(SimulationError, match=r"^the short LP could not be set up$"):
        minimise(
            np.array([1.0]), csc_matrix(np.array([[1.0, 1.0]])), np.array([1.0]),
            np.zeros(2), np.full(2, np.inf), what="short",
        )  # fmt: skip


def test_integer_arrays_are_taken_as_numbers_and_the_solver_prints_nothing(capfd):
    # min x0 + 2 x1, x0 + x1 = 3, 0 <= x <= 5: all on the cheaper column
    x = minimise(
        np.array([1, 2]), csc_matrix(np.array([[1, 1]])), np.array([3]),
        np.array([0, 0]), np.array([5, 5]), what="test",
    )  # fmt: skip
    np.testing.assert_allclose(x, [3.0, 0.0], atol=1e-9)
    out, err = capfd.readouterr()
    assert out == "" and err == ""
