"""What an experiment's report page holds, read from a tiny hand-made experiment (no
simulator): title, facts, results tables, Fig. 5, the gallery, the tasks and what is missing."""

from __future__ import annotations

import json
from pathlib import Path

from idfra.experiment.store import ExperimentStore
from idfra.report.experiment import TASK_COLUMNS, experiment_page, result_blocks
from idfra.report.files import ImageSources
from tests.report.tiny import TARGETS, tiny_experiment


def page_of(root: Path):
    store = ExperimentStore(root)
    return experiment_page(store, ImageSources(store.files, root / "report.html", inline=False))


def test_the_page_names_the_experiment_its_facts_results_and_figure(tmp_path: Path):
    page = page_of(tiny_experiment(tmp_path / "exp", agent="llm"))
    assert (page.kind, page.title) == ("experiment", "Experiment: tiny")
    assert page.facts == [
        ("targets", "giraffe, zebra"),
        ("methods", "IDfRA, Blox-Net"),
        ("runs", "1"),
        ("seed", "0"),
        ("agent", "llm"),
        ("model", "gpt-4o"),
    ]
    (heading, table) = page.table1
    assert heading.text == "Table I" and table.table is not None
    assert table.table.rows == [["5", "idfra", "40.00%"]]
    assert page.table2[1].table is not None and page.table2[1].table.strong == {(1, 1)}
    assert page.fig5 == "results/fig5.png"
    assert page.fig5_table is not None and page.fig5_table.rows == [["1", "0.500", "0.000"]]
    assert page.counts == {} and page.cost_usd == {}  # the summary has neither
    assert page.methods == ["idfra", "bloxnet"] and page.missing == []
    assert page.task_columns == TASK_COLUMNS


def test_the_gallery_has_each_target_s_run_with_both_methods_renders(tmp_path: Path):
    page = page_of(tiny_experiment(tmp_path / "exp"))
    assert [g.target for g in page.gallery] == list(TARGETS)
    for gallery in page.gallery:
        (row,) = gallery.rows
        assert row.run == 0
        assert [(c.method, c.run, c.render) for c in row.cells] == [
            (m, 0, f"results/renders/{m}/{gallery.target}/0.png") for m in ("idfra", "bloxnet")
        ]
        assert [c.task.fields["method"] for c in row.cells if c.task] == ["idfra", "bloxnet"]


def test_each_task_keeps_its_fields_and_run_directory(tmp_path: Path):
    root = tiny_experiment(tmp_path / "exp")
    page = page_of(root)
    assert [(t.fields["method"], t.fields["target"]) for t in page.tasks] == [
        ("idfra", "giraffe"), ("bloxnet", "giraffe"), ("idfra", "zebra"), ("bloxnet", "zebra"),
    ]  # fmt: skip
    first = page.tasks[0]
    assert first.fields == {"method": "idfra", "target": "giraffe", "run": 0, "seed": 0,
                            "status": "completed", "seconds": 1.0, "cost_usd": 0.0}  # fmt: skip
    assert first.run_dir == root / "runs/idfra/giraffe/0"
    assert (first.error, first.report_href) == (None, None)


def test_what_is_missing_is_named_and_counts_come_from_the_record(tmp_path: Path):
    root = tiny_experiment(tmp_path / "exp")
    for name in ("table1.md", "fig5.png", "summary.json"):
        (root / "results" / name).unlink()
    record = json.loads((root / "experiment.json").read_text())
    record["tasks"][1]["status"] = "failed"
    record["tasks"][1]["error"] = "it broke"
    del record["spec"]["name"]
    (root / "experiment.json").write_text(json.dumps(record))
    page = page_of(root)
    assert page.missing == ["results/table1.md or table1.csv", "results/fig5.png",
                            "results/summary.json"]  # fmt: skip
    assert page.counts == {"total": 4, "completed": 3, "failed": 1}
    assert page.tasks[1].error == "it broke"
    assert page.title == "Experiment: exp"
    assert (page.table1, page.fig5, page.fig5_table) == ([], None, None)


def test_a_results_table_falls_back_to_its_csv(tmp_path: Path):
    root = tiny_experiment(tmp_path / "exp")
    (root / "results" / "table1.md").unlink()
    (root / "results" / "table1.csv").write_text("N,Method\n5,idfra\n10,bloxnet\n")
    (block,) = result_blocks(ExperimentStore(root), "table1")
    assert block.kind == "table" and block.table is not None
    assert block.table.header == ["N", "Method"]
    assert block.table.rows == [["5", "idfra"], ["10", "bloxnet"]]
    assert page_of(root).missing == []
