"""``onsite ros2 setup``: the interfaces onsite uses, built from their text with the PyPI tool
chain (the ``ros2`` extra, cmake and a C/C++ compiler) and installed into the active environment;
a sourced ROS 2 that has them already is used as it is.

Idempotent: a package whose installed stamp matches its text and which imports is left alone.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import importlib
import os
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from onsite.errors import UsageError
from onsite.ros2.interfaces import PACKAGES, InterfacePackage

STAMP = "onsite_build.sha256"
"""The file in ``share/<package>`` that says which text an installed package was built from."""
TOOLS = (("cmake", ("cmake",)), ("a C compiler (gcc or cc)", ("cc", "gcc")),
         ("a C++ compiler (g++)", ("c++", "g++")))
EXTRA_HINT = "pip install 'onsite[ros2]'"


@dataclass(frozen=True)
class Found:
    """How one interface package stands: ``how`` is built, up to date, or another install's."""

    package: str
    how: str
    where: str


def digest(package: InterfacePackage) -> str:
    """The hash of the package folder's text (a change of any file rebuilds it)."""
    text = "".join(f"{p}\0{t}\0" for p, t in sorted(package.folder().items()))
    return hashlib.sha256(text.encode()).hexdigest()


def prefixes() -> list[Path]:
    """The ament prefixes to build against: this environment's first, then a sourced ROS 2's."""
    given = [Path(p) for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    return list(dict.fromkeys([Path(sys.prefix), *given]))


def importable(package: InterfacePackage) -> Path | None:
    """Where the package's Python module imports from (its type support loads), else None."""
    module, _, name = package.probe.partition(":")
    importlib.invalidate_caches()
    try:
        found = importlib.import_module(module)
        getattr(found, name)
    except (ImportError, AttributeError, OSError):
        return None
    return Path(found.__file__ or module).parent


def status(package: InterfacePackage) -> Found | None:
    """The package as installed now: onsite's build up to date, or another install's (a sourced
    ROS 2); None when it must be built (absent, or built from other text)."""
    where = importable(package)
    if where is None:
        return None
    stamp = Path(sys.prefix) / "share" / package.name / STAMP
    if stamp.exists():
        if stamp.read_text(encoding="utf-8").strip() == digest(package):
            return Found(package.name, "up to date", str(where))
        return None
    return Found(package.name, "found (not built by onsite: used as it is)", str(where))


def missing_tools() -> list[str]:
    """The build tools not on PATH, by what to install."""
    return [what for what, names in TOOLS if not any(shutil.which(n) for n in names)]


def check_toolchain() -> None:
    """The ROS 2 tool chain and compilers are there, else one UsageError line naming what is not."""
    if not any((p / "share" / "ament_cmake" / "cmake").is_dir() for p in prefixes()):
        raise UsageError(f"building ROS 2 interfaces needs ament_cmake and rosidl: {EXTRA_HINT}")
    lacking = missing_tools()
    if lacking:
        raise UsageError(f"building ROS 2 interfaces needs {' and '.join(lacking)} on PATH "
                         "(Debian/Ubuntu: apt-get install cmake g++)")


def setup_interfaces(log_dir: Path, jobs: int | None = None) -> list[Found]:
    """Build and install every interface package that is not installed or is out of date; what
    each is now. A failed build is one UsageError line naming its log."""
    found: list[Found] = []
    with _locked(Path(sys.prefix) / "share" / ".onsite_ros2.lock"):
        for package in PACKAGES:
            now = status(package)
            if now is None:
                check_toolchain()
                build(package, log_dir / f"build_{package.name}.log", jobs or os.cpu_count() or 1)
                now = status(package)
                if now is None:
                    raise UsageError(f"{package.name} was built but does not import: see "
                                     f"{log_dir / f'build_{package.name}.log'}")
                now = Found(package.name, "built and installed", now.where)
            found.append(now)
    return found


def build(package: InterfacePackage, log: Path, jobs: int) -> None:
    """Configure, build and install ``package`` into this environment (``sys.prefix``)."""
    prefix = Path(sys.prefix)
    env = {**os.environ, "AMENT_PREFIX_PATH": os.pathsep.join(str(p) for p in prefixes())}
    log.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f"onsite_{package.name}_") as tmp:
        source, work = Path(tmp) / package.name, Path(tmp) / "build"
        for rel, text in package.folder().items():
            (source / rel).parent.mkdir(parents=True, exist_ok=True)
            (source / rel).write_text(text, encoding="utf-8")
        steps = [
            ["cmake", "-S", str(source), "-B", str(work), f"-DCMAKE_INSTALL_PREFIX={prefix}",
             "-DCMAKE_PREFIX_PATH=" + ";".join(str(p) for p in prefixes()),
             f"-DPython3_EXECUTABLE={sys.executable}", "-DBUILD_TESTING=OFF",
             "-DCMAKE_BUILD_TYPE=Release"],
            ["cmake", "--build", str(work), "-j", str(jobs)],
            ["cmake", "--install", str(work)],
        ]
        with log.open("w", encoding="utf-8") as out:
            for what, step in zip(("configuring", "compiling", "installing"), steps, strict=True):
                out.write(f"$ {' '.join(step)}\n")
                out.flush()
                done = subprocess.run(step, stdout=out, stderr=subprocess.STDOUT, env=env, check=False)
                if done.returncode != 0:
                    raise UsageError(f"building {package.name} failed {what} (exit "
                                     f"{done.returncode}): {_last_error(log)}; full log: {log}")
    (prefix / "share" / package.name / STAMP).write_text(digest(package) + "\n", encoding="utf-8")


def _last_error(log: Path) -> str:
    """The build log's first line that says error, else its last line."""
    lines = [line.strip() for line in log.read_text(encoding="utf-8", errors="replace").splitlines()]
    wrong = [line for line in lines if "error" in line.lower()]
    return (wrong or lines or ["no output"])[0][:300]


@contextlib.contextmanager
def _locked(path: Path) -> Iterator[None]:
    """One build at a time in an environment (two setups started together wait for each other)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)
