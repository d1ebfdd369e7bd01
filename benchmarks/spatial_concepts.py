"""Benchmark of the spatial concept learner: throughput and flatness of the step cost.

Prints observations per second (30 particles, lag 10) on the paper's house, and the median
time per step after 150 and after 1,500 observations with their ratio (near 1 when the
step cost is bounded by the lag); then the marginal rate of learning both robots with 300
visits per room over 30 (what ``onsite learn --visits 300`` adds to ``--visits 30``), and
the same for robot1's sessions said as whole sentences (``utterance``, segmented; about
three times the words), in CPU time (``time.process_time``) and wall time, with the load
average. Each timing is the fastest of ``--repeats``: the machine may be shared. Ends with
one JSON line of all figures.

    python benchmarks/spatial_concepts.py [--seed N] [--window 50]
    python benchmarks/spatial_concepts.py --realistic [--seeds 10] [--first-seed 0] [--out F]
    python benchmarks/spatial_concepts.py --lolo [--seeds 3] [--first-seed 0] [--out F]

``--realistic`` instead scores the learner (``SpatialConceptConfig.for_logs()``) on the
generated realistic logs (office floor, building, shared names), over several seeds, without
and with 365-dimensional image features (on the same sessions) in centimetres: concept and
region ARI, places vs the truth, P(true place | object), each seed's figures, and the seeds
where features gave fewer places or a lower concept ARI. ``--out`` also writes the JSON.

``--lolo`` chooses the learner's settings leave-one-log-out over every development log (the
generated logs and SIGVerse V2 from ``tests/fixtures/spco``): each log is learned with every
setting of ``GRID`` over the seeds; for each log, the setting with the highest worst concept
ARI (over the other logs and the seeds) is chosen without it, and the log's concept ARI
(minimum and mean over the seeds) and places under that setting are printed, with the truth's
places. Logs are learned as ``onsite learn`` learns them (no place words given: the names are
learned). No setting names a log; the scale of positions and the word weights are read from
each log (``SpatialConceptConfig.for_logs()`` adapts them).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from collections.abc import Callable
from itertools import product
from pathlib import Path

import numpy as np

from onsite.scenario import Scenario, load_scenario
from onsite.spatial_concepts import (
    Observation,
    SpatialConceptConfig,
    SpatialConceptLearner,
    generate_sessions,
    learn_scenario,
)
from onsite.spatial_concepts.synthetic import TEMPLATES, LogTruth

SPCO = Path(__file__).resolve().parents[1] / "tests" / "fixtures" / "spco"
GRID: dict[str, tuple[float, ...]] = {"alpha": (2.0, 20.0), "gamma": (0.1, 0.5)}


def make_learner(obs: list[Observation], cfg: SpatialConceptConfig, seed: int,
                 place_words: list[str]) -> SpatialConceptLearner:
    """A learner over the vocabularies of ``obs``, centred on its bounding box."""
    words = list(dict.fromkeys([*place_words, *(w for o in obs for w in o.words)]))
    objects = list(dict.fromkeys(x for o in obs for x in o.objects))
    xy = np.array([(o.x, o.y) for o in obs])
    mid = (xy.min(axis=0) + xy.max(axis=0)) / 2
    return SpatialConceptLearner(words, objects, config=cfg, origin=(mid[0], mid[1]), seed=seed)


def step_times(learner: SpatialConceptLearner, obs: list[Observation]) -> list[float]:
    """Wall time of each update, in seconds."""
    out = []
    for o in obs:
        start = time.perf_counter()
        learner.update(o)
        out.append(time.perf_counter() - start)
    return out


def marginal_rate(learn_visits: Callable[[int], int], repeats: int) -> tuple[float, float]:
    """Observations per second that 300 visits per room add over 30, in CPU time and in wall
    time (each the fastest of repeats: the machine may be shared)."""
    clocks = (time.process_time, time.perf_counter)
    times: dict[tuple[int, int], float] = {}
    sizes: dict[int, int] = {}
    for _ in range(repeats):
        for visits in (30, 300):
            start = [clock() for clock in clocks]
            sizes[visits] = learn_visits(visits)
            for i, clock in enumerate(clocks):
                spent = clock() - start[i]
                times[i, visits] = min(times.get((i, visits), spent), spent)
    cpu, wall = ((sizes[300] - sizes[30]) / (times[i, 300] - times[i, 30]) for i in range(2))
    return cpu, wall


def learn_house(house: Scenario, seed: int) -> Callable[[int], int]:
    """Learning both robots of the house with ``visits`` per room; returns the sessions."""
    def run(visits: int) -> int:
        learned = learn_scenario(house, seed=seed, visits=visits)
        return sum(k.source["observations"] for k in learned.values())
    return run


def learn_sentences(house: Scenario, seed: int) -> Callable[[int], int]:
    """Learning robot1 from its sessions said as sentences; returns the sessions."""
    rooms = house.zone_of("robot1").rooms

    def run(visits: int) -> int:
        obs = generate_sessions(house, "robot1", seed=seed, visits=visits)
        rng = np.random.default_rng(seed)
        said = [Observation(x=o.x, y=o.y, objects=o.objects, utterance=str(
            rng.choice(TEMPLATES)).format(" ".join(o.words))).segmented() for o in obs]
        learner = make_learner(said, SpatialConceptConfig(), seed, rooms)
        learner.fit(said)
        return len(said)
    return run


def realistic(seeds: range, out_path: str | None = None) -> None:
    """Figures per seed and their means on each generated log, without and with features."""
    from onsite.bench.learning import SYNTHETIC, evaluate, summary, synthetic_log

    cfg = SpatialConceptConfig.for_logs()
    out: dict[str, dict[str, object]] = {}
    for name in SYNTHETIC:
        rows = {}
        for features, unit in ((0, 1.0), (365, 100.0)):
            scores = []
            for seed in seeds:
                obs, truth = synthetic_log(name, seed, features=features, unit=unit)
                scores.extend(evaluate(obs, truth, [seed], config=cfg)[0])
            rows[features] = scores
            mean = summary(scores)
            key = f"{name}{'+features,cm' if features else ''}"
            out[key] = {**mean, "min_concept_ari": min(s.concept_ari for s in scores),
                        "places_each_seed": [s.places for s in scores],
                        "concept_ari_each_seed": [s.concept_ari for s in scores]}
            print(f"{key:34} concept ARI {mean['concept_ari']:.3f} (min "
                  f"{out[key]['min_concept_ari']:.3f})  region ARI {mean['region_ari']:.3f}  "
                  f"places {out[key]['places_each_seed']} of {mean['true_places']:g}  "
                  f"P(true place|object) {_figure(mean['presence_of_true_place'])}")
        worse = [seed for seed, a, b in zip(seeds, rows[0], rows[365], strict=True)
                 if b.places < a.places or b.concept_ari < a.concept_ari]
        out[name]["seeds_where_features_did_worse"] = worse
        print(f"{'':34} seeds where features gave fewer places or a lower ARI: {worse or 'none'}")
    line = json.dumps({"seeds": [seeds.start, seeds.stop - 1], "config": cfg.record(),
                       "python": platform.python_version(), "results": out})
    print(line)
    if out_path:
        with open(out_path, "w", encoding="utf-8") as f:
            f.write(line + "\n")


def development_logs(seed: int) -> dict[str, tuple[list[Observation], LogTruth]]:
    """Every development log and its truth: the generated ones (``seed``) and SIGVerse V2."""
    from onsite.bench.learning import SYNTHETIC, read_truth, synthetic_log
    from onsite.spatial_concepts import read_observations

    logs: dict[str, tuple[list[Observation], LogTruth]] = {
        name: synthetic_log(name, seed) for name in SYNTHETIC}
    logs["sigverse_v2"] = (read_observations(SPCO / "sigverse_v2.jsonl"),
                           read_truth(SPCO / "sigverse_v2_truth.json"))
    return logs


def leave_one_log_out(seeds: range, out_path: str | None = None) -> None:
    """Settings chosen without each log, and that log's concept ARI and places under them."""
    from onsite.bench.learning import LearningScore, score
    from onsite.spatial_concepts import learn

    settings = [dict(zip(GRID, values, strict=True)) for values in product(*GRID.values())]
    scores: dict[tuple[int, str], list[LearningScore]] = {}
    truths: dict[str, int] = {}
    for seed in seeds:
        for name, (obs, truth) in development_logs(seed).items():
            truths[name] = len({t.place for t in truth.sessions})
            for n, setting in enumerate(settings):
                cfg = SpatialConceptConfig.for_logs(**setting)
                learned = learn("robot", obs, config=cfg, seed=seed)  # as `onsite learn` does
                scores.setdefault((n, name), []).append(score(learned, truth))
    rows = {}
    for held in truths:
        worst = [min(s.concept_ari for (n, name), got in scores.items() if n == m
                     and name != held for s in got) for m in range(len(settings))]
        chosen = max(range(len(settings)), key=lambda m: (worst[m], -m))
        got = scores[chosen, held]
        rows[held] = {"setting": settings[chosen], "worst_ari_without": round(worst[chosen], 4),
                      "min_ari": min(s.concept_ari for s in got),
                      "mean_ari": round(float(np.mean([s.concept_ari for s in got])), 4),
                      "places": [s.places for s in got], "true_places": truths[held]}
        r = rows[held]
        print(f"{held:18} settings {r['setting']} (worst ARI without it "
              f"{r['worst_ari_without']:.3f}): concept ARI min {r['min_ari']:.3f} mean "
              f"{r['mean_ari']:.3f}, places {r['places']} of {r['true_places']}")
    every = {str(settings[m]): {name: min(s.concept_ari for s in got)
                                for (n, name), got in scores.items() if n == m}
             for m in range(len(settings))}
    line = json.dumps({"seeds": [seeds.start, seeds.stop - 1], "grid": GRID,
                       "base": SpatialConceptConfig.for_logs().record(),
                       "python": platform.python_version(), "held_out": rows,
                       "min_ari_by_setting": every})
    print(line)
    if out_path:
        with open(out_path, "w", encoding="utf-8") as f:
            f.write(line + "\n")


def _figure(value: float | None) -> str:
    """Three decimals, or "-" for a figure the log cannot give (no objects: no P(place|object))."""
    return "-" if value is None else f"{value:.3f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--window", type=int, default=50, help="steps averaged per point")
    parser.add_argument("--realistic", action="store_true", help="score on realistic logs")
    parser.add_argument("--lolo", action="store_true",
                        help="settings chosen leave-one-log-out over the development logs")
    parser.add_argument("--seeds", type=int, default=10, help="with --realistic")
    parser.add_argument("--first-seed", type=int, default=0, help="with --realistic")
    parser.add_argument("--out", help="with --realistic: also write the JSON line here")
    parser.add_argument("--repeats", type=int, default=3, help="timings: the fastest of these")
    args = parser.parse_args()
    if args.realistic:
        realistic(range(args.first_seed, args.first_seed + args.seeds), args.out)
        return
    if args.lolo:
        leave_one_log_out(range(args.first_seed, args.first_seed + args.seeds), args.out)
        return
    cfg = SpatialConceptConfig()
    house = load_scenario("paper_house")
    rooms = house.zone_of("robot1").rooms
    visits = (1500 + args.window) // len(rooms) + 1
    long_run = generate_sessions(house, "robot1", seed=args.seed, visits=visits)
    # interleave rooms so that the stream keeps visiting every room (a long robot life)
    stream = [long_run[r * visits + v] for v in range(visits) for r in range(len(rooms))]
    times = step_times(make_learner(stream, cfg, args.seed, rooms), stream)
    w = args.window
    early = float(np.median(times[150:150 + w]))  # medians: robust to load spikes
    late = float(np.median(times[1500:1500 + w]))
    paper = generate_sessions(house, "robot1", seed=args.seed)
    paper_times = step_times(make_learner(paper, cfg, args.seed, rooms), paper)
    start = time.perf_counter()
    learn_scenario(house, seed=args.seed)
    whole = time.perf_counter() - start
    load_before = os.getloadavg()[0]
    marginal, marginal_wall = marginal_rate(learn_house(house, args.seed), args.repeats)
    sentences, sentences_wall = marginal_rate(learn_sentences(house, args.seed), args.repeats)
    figures = {
        "seed": args.seed, "config": cfg.record(), "python": platform.python_version(),
        "obs_per_s_paper_sessions": round(len(paper) / sum(paper_times), 1),
        "obs_per_s_long_run": round(len(times) / sum(times), 1),
        "window_steps": w,
        "ms_per_step_after_150": round(1000 * early, 3),
        "ms_per_step_after_1500": round(1000 * late, 3),
        "ratio_1500_over_150": round(late / early, 3),
        "learn_scenario_paper_house_s": round(whole, 3),
        "marginal_obs_per_s_300_over_30_visits": round(marginal, 1),
        "marginal_obs_per_s_sentences": round(sentences, 1),
        "marginal_wall_obs_per_s_300_over_30_visits": round(marginal_wall, 1),
        "marginal_wall_obs_per_s_sentences": round(sentences_wall, 1),
        "repeats": args.repeats,
        "load_1min": [round(load_before, 2), round(os.getloadavg()[0], 2)],
        "cores": os.cpu_count(),
    }
    print(f"seed {args.seed}; particles {cfg.particles}, lag {cfg.lag}")
    print(f"observations/s, paper sessions (150, room by room): "
          f"{figures['obs_per_s_paper_sessions']}")
    print(f"observations/s, long run ({len(times)} observations): {figures['obs_per_s_long_run']}")
    print(f"median time per step after 150 observations:   {figures['ms_per_step_after_150']} ms")
    print(f"median time per step after 1,500 observations: {figures['ms_per_step_after_1500']} ms")
    print(f"ratio: {figures['ratio_1500_over_150']}")
    print(f"learn both robots of paper_house (2 x 150 sessions): {whole:.2f} s")
    print(f"marginal observations/s, 300 over 30 visits per room: {marginal:.1f} CPU time, "
          f"{marginal_wall:.1f} wall")
    print(f"the same, robot1's sessions as whole sentences: {sentences:.1f} CPU time, "
          f"{sentences_wall:.1f} wall")
    print(f"load average (1 min) before / after the marginal rates: {load_before:.2f} / "
          f"{os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
