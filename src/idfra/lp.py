"""One linear program solved by HiGHS, the solver scipy ships, without ``linprog``'s overhead.

``scipy.optimize.linprog`` spends a Python loop per column on dual information these LPs never
read; with tens of thousands of columns that costs more than the solve. This calls the same
HiGHS build through scipy's binding (pinned with scipy in pyproject.toml) and returns only the
primal solution.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize._highspy import _core  # type: ignore[import-not-found]  # no stubs
from scipy.sparse import csc_matrix

from idfra.config import LP_TIME_LIMIT_S
from idfra.errors import SimulationError


def minimise(
    cost: np.ndarray,
    a_eq: csc_matrix,
    b_eq: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    *,
    what: str,
) -> np.ndarray:
    """argmin ``cost @ x`` subject to ``a_eq @ x = b_eq`` and ``lower <= x <= upper``.

    Args:
        what: the LP's name in the error raised when it has no optimum.
    """
    lp = _core.HighsLp()
    rows, columns = a_eq.shape
    lp.num_col_ = columns
    lp.num_row_ = rows
    lp.a_matrix_.num_col_ = columns
    lp.a_matrix_.num_row_ = rows
    lp.a_matrix_.format_ = _core.MatrixFormat.kColwise
    lp.col_cost_ = np.asarray(cost, dtype=float)
    lp.col_lower_ = np.asarray(lower, dtype=float)
    lp.col_upper_ = np.where(np.isinf(upper), _core.kHighsInf, upper).astype(float)
    lp.row_lower_ = np.asarray(b_eq, dtype=float)
    lp.row_upper_ = np.asarray(b_eq, dtype=float)
    lp.a_matrix_.start_ = a_eq.indptr
    lp.a_matrix_.index_ = a_eq.indices
    lp.a_matrix_.value_ = a_eq.data
    highs = _core._Highs()
    options = _core.HighsOptions()
    options.output_flag = False
    options.presolve = "off"  # costs more than it saves on problems this small
    options.time_limit = LP_TIME_LIMIT_S
    highs.passOptions(options)
    if highs.passModel(lp) == _core.HighsStatus.kError:
        raise SimulationError(f"the {what} LP could not be set up")
    highs.run()
    status = highs.getModelStatus()
    if status != _core.HighsModelStatus.kOptimal:
        raise SimulationError(
            f"the {what} LP could not be solved: {highs.modelStatusToString(status)}"
        )
    return np.asarray(highs.getSolution().col_value)
