"""Rich rendering of runs and knowledge tables for the terminal."""

from __future__ import annotations

from typing import TYPE_CHECKING

from rich.table import Table

from onsite.cli.output import out_console, shown
from onsite.core.documents import JsonObject

if TYPE_CHECKING:
    from collections.abc import Mapping

    from onsite.execution.trace import RobotTrace
    from onsite.knowledge import RobotKnowledge
    from onsite.pipeline import RunResult
    from onsite.spatial_concepts.diagnose import Finding

console = out_console()
"""The console on stdout (``onsite.cli.output.out_console``)."""


def knowledge_table(k: RobotKnowledge) -> Table:
    """One robot's P(place | object) table; the most likely place of each object in bold."""
    places = k.place_names()
    table = Table(title=f"{shown(k.robot)}: room-wise object presence probabilities", title_justify="left")
    table.add_column("object", no_wrap=True)
    for p in places:
        table.add_column(shown(p), justify="right")
    table.add_column("marginal", justify="right", style="dim")
    for obj, row in k.objects.items():
        best = max(row.presence, key=lambda p: row.presence[p])
        cells = [f"[bold]{row.presence.get(p, 0):.3f}[/]" if p == best
                 else f"{row.presence.get(p, 0):.3f}" for p in places]
        table.add_row(shown(obj), *cells, f"{row.marginal:.3f}")
    return table


def vocabulary_lines(k: RobotKnowledge) -> list[str]:
    """The place-vocabulary lines of the paper's prompt: ``name: [w1, w2, ...]``."""
    return [f"{p.name}: [{', '.join(p.words)}]" for p in k.places]


def print_findings(found: Mapping[str, list[Finding]], as_json: bool) -> None:
    """Each robot's doubts and the place to teach next, as lines or one JSON object."""
    import json
    from dataclasses import asdict

    from onsite.spatial_concepts.diagnose import teach_next

    if as_json:
        console.print_json(json.dumps({r: {"findings": [asdict(f) for f in fs],
                                               "teach_next": teach_next(fs)}
                                           for r, fs in found.items()}))
        return
    for robot, findings in found.items():
        if not findings:
            console.print(f"{shown(robot)}: nothing in doubt")
            continue
        for f in findings:
            console.print(f"{shown(robot)}: {f.kind}: {shown(f.detail)}", soft_wrap=True)
        console.print(f"{shown(robot)}: teach next: {shown(teach_next(findings) or '')}")


def print_knowledge(k: RobotKnowledge) -> None:
    console.print(knowledge_table(k))
    for line in vocabulary_lines(k):
        console.print(f"  {shown(line)}", style="dim")
    console.print()


def trace_table(robot: str, trace: RobotTrace) -> Table:
    """A robot's executed steps, like the paper's Robot 2 action-sequence table."""
    title = f"{shown(robot)} action sequence" + (" [red](halted)[/]" if trace.halted else "")
    table = Table(title=title, title_justify="left")
    for col, just in [("step", "right"), ("skill", "left"), ("argument", "left"),
                      ("outcome", "left"), ("start s", "right"), ("end s", "right")]:
        table.add_column(col, justify=just, no_wrap=col != "outcome")  # type: ignore[arg-type]
    for s in trace.steps:
        outcome = "succeeded" if s.outcome == "succeeded" else f"[red]failed[/]: {shown(s.reason)}"
        argument = s.argument + (f" (put down {', '.join(s.placed)})" if s.placed else "")
        table.add_row(str(s.step), s.skill, shown(argument), outcome, f"{s.start:.1f}", f"{s.end:.1f}")
    return table


_STAGES = {"decompose": "decomposition", "allocate": "allocation", "plan": "step planning"}
_FALLBACKS = {"grounded fallback": "grounded", "lexicon fallback": "the lexicon",
              "random fallback": "random allocation", "grounded step": "grounded steps"}


def fallback_lines(events: list[JsonObject]) -> list[str]:
    """One line per planning stage whose model call failed: what it fell back to, and why."""
    lines, said = [], ""
    for stage, noun in _STAGES.items():
        mine = [e for e in events if e.get("stage") == stage]
        failed = [e for e in mine if e.get("event") in ("fallback", "scoring failed")]
        if not failed:
            continue
        why = _reason(str(failed[0].get("problem", "no usable answer")))
        why, said = ("the same failure" if why == said else why), why
        to = [_FALLBACKS[e["event"]] for e in mine if e.get("event") in _FALLBACKS]
        times = f" ({len(to)} times)" if len(to) > 1 else ""
        lines.append(f"{noun} fell back to {to[0]}{times}: {why}" if to
                     else f"{noun} went on without the model's answer: {why}")
    return lines


def _reason(problem: str) -> str:
    """A model failure's message without its error class and the cooldown remark."""
    head, sep, rest = problem.partition(": ")
    text = rest if sep and head.isidentifier() and head[:1].isupper() else problem
    return text.split(" [not asked again")[0][:200]


def allocation_table(r: RunResult) -> Table:
    """Subtasks with their robot and reason; expected cost (in the run's clock: fleet runs convert
    it to wall seconds) and success probability when the allocation estimated them."""
    costed = any(a.expected_cost is not None for a in r.allocation.values())
    alloc = Table(title="Subtasks and allocation", title_justify="left")
    for col in ("subtask", "object", "robot"):
        alloc.add_column(col, no_wrap=True)
    if costed:
        alloc.add_column("expected s", justify="right")
        alloc.add_column("P(success)", justify="right")
    alloc.add_column("reason")
    for st in r.subtasks:
        a = r.allocation.get(st.id)
        cells = [shown(st.id), shown(st.object), shown(a.robot) if a else "-"]
        if costed:
            cells += [_number(a.expected_cost if a else None, "{:.1f}"),
                      _number(a.success_probability if a else None, "{:.2f}")]
        alloc.add_row(*cells, shown(a.reason) if a else "not allocated")
    return alloc


def _number(value: float | None, form: str) -> str:
    return "-" if value is None else form.format(value)


def print_run(r: RunResult) -> None:
    """Subtasks, allocation with reasons, each robot's trace and the result."""
    console.print(f"[bold]Instruction:[/] {shown(r.instruction)}  "
                  f"[dim](scenario {shown(r.scenario)}, planner {shown(r.planner)}, knowledge "
                  f"{shown(r.knowledge)}, seed {r.seed})[/]")
    for note in r.notes:
        console.print(f"[yellow]note:[/] {shown(note)}")
    for line in fallback_lines([e.model_dump(exclude_none=True) for e in r.events]):
        console.print(f"[yellow]fallback:[/] {shown(line)}", soft_wrap=True)
    if not r.subtasks:
        console.print("[yellow]No subtasks: nothing to do.[/]")
        return
    for st in r.subtasks:
        if st.inferred:
            console.print(f"inferred [bold]{shown(st.object)}[/]: {shown(st.reason or 'no reason given')}")
    console.print(allocation_table(r))
    for robot, trace in r.robots.items():
        if trace.steps:
            console.print(trace_table(robot, trace))
    _print_outcome(r)


def _print_outcome(r: RunResult) -> None:
    for res in r.results:
        if res.status != "delivered":
            console.print(f"[red]{shown(res.subtask)} {shown(res.object)}[/] ({shown(res.robot)}): "
                          f"{res.status}, {shown(res.reason)}")
    for re in r.reallocations:
        console.print(f"reallocated {shown(re.subtask)} ({shown(re.object)}) from "
                      f"{shown(re.from_robot)} to {shown(re.to)} at {re.time:.1f} s")
    for robot, t in r.robots.items():
        if t.halted:
            console.print(f"[red]{shown(robot)} halted[/]: {shown(t.halt_reason or 'no reason given')}")
    busy = " + ".join(f"{shown(robot)} {t.busy:.1f}" for robot, t in r.robots.items() if t.steps)
    verdict = "[green]success[/]" if r.success else "[red]incomplete[/]"
    console.print(f"Result: {verdict}; delivered {shown(r.delivered or 'nothing')}"
                  + (f"; undelivered {shown(r.undelivered)}" if r.undelivered else "")
                  + (f"; halted {shown(r.halted)}" if r.halted else ""))
    console.print(f"Makespan {r.makespan:.1f} s ({'wall clock' if r.clock == 'wall' else 'simulated'}; "
                  f"busy time {busy} s)")
