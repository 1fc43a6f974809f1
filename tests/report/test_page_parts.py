"""The pieces a report page is made of, as a person reads them: money, times, table cells,
the experiment's header facts and targets, Fig. 5's table, the bracket's columns and the
page's Content-Security-Policy."""

from __future__ import annotations

import base64
import hashlib
import html
import re

import pytest

from idfra.experiment.record import TaskRecord
from idfra.experiment.store import Fig5Summary, ResultsSummary
from idfra.report.experiment import _facts, _fig5_table, method_name, target_names
from idfra.report.pages import _cell, content_security_policy, render_page, source_hash
from idfra.report.run import _feedback_texts, bracket_table, money, seconds_text


def record(target: str, method: str = "idfra") -> TaskRecord:
    return TaskRecord(method=method, target=target, blocks="b", run=0, seed=0, run_dir="r")


def test_money_and_seconds_are_rounded_or_a_dash():
    assert [money(None), money(0), money(0.123456), money("2")] == [
        "-", "$0.0000", "$0.1235", "$2.0000",
    ]  # fmt: skip
    assert [seconds_text(None), seconds_text(0.0), seconds_text(12.345)] == ["-", "0.0 s", "12.3 s"]


@pytest.mark.parametrize(
    ("value", "text"),
    [(False, "no"), (3, "3"), (12345.678, "1.235e+04"), ("text", "text"),
     ([0.5, True, "x"], "0.5, yes, x"), ([{"a": "é"}], '[{"a": "é"}]'), ([], "")],
)  # fmt: skip
def test_more_cells_read_as_a_person_would(value, text: str):
    assert _cell(value) == text


def test_the_policy_names_each_script_and_the_stylesheet_by_its_hash():
    def digest(text: str) -> str:
        sha = base64.b64encode(hashlib.sha256(text.encode("utf-8")).digest()).decode("ascii")
        return f"'sha256-{sha}'"

    assert source_hash("") == "'sha256-47DEQpj8HBSa+/TImW+5JCeuQeRkm5NMpJWZG3hSuFU='"
    assert content_security_policy(("a()", "b()"), "p{}") == (
        "default-src 'none'; img-src data: file: 'self'; "
        f"script-src {digest('a()')} {digest('b()')}; style-src {digest('p{}')}; "
        "base-uri 'none'; form-action 'none'"
    )
    assert content_security_policy((), "é") == (
        "default-src 'none'; img-src data: file: 'self'; "
        f"script-src 'none'; style-src {digest('é')}; base-uri 'none'; form-action 'none'"
    )


def test_a_page_gets_the_viewer_scripts_only_when_it_has_scenes():
    from idfra.report.experiment import ExperimentPage

    def page(scenes: list) -> ExperimentPage:
        built = ExperimentPage("experiment", "Experiment: t", [], [], [], None, None, {}, {})
        built.scenes = scenes  # type: ignore[attr-defined]
        return built

    bare = html.unescape(render_page("experiment.html.j2", page([])))
    assert "script-src 'none';" in bare and "<script>" not in bare
    with_scenes = html.unescape(
        render_page("experiment.html.j2", page([{"label": "x", "blocks": []}]))
    )
    assert "script-src 'none';" not in with_scenes
    assert with_scenes.count("script-src 'sha256-") == 1
    assert re.search(r"on \d{4}-\d\d-\d\d \d\d:\d\d UTC\.</footer>", bare)


def test_methods_are_named_as_in_the_paper():
    assert [method_name(m) for m in ("idfra", "bloxnet", "other")] == [
        "IDfRA", "Blox-Net", "other",
    ]  # fmt: skip


def test_targets_come_in_spec_order_then_the_tasks_own_once_each():
    spec = {"targets": ["house", {"target": "giraffe"}, "house", {"name": "x"}, 3]}
    records = [record("shark"), record("giraffe"), record("shark"), record("tree")]
    assert target_names(spec, records) == ["house", "giraffe", "shark", "tree"]
    assert target_names({"targets": "paper"}, [record("tree")]) == ["tree"]
    assert target_names({}, []) == []


def test_the_header_facts_name_runs_seed_agent_and_only_an_llm_s_model():
    spec = {"runs": 3, "seed": "7", "agent": "llm", "model": "gpt-x", "name": "n"}
    assert _facts(spec, ["giraffe", "house"], ["idfra", "bloxnet"]) == [
        ("targets", "giraffe, house"),
        ("methods", "IDfRA, Blox-Net"),
        ("runs", "3"),
        ("seed", "7"),
        ("agent", "llm"),
        ("model", "gpt-x"),
    ]
    offline = {"runs": True, "seed": 1.5, "agent": "offline", "model": "gpt-x"}
    assert _facts(offline, ["t"], ["idfra"]) == [
        ("targets", "t"),
        ("methods", "IDfRA"),
        ("agent", "offline"),
    ]
    assert _facts({"agent": "llm", "model": 5}, [], [])[-1] == ("agent", "llm")


def test_fig5_s_table_has_three_places_and_a_dash_for_a_missing_value():
    summary = ResultsSummary(fig5=Fig5Summary(iterations=[0, 1, 2], mean=[0.5, None, 0.12345],
                                              std=[0.0, 0.25, None]))  # fmt: skip
    table = _fig5_table(summary)
    assert table is not None
    assert table.header == ["iteration", "mean", "std"]
    assert table.rows == [["0", "0.500", "0.000"], ["1", "-", "0.250"], ["2", "0.123", "-"]]
    uneven = ResultsSummary(fig5=Fig5Summary(iterations=[0, 1, 2], mean=[0.5, 0.25], std=[0.1]))
    table = _fig5_table(uneven)
    assert table is not None and table.rows == [["0", "0.500", "0.100"]]  # the shortest list
    assert _fig5_table(ResultsSummary()) is None
    assert _fig5_table(None) is None


def test_the_bracket_s_columns_are_every_key_in_order_of_first_appearance():
    rows = [{"a": 1, "winner": 2}, {"b": 3, "a": 4}, {"winner": 5, "c": 6}]
    assert bracket_table(rows) == (["a", "winner", "b", "c"], rows)
    assert bracket_table([]) == ([], [])


def test_feedback_texts_are_labelled_in_order_and_empty_ones_left_out():
    feedback = {"missing_block_impact": "none", "resemblance": "a giraffe",
                "unavailable_blocks": "", "other": "x"}  # fmt: skip
    assert _feedback_texts(feedback) == [
        ("Resemblance", "a giraffe"),
        ("Impact of missing blocks", "none"),
    ]
    assert _feedback_texts({"unavailable_blocks": ["a", "b"]}) == [
        ("Unavailable blocks", "['a', 'b']")
    ]
    assert _feedback_texts(None) == [] and _feedback_texts({}) == []
