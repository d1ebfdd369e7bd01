"""Observations (one learning session each) and their JSONL file format.

Limits keep a log learnable: at most ``MAX_SESSIONS`` lines and ``MAX_FILE_BYTES`` bytes,
positions within ``COORDINATE_LIMIT`` map units of the origin, at most ``MAX_BAG`` words or
objects per session, ``MAX_FEATURES`` feature values (each at most ``MAX_FEATURE_VALUE``) and
``MAX_VOCABULARY`` distinct words (and as many distinct object labels) per log. Numbers are
JSON numbers (not ``true`` nor ``"1.0"``); words, labels and utterances hold no control,
bidirectional or other invisible format characters (``limits.check_text``).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Annotated, Any

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, Strict, ValidationError

from onsite.errors import UsageError
from onsite.files import write_atomic
from onsite.knowledge import COORDINATE_LIMIT, Name, parse_json
from onsite.limits import (
    MAX_LEARNED_SESSIONS,
    StrictCoordinate,
    check_shape,
    check_text,
    one_line,
    read_text_file,
)
from onsite.spatial_concepts.segment import segment, segment_all, words_of

FIELDS = ("x", "y", "words", "utterance", "objects", "features")
MAX_FILE_BYTES = 64_000_000
MAX_SESSIONS = MAX_LEARNED_SESSIONS  # learned in about 5 minutes on 2 cores (benchmarks/learning_scale.py)
MAX_BAG = 1_000
MAX_FEATURES = 4_096
MAX_VOCABULARY = 5_000
MAX_UTTERANCE = 2_000  # characters
MAX_FEATURE_VALUE = 1e9  # a histogram's counts or probabilities; beyond, gamma functions overflow


def _word(text: str) -> str:
    return check_text(text, "word")


def _label(text: str) -> str:
    return check_text(text, "object label")


def _utterance(text: str) -> str:
    return check_text(text, "utterance", allow="\t\n\r")


Feature = Annotated[float, Strict(), Field(ge=0.0, le=MAX_FEATURE_VALUE, allow_inf_nan=False)]
Word = Annotated[Name, Strict(), AfterValidator(_word)]
Label = Annotated[Name, Strict(), AfterValidator(_label)]
Utterance = Annotated[str, Strict(), Field(max_length=MAX_UTTERANCE), AfterValidator(_utterance)]


class Observation(BaseModel):
    """One session: position (map units), words heard (as words, or the sentence as text),
    object labels detected, image features."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    x: StrictCoordinate
    y: StrictCoordinate
    words: list[Word] = Field(default_factory=list, max_length=MAX_BAG)
    utterance: Utterance | None = None
    objects: list[Label] = Field(default_factory=list, max_length=MAX_BAG)
    features: list[Feature] | None = Field(default=None, max_length=MAX_FEATURES)

    def segmented(self, words: list[str] | None = None) -> Observation:
        """The session with its words in their one form (``segment.words_of``) and its
        utterance's words (``words``, else ``segment``'s) added to them."""
        said = [] if self.utterance is None else segment(self.utterance) if words is None else words
        heard = [*words_of(self.words), *said][:MAX_BAG]
        if self.utterance is None and heard == self.words:
            return self
        return self.model_copy(update={"words": heard, "utterance": None})

    def to_json(self) -> str:
        """One JSONL line (no ``features`` key when there are none)."""
        return self.model_dump_json(exclude_none=True)


def segmented(observations: Sequence[Observation]) -> list[Observation]:
    """Every session with its words in one form and its utterance's words, the log segmented
    as a whole (``segment_all``): a log's words and a bag's utterances of them agree."""
    texts = [o.utterance for o in observations if o.utterance is not None]
    words = iter(segment_all(texts))
    return [o.segmented(next(words) if o.utterance is not None else None) for o in observations]


def write_observations(observations: Iterable[Observation], path: Path) -> None:
    """Write observations as JSONL, one session per line."""
    write_atomic(path, "".join(o.to_json() + "\n" for o in observations), "observation log")


def read_observations(path: Path) -> list[Observation]:
    """Read a JSONL observation file; a bad line raises UsageError naming file and line."""
    text = read_text_file(Path(path), "observations file", MAX_FILE_BYTES)
    lines = [(n, line) for n, line in enumerate(text.split("\n"), 1) if line.strip()]
    if not lines:
        raise UsageError(
            f"{path}: no observations; write one JSON object per line with x, y, words, objects"
        )
    if len(lines) > MAX_SESSIONS:
        raise UsageError(f"{path}: {len(lines):,} sessions; the limit is {MAX_SESSIONS:,} (longer "
                         f"logs take too long to learn): learn from a part, e.g. its last "
                         f"{MAX_SESSIONS:,} lines")
    out = [_parse(line, path, n) for n, line in lines]
    _check_features(out, [n for n, _ in lines], path)
    check_vocabularies(out, str(path))
    return out


def check_vocabularies(observations: Sequence[Observation], where: str) -> None:
    """At most ``MAX_VOCABULARY`` distinct words and as many object labels."""
    for what in ("words", "objects"):
        distinct = {w for o in observations for w in getattr(o, what)}
        if len(distinct) > MAX_VOCABULARY:
            raise UsageError(f"{where}: {len(distinct):,} distinct {what}; the limit is "
                             f"{MAX_VOCABULARY:,}")


def _parse(line: str, path: Path, lineno: int) -> Observation:
    """Parse one line into an Observation, or raise a one-line UsageError."""
    where = f"{path}:{lineno}"
    raw = parse_json(line, where, line=True)
    check_shape(raw, where)
    if not isinstance(raw, dict):
        raise UsageError(f'{where}: expected a JSON object like {{"x": 1.0, "y": 2.0}}')
    try:
        return Observation.model_validate(raw)
    except ValidationError as err:
        raise UsageError(f"{where}: {explain_problem(err)}") from err


def explain_problem(err: ValidationError) -> str:
    """The first validation problem, phrased with what to do (on one line)."""
    first = err.errors()[0]
    field = ".".join(str(p) for p in first["loc"])
    kind = first["type"]
    if kind == "missing":
        return f"missing field {field!r}; every line needs a position x, y"
    if kind == "extra_forbidden":
        return one_line(f"unknown field {field!r}; allowed fields are {', '.join(FIELDS)}")
    if field in ("x", "y") and kind in ("less_than_equal", "greater_than_equal", "finite_number",
                                        "float_type"):
        return (f"field {field!r}: a position must be a finite number within "
                f"+-{COORDINATE_LIMIT:,.0f} map units (got {_shown(first['input'])})")
    if field.startswith("features.") and kind in ("greater_than_equal", "less_than_equal"):
        return (f"'features' is a histogram: values must be >= 0 and <= {MAX_FEATURE_VALUE:g} "
                f"(got {_shown(first['input'])})")
    if kind == "value_error":
        return one_line(f"field {field!r}: {first['ctx']['error']}")
    if kind.endswith("_type"):
        return one_line(f"field {field!r}: {first['msg']} (got {_shown(first['input'])})")
    return one_line(f"field {field!r}: {first['msg']}")


def _shown(value: Any) -> str:
    """A value from a file as its error shows it: a number itself, else what kind it is."""
    if isinstance(value, bool) or value is None:
        return {True: "true", False: "false", None: "null"}[value]
    if isinstance(value, int | float):
        return f"{value:.6g}"
    kinds: dict[type, str] = {str: "a string", list: "a list", dict: "an object"}
    return kinds.get(type(value), "another type")


def _check_features(observations: list[Observation], linenos: list[int], path: Path) -> None:
    """Feature histograms: one length, given on every line or on none."""
    first = observations[0].features
    want = None if first is None else len(first)
    for obs, n in zip(observations, linenos, strict=True):
        got = None if obs.features is None else len(obs.features)
        if got != want:
            raise UsageError(
                f"{path}:{n}: 'features' has length {got}, line {linenos[0]} has {want}; "
                f"give histograms of one length on every line, or leave them out everywhere"
            )
