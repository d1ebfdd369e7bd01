"""Calls from several threads, cached calls counted apart, and the terminal's fallback line."""

from __future__ import annotations

import threading
import time
from concurrent.futures import ThreadPoolExecutor

import pytest

from language.lm_fakes import free_port
from onsite.cli.render import fallback_lines
from onsite.knowledge_sets import paper_tables
from onsite.language import ChatModel, LocalModel, OpenAIModel, Reply, Request, ScriptedModel
from onsite.pipeline import run_simulated
from onsite.planning.planners.registry import make_planner
from onsite.scenario import load_scenario

HELLO = [{"role": "user", "content": "say hello"}]


class Probe(ChatModel):
    """A backend that notes how many calls are inside it at once."""

    def __init__(self) -> None:
        super().__init__("probe")
        self.inside = 0
        self.most = 0
        self._inside_lock = threading.Lock()

    def _complete(self, request: Request) -> Reply:
        with self._inside_lock:
            self.inside += 1
            self.most = max(self.most, self.inside)
        time.sleep(0.01)
        with self._inside_lock:
            self.inside -= 1
        return Reply(request.messages[0]["content"].upper(), 1, 1)


def test_backend_calls_from_several_threads_run_one_at_a_time() -> None:
    model = Probe()
    prompts = [[{"role": "user", "content": f"call {i}"}] for i in range(16)]
    with ThreadPoolExecutor(8) as pool:
        texts = list(pool.map(lambda m: model.complete(m).text, prompts))
    assert texts == [f"CALL {i}" for i in range(16)]
    assert model.most == 1 and model.usage.calls == 16 and model.usage.prompt_tokens == 16


@pytest.mark.slow
def test_the_local_model_gives_the_same_answers_from_threads(local_model: LocalModel) -> None:
    prompts = [[{"role": "user", "content": f"Name a fruit that is {c}."}]
               for c in ("red", "yellow", "green", "orange")]
    alone = [local_model.complete(p, max_tokens=8).text for p in prompts]
    scores = local_model.score(HELLO, [" hi", " bye"])
    with ThreadPoolExecutor(4) as pool:
        together = list(pool.map(lambda p: local_model.complete(p, max_tokens=8).text, prompts))
        scored = list(pool.map(lambda _: local_model.score(HELLO, [" hi", " bye"]), range(4)))
    assert together == alone and all(s == pytest.approx(scores) for s in scored)


def test_cached_calls_are_counted_apart_and_cost_no_tokens() -> None:
    ScriptedModel(["one"], cache=True).complete(HELLO)
    model = ScriptedModel(["two", "three"], cache=True)
    model.complete(HELLO)
    model.complete([{"role": "user", "content": "something else"}])
    assert model.usage.counts() == {"calls": 2, "cached_calls": 1, "failed_calls": 0,
                                    "prompt_tokens": 2, "completion_tokens": 1}


def test_a_rerun_reports_its_cached_calls() -> None:
    scenario = load_scenario("paper_house")
    reply = '{"assignments": [{"subtask": "s1", "robot": "robot1"}]}'
    runs = []
    for _ in range(2):
        planner = make_planner("hybrid", model=ScriptedModel([reply], cache=True))
        runs.append(run_simulated("Find the apple", scenario, paper_tables(), planner).llm)
    first, second = runs
    assert first["calls"] == second["calls"] >= 1
    assert first["cached_calls"] == 0 and second["cached_calls"] == second["calls"]
    assert first["prompt_tokens"] > 0 and second["prompt_tokens"] == 0


def test_a_dead_server_is_one_fallback_line_per_stage() -> None:
    url = f"http://127.0.0.1:{free_port()}/v1"
    model = OpenAIModel("fake", base_url=url, retries=0, cache=False)
    planner = make_planner("paper", model=model)
    result = run_simulated("Find the apple", load_scenario("paper_house"), paper_tables(), planner)
    lines = fallback_lines([e.model_dump(exclude_none=True) for e in result.events])
    assert lines[0].startswith("decomposition fell back to the lexicon: openai:fake: cannot reach")
    assert lines[1] == "allocation fell back to grounded: the same failure"
    assert lines[2].startswith("step planning fell back to grounded steps (")
    assert result.llm["failed_calls"] == result.llm["calls"] >= 3
    assert model.usage.failed_calls == result.llm["failed_calls"]


def test_no_fallback_no_line() -> None:
    events = [{"stage": "decompose", "event": "invalid", "problem": "x"},
              {"stage": "decompose", "event": "repaired"}]
    assert fallback_lines(events) == []
