"""The recognition test against a real local Chat Completions server (tests/fake_openai_server)."""

from __future__ import annotations

import json
from pathlib import Path

from idfra.evaluation.distractors import normalise, related
from idfra.evaluation.recognition import recognise
from idfra.llm import LLMClient
from tests.cli_runner import idfra, idfra_in_process
from tests.evaluation.helpers import one_error_line, ranking_with, shown_names, write_png, write_run
from tests.fake_openai_server import image_urls, last_user_text


def _client(server, tmp_path: Path | None = None) -> LLMClient:
    return LLMClient(base_url=server.url, api_key="sk-test", run_dir=tmp_path, max_retries=0)


def test_request_carries_the_png_and_the_target_once_among_distractors(fake_openai, tmp_path):
    image = write_png(tmp_path / "giraffe.png")
    fake_openai.default = ranking_with("giraffe", 1)
    with _client(fake_openai) as client:
        result = recognise(client, image, "giraffe", distractors=9, trials=3, seed=1)
    assert len(fake_openai.requests) == 3
    for request in fake_openai.requests:
        assert request["temperature"] == 0
        [url] = image_urls(request)
        assert url.startswith("data:image/png;base64,")
        names = shown_names(request)
        assert len(names) == 10
        assert [n for n in names if normalise(n) == "giraffe"] == ["giraffe"]
        assert not any(related(n, "giraffe") for n in names if n != "giraffe")
    assert result.top1_rate == 1.0 and result.mean_rank == 1.0


def test_same_seed_sends_the_same_lists(fake_openai, tmp_path):
    image = write_png(tmp_path / "a.png")
    fake_openai.default = ranking_with("house", 2)
    with _client(fake_openai) as client:
        for seed in (3, 3, 4):
            recognise(client, image, "house", distractors=5, trials=2, seed=seed)
    lists = [shown_names(r) for r in fake_openai.requests]
    assert lists[0:2] == lists[2:4]
    assert lists[0:2] != lists[4:6]


def test_a_ranking_that_is_no_permutation_is_asked_again(fake_openai, tmp_path):
    image = write_png(tmp_path / "a.png")

    def broken(request):
        names = shown_names(request)
        return json.dumps({"ranking": [names[0], names[0], *names[2:]]})

    fake_openai.push(broken, ranking_with("giraffe", 2))
    with _client(fake_openai) as client:
        result = recognise(client, image, "giraffe", distractors=4, trials=1)
    assert len(fake_openai.requests) == 2
    reask = last_user_text(fake_openai.requests[1])
    assert "more than once" in reask and "left out" in reask
    assert result.trials[0].target_rank == 2 and result.failed_trials == 0


def test_top1_rate_and_mean_rank_over_the_trials(fake_openai, tmp_path):
    image = write_png(tmp_path / "a.png")
    fake_openai.push(*(ranking_with("piano", rank) for rank in (1, 3, 1, 2)))
    with _client(fake_openai) as client:
        result = recognise(client, image, "piano", distractors=9, trials=4)
    assert [t.target_rank for t in result.trials] == [1, 3, 1, 2]
    assert result.top1_rate == 0.5
    assert result.mean_rank == 1.75
    assert result.relative_rank == 0.175
    assert all(t.ranking[t.target_rank - 1] == "piano" for t in result.trials)


def test_cli_ranks_a_run_directory_selected_render_and_keeps_transcripts(fake_openai, tmp_path):
    run = write_run(tmp_path / "run")
    fake_openai.default = ranking_with("giraffe", 1)
    out = tmp_path / "eval"
    done = idfra_in_process(
        "evaluate", "recognition", str(run), "--trials", "2", "--distractors", "4",
        "--base-url", fake_openai.url, "--out", str(out), "--json",
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    [image] = json.loads(done.stdout)["images"]
    assert image["image"].endswith("iterations/00/render.png")
    assert image["target"] == "giraffe"  # the run's own
    assert image["top1_rate"] == 1.0 and len(image["trials"]) == 2
    assert (out / "llm" / "calls.jsonl").is_file()


def test_without_key_or_base_url_exit_2_says_how_to_configure(tmp_path):
    image = write_png(tmp_path / "a.png")
    line = one_error_line(idfra("evaluate", "recognition", str(image), "--target", "giraffe"))
    assert "OPENAI_API_KEY" in line and "--base-url" in line


def test_bad_inputs_exit_2_with_one_line(tmp_path):
    image = write_png(tmp_path / "a.png")
    env = {"OPENAI_BASE_URL": "http://127.0.0.1:9/v1"}
    assert "no such image" in one_error_line(
        idfra_in_process(
            "evaluate", "recognition", str(tmp_path / "nope.png"), "--target", "x", env=env
        )
    )
    assert "--target" in one_error_line(
        idfra_in_process("evaluate", "recognition", str(image), env=env)
    )
    assert "--distractors" in one_error_line(
        idfra_in_process(
            "evaluate", "recognition", str(image), "-t", "giraffe", "-k", "500", env=env
        )
    )


def test_trials_without_a_valid_ranking_do_not_count_towards_the_rates(fake_openai, tmp_path):
    image = write_png(tmp_path / "a.png")
    never_valid = ["no idea"] * 3  # the answer and its two re-asks
    fake_openai.push(ranking_with("piano", 1), *never_valid, ranking_with("piano", 3))
    with _client(fake_openai) as client:
        result = recognise(client, image, "piano", distractors=4, trials=3)
    assert [t.target_rank for t in result.trials] == [1, None, 3]
    assert result.trials[1].ranking is None and "no valid answer" in result.trials[1].error
    assert result.failed_trials == 1
    assert result.top1_rate == 0.5  # one of the two valid trials, not one of three
    assert result.mean_rank == 2.0
    assert result.relative_rank == 0.4


def test_the_target_is_shown_at_varying_places_in_the_list(fake_openai, tmp_path):
    image = write_png(tmp_path / "a.png")
    fake_openai.default = ranking_with("giraffe", 1)
    with _client(fake_openai) as client:
        recognise(client, image, "giraffe", distractors=4, trials=12, seed=0)
    places = {shown_names(r).index("giraffe") for r in fake_openai.requests}
    assert len(places) >= 3  # a list that always opens (or ends) with the answer gives it away


def test_rates_are_rounded_and_none_without_a_valid_trial(fake_openai, tmp_path):
    from idfra.evaluation.recognition import Trial, summarise

    image = tmp_path / "a.png"
    trials = [Trial(trial=i, candidates=[], ranking=None, target_rank=r) for i, r in
              enumerate([1, 2, 2])]  # fmt: skip
    result = summarise(image, "piano", 4, trials, source="run-dir")
    assert (result.top1_rate, result.mean_rank, result.relative_rank) == (0.3333, 1.6667, 0.3333)
    assert result.source == "run-dir" and result.image == str(image)
    assert summarise(image, "piano", 4, trials).source == str(image)
    failed = [Trial(trial=0, candidates=[], ranking=None, target_rank=None, error="no")]
    none = summarise(image, "piano", 4, failed)
    assert (none.top1_rate, none.mean_rank, none.relative_rank) == (None, None, None)
    assert none.failed_trials == 1


def test_a_run_directory_passes_its_path_as_the_source(fake_openai, tmp_path):
    image = write_png(tmp_path / "a.png")
    fake_openai.default = ranking_with("giraffe", 1)
    with _client(fake_openai) as client:
        result = recognise(client, image, "giraffe", distractors=2, trials=1, source="run")
    assert result.source == "run"
