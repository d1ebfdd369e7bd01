"""`onsite calibrate`: calibrate the model on a home's labels before its first request."""

from __future__ import annotations

import json
import time

import typer

from onsite.cli.app import JsonFlag, ScenarioOpt, app
from onsite.cli.options import ModelChoice


@app.command("calibrate")
def calibrate_command(scenario: ScenarioOpt, model: ModelChoice, as_json: JsonFlag = False) -> None:
    """Calibrate the scoring model on every label and alias of a home, ahead of its first
    everyday request (kept in the response cache; forms shipped with onsite cost nothing)."""
    from onsite.errors import UsageError
    from onsite.planning.decompose.relevance import all_forms, calibrate, uncalibrated
    from onsite.scenario import load_scenario

    if model.no_cache:
        raise UsageError("calibration is kept in the response cache; leave it on", param="no_cache")
    labels = load_scenario(scenario).site.labels
    lm = model.make()
    if not lm.can_score:
        raise UsageError(f"{lm.name} cannot score continuations: calibration is for a local model"
                         " (local or local:PATH.gguf)")
    missing = uncalibrated(labels, lm)
    started = time.perf_counter()
    calibrate(labels, lm)
    report = {"scenario": scenario, "model": lm.name, "forms": len(all_forms(labels)),
              "calibrated_now": len(missing), "seconds": round(time.perf_counter() - started, 2)}
    if as_json:
        typer.echo(json.dumps(report, indent=2))
        return
    typer.echo(f"{report['forms']} forms of {scenario}'s labels: {len(missing)} calibrated now"
               f" in {report['seconds']:g} s, the others were already calibrated")
