"""Limits on user input: file sizes, nesting, counts and numeric ranges, each named in its error.

Every input file (scenario, task set) is read through ``read_text_file`` and its parsed data is
checked by ``check_shape`` before validation, so a huge, deeply nested or self-referencing
file fails fast with one line instead of hanging. The numeric types here make pydantic models
reject NaN, infinities and values out of range.
"""

from __future__ import annotations

import json
import math
import re
import unicodedata
from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Any

from pydantic import AfterValidator, BeforeValidator, Field, Strict

from onsite.core.numbers import MAX_ANGLE as MAX_ANGLE  # re-exported: every limit is here
from onsite.core.numbers import MAX_COORDINATE as MAX_COORDINATE
from onsite.core.numbers import MAX_DURATION as MAX_DURATION
from onsite.core.numbers import MAX_EXPECTED_SECONDS as MAX_EXPECTED_SECONDS
from onsite.core.numbers import MAX_ROBOT_STEPS as MAX_ROBOT_STEPS
from onsite.core.numbers import MAX_RUN_SECONDS as MAX_RUN_SECONDS
from onsite.core.numbers import MAX_SCORE as MAX_SCORE
from onsite.core.numbers import Angle as Angle
from onsite.core.numbers import Coordinate as Coordinate
from onsite.core.numbers import ExpectedSeconds as ExpectedSeconds
from onsite.core.numbers import Probability as Probability
from onsite.core.numbers import RunSeconds as RunSeconds
from onsite.core.numbers import Score as Score
from onsite.core.numbers import Seconds as Seconds
from onsite.core.numbers import StepNumber as StepNumber
from onsite.errors import UsageError

MAX_SCENARIO_BYTES = 1_000_000
MAX_TASKS_BYTES = 2_000_000
MAX_DEPTH = 32
MAX_NODES = 200_000
MAX_ZONES = 100
MAX_ROOMS_PER_ZONE = 500
MAX_DOORS_PER_ZONE = 5_000
MAX_ROBOTS = 100
MAX_OBJECTS = 5_000
MAX_WORDS = 200
MAX_POLYGON_POINTS = 1_000
MIN_SPEED = 0.01
"""Metres a second at the slowest (1 cm/s): slower than any robot drives; a smaller speed is a
slip whose trips would outlast any run."""
MAX_SPEED = 100.0
MIN_PERIOD = 0.01
"""The shortest period of a repeated check: faster ones would only load the machine."""
MAX_PERIOD = 60.0
"""The longest: a check less often than this sees a lost robot too late to matter."""
MAX_TIME_SCALE = 1_000.0
"""The slowest simulated robots: this many wall seconds per simulated second."""
MAX_VISITS_PER_ROOM = 10_000
MAX_LEARNED_SESSIONS = 30_000
"""Sessions one robot learns from at most (a teaching log's limit, ``observations.MAX_SESSIONS``):
a scenario's visits times the rooms of a zone must stay within it."""
MAX_WORDS_PER_SESSION = 100
MAX_TASKS = 10_000
MAX_TASK_OBJECTS = 100
MAX_INSTRUCTION_CHARS = 2_000
MAX_ID_CHARS = 200

Id = Annotated[str, Field(min_length=1, max_length=MAX_ID_CHARS),
              AfterValidator(lambda v: check_text(v, "id"))]
"""A room, zone, robot or object id: no character that would act on a terminal."""
Word = Annotated[str, Field(min_length=1, max_length=MAX_ID_CHARS),
                 AfterValidator(lambda v: check_text(v, "word"))]
"""A place word or an object's alias, likewise."""
# Numbers are numbers: strict (an int or a float; never a bool or a string such as "1.0"),
# finite and in range, wherever a file, a config or a message gives them.
Timeout = Annotated[float, Field(allow_inf_nan=False, gt=0.0, le=MAX_DURATION, strict=True)]
"""Seconds to wait for something, more than none."""
Period = Annotated[float, Field(allow_inf_nan=False, ge=MIN_PERIOD, le=MAX_PERIOD, strict=True)]
"""Seconds between two checks of a repeated one (a liveness poll)."""
Speed = Annotated[float, Field(allow_inf_nan=False, ge=MIN_SPEED, le=MAX_SPEED, strict=True)]


def _not_bool_nor_text(value: object) -> object:
    """A count as a file gives it: ``true`` and ``"3"`` are not numbers (``3.0`` is three)."""
    if isinstance(value, bool | str | bytes):
        raise ValueError(f"give a whole number, not {'true or false' if isinstance(value, bool) else 'text'}")
    return value


WHOLE = BeforeValidator(_not_bool_nor_text)
"""Marks a count from a file (never a bool or a string of digits), after its ``Field`` bounds:
``Annotated[int, Field(ge=1, le=10), WHOLE]`` (before them, the schema loses the bounds)."""
StrictCoordinate = Annotated[Coordinate, Strict()]
"""A coordinate from a data file: a JSON number only (``true`` and ``"1.0"`` are refused)."""

JOINERS = "\u200c\u200d"
"""Zero-width (non-)joiners: format characters that Persian, Indic scripts and emoji need."""
BIDI_CONTROLS = frozenset("\u061c\u200e\u200f\u202a\u202b\u202c\u202d\u202e"
                          "\u2066\u2067\u2068\u2069")
_UNSAFE = {"Cc": "control", "Cf": "invisible format", "Cs": "lone surrogate",
           "Zl": "line separator", "Zp": "paragraph separator"}


def one_line(text: str) -> str:
    """``text`` with every line break, control and format character (category Cf: the
    bidirectional controls, zero-width characters) and every other non-printable character
    escaped (``\\x1b``, ``\\u202e``), so it prints as one line that shows what it holds."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def unsafe_character(text: str, allow: str = "") -> str | None:
    """The first character of ``text`` that would act on a terminal or hide in it: a control
    (C0, C1, DEL), format (bidirectional controls, zero-width space, BOM; not the joiners
    ``JOINERS``) or line/paragraph separator character, or a lone surrogate; ``allow``
    exempts some (``"\\t\\n"``). None when there is none."""
    if text.isprintable():
        return None
    for c in text:
        if c not in allow and c not in JOINERS and unicodedata.category(c) in _UNSAFE:
            return c
    return None


def check_text(text: str, what: str, allow: str = "") -> str:
    """``text`` unchanged if it holds no ``unsafe_character``; else a ValueError naming the
    character (``word 'ab\\x1b[2J' has control character U+001B: remove it``)."""
    c = unsafe_character(text, allow)
    if c is None:
        return text
    kind = "bidirectional control" if c in BIDI_CONTROLS else _UNSAFE[unicodedata.category(c)]
    shown = repr(text if len(text) <= 60 else text[:57] + "...")
    raise ValueError(f"{what} {shown} has {kind} character U+{ord(c):04X}: remove it")


def read_text_file(path: Path, what: str, max_bytes: int) -> str:
    """The UTF-8 text of ``path``; a missing, unreadable, oversized or non-UTF-8 file is a usage error."""
    try:
        size = path.stat().st_size
        if size > max_bytes:
            raise UsageError(f"{path}: {what} is {size:,} bytes; the limit is {max_bytes:,} bytes")
        with path.open("rb") as f:
            data = f.read(max_bytes + 1)
    except OSError as err:
        raise UsageError(f"{path}: cannot read the {what} ({err.strerror or err})") from err
    if len(data) > max_bytes:
        raise UsageError(f"{path}: {what} is over the limit of {max_bytes:,} bytes")
    return decode_utf8(data, f"{path}", what)


def decode_utf8(data: bytes, source: str, what: str) -> str:
    """``data`` as UTF-8; invalid bytes are a usage error naming the byte offset."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise UsageError(f"{source}: {what} is not UTF-8 text (invalid byte at offset {err.start}); "
                         "save it as UTF-8") from err


def flow_depth(text: str) -> int:
    """How deep ``[`` and ``{`` nest in ``text`` (brackets in strings counted too: an upper bound)."""
    depth = deepest = 0
    for c in re.sub(r"[^\[\]{}]", "", text):
        depth = depth + 1 if c in "[{" else max(depth - 1, 0)
        deepest = max(deepest, depth)
    return deepest


def check_shape(data: Any, source: str, max_depth: int = MAX_DEPTH, max_nodes: int = MAX_NODES) -> None:
    """Reject data nested deeper than ``max_depth`` or with more than ``max_nodes`` values.

    Shared references (YAML anchors) count every time they are reached, so an alias bomb
    is caught before a validator walks it.
    """
    stack: list[tuple[Any, int]] = [(data, 1)]
    nodes = 0
    while stack:
        value, depth = stack.pop()
        nodes += 1
        if nodes > max_nodes:
            raise UsageError(f"{source}: more than {max_nodes:,} values (aliases count each time "
                             "they are used); the limit is there to keep loading fast")
        if depth > max_depth:
            raise UsageError(f"{source}: nested deeper than {max_depth} levels; flatten the file")
        if isinstance(value, Mapping):
            stack.extend((v, depth + 1) for v in value.values())
            stack.extend((k, depth + 1) for k in value)
        elif isinstance(value, list | tuple):
            stack.extend((v, depth + 1) for v in value)


def _finite(text: str) -> float:
    """A JSON number as a float; one too large for a float (``1e400``) is an error, not infinity."""
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(f"the number {text[:40]} is too large")
    return value


def _no_constant(name: str) -> float:
    raise ValueError(f"{name}: only finite numbers are allowed")


def parse_json(text: str, where: str, line: bool = False, finite: bool = False) -> Any:
    """``json.loads`` whose every failure (syntax, depth, huge integers) is one UsageError line.

    ``line``: ``text`` is one line of a file named by ``where`` (report the column).
    ``finite``: ``NaN``, ``Infinity`` and numbers too large for a float are errors too.
    """
    hooks: dict[str, Any] = {"parse_float": _finite, "parse_constant": _no_constant} if finite else {}
    try:
        return json.loads(text, **hooks)
    except json.JSONDecodeError as err:
        if line:
            raise UsageError(f"{where}: not valid JSON ({err.msg} at column {err.colno})") from err
        raise UsageError(f"{where}:{err.lineno}: not valid JSON ({err.msg})") from err
    except RecursionError as err:
        raise UsageError(f"{where}: JSON nested too deeply; flatten the structure") from err
    except ValueError as err:  # e.g. an integer of more than 4300 digits, or NaN
        raise UsageError(one_line(f"{where}: not valid JSON ({err})")) from err


MAX_TIMESTAMP = 3_000_000_000
"""The latest time a record may carry, in seconds since 1970 (the year 2065): a clock gone wrong,
or a hand-edited file, is caught before a date library is asked to show it."""
MAX_PID = 4_194_304
"""Linux's largest process id (pid_max)."""
Timestamp = Annotated[float, Field(allow_inf_nan=False, ge=0.0, le=MAX_TIMESTAMP, strict=True)]
"""When something happened: seconds since 1970, from 0 to ``MAX_TIMESTAMP``."""

MAX_SEED = 2**32 - 1
"""The largest seed: the command line's ``--seed`` and every file holding a seed take 0 to this."""
Seed = Annotated[int, Field(ge=0, le=MAX_SEED, strict=True)]
"""A seed: a whole number (not a float, a bool or a string of digits) from 0 to ``MAX_SEED``."""


def check_seed(value: object, source: str) -> int:
    """``value`` as a ``Seed``, or a usage error naming ``source`` and the range."""
    if isinstance(value, int) and not isinstance(value, bool) and 0 <= value <= MAX_SEED:
        return value
    shown = one_line(repr(value))[:40]
    raise UsageError(f"{source}: the seed is {shown}; a seed is a whole number from 0 to {MAX_SEED}")


def parse_yaml(text: str, source: str) -> object:
    """The YAML document in ``text`` (safely loaded); any parse failure is a one-line usage
    error naming ``source`` and the line."""
    import yaml

    try:
        return yaml.load(text, Loader=_loader_for(text))  # a safe loader, C or Python
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        line = f":{mark.line + 1}" if mark is not None else ""
        problem = one_line(str(getattr(err, "problem", None) or err))
        raise UsageError(f"{source}{line}: not valid YAML ({problem})") from err
    except RecursionError as err:
        raise UsageError(f"{source}: nested too deeply to read; flatten the file") from err
    except (ValueError, OverflowError) as err:  # e.g. a date like 2024-02-30, a 5000-digit number
        raise UsageError(one_line(f"{source}: a value cannot be read ({err})")) from err


def _loader_for(text: str) -> type[Any]:
    """libyaml's safe loader (fast), unless brackets nest deep enough to overflow its C stack."""
    import yaml

    fast: type[Any] | None = getattr(yaml, "CSafeLoader", None)
    return fast if fast is not None and flow_depth(text) <= _C_LOADER_DEPTH else yaml.SafeLoader


_C_LOADER_DEPTH = 500
