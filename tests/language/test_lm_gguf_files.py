"""GGUF files: answers keyed by content, and a corrupt file is one line, never a crash."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

import onsite.language.fingerprint as fingerprint
from onsite.errors import UsageError
from onsite.language import LocalModel, ResponseCache

HELLO = [{"role": "user", "content": "say hello"}]


def gguf_like(path: Path, body: bytes) -> Path:
    """A file that starts like a GGUF (enough for identities; llama.cpp would refuse it)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(b"GGUF" + body)
    return path


def test_two_files_with_one_name_and_size_do_not_share_answers(tmp_path: Path) -> None:
    first = gguf_like(tmp_path / "a" / "model.gguf", b"\x01" * 4096)
    second = gguf_like(tmp_path / "b" / "model.gguf", b"\x02" * 4096)
    assert first.stat().st_size == second.stat().st_size
    one, two = LocalModel(first), LocalModel(second)
    assert one.name == two.name and one.cache_identity() != two.cache_identity()


def test_a_copy_of_the_same_file_shares_answers(tmp_path: Path) -> None:
    first = gguf_like(tmp_path / "a" / "model.gguf", os.urandom(5000))
    copy = gguf_like(tmp_path / "b" / "model.gguf", first.read_bytes()[4:])
    assert LocalModel(first).cache_identity() == LocalModel(copy).cache_identity()


def test_a_changed_file_gets_a_new_identity(tmp_path: Path) -> None:
    path = gguf_like(tmp_path / "model.gguf", b"\x01" * 4096)
    before = LocalModel(path).cache_identity()
    gguf_like(path, b"\x03" * 4096)
    os.utime(path, ns=(path.stat().st_atime_ns, path.stat().st_mtime_ns + 10**9))
    assert LocalModel(path).cache_identity() != before


def test_the_digest_is_hashed_once_and_remembered_on_disk(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = gguf_like(tmp_path / "model.gguf", os.urandom(5000))
    hashed: list[Path] = []
    real = fingerprint._hash
    def spy(p: Path) -> str:
        hashed.append(p)
        return real(p)

    monkeypatch.setattr(fingerprint, "_hash", spy)
    cache = ResponseCache(tmp_path / "cache")
    first = LocalModel(path, cache=cache).cache_identity()
    assert LocalModel(path, cache=cache).cache_identity() == first and len(hashed) == 1
    fingerprint._memo.clear()  # a new process: only the disk remembers
    assert LocalModel(path, cache=cache).cache_identity() == first and len(hashed) == 1


def test_no_cache_means_no_hashing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = gguf_like(tmp_path / "model.gguf", b"\x00" * 100)
    monkeypatch.setattr(fingerprint, "file_digest", lambda *a: pytest.fail("hashed"))
    model = LocalModel(path, cache=False)
    assert model._key(lambda: {"kind": "complete"}) is None


def corrupt_files(folder: Path, real: Path) -> dict[str, Path]:
    """Bad GGUF files: random bytes, a GGUF header and garbage, a truncated real model, empty."""
    head = real.read_bytes()[:3_000_000]
    files = {"random": os.urandom(50_000), "magic": b"GGUF" + os.urandom(50_000),
             "truncated": head, "empty": b""}
    out = {}
    for name, data in files.items():
        out[name] = folder / f"{name}.gguf"
        out[name].write_bytes(data)
    return out


def test_a_corrupt_gguf_is_a_usage_error(tmp_path: Path, gguf: Path) -> None:
    for name, path in corrupt_files(tmp_path, gguf).items():
        model = LocalModel(path, cache=False)
        with pytest.raises(UsageError) as err:
            model.complete(HELLO)
        message = str(err.value)
        assert path.name in message and "\n" not in message, name
        assert model.usage.failed_calls == 1 and model._llm is None


def test_a_corrupt_gguf_on_the_command_line_is_one_line_and_exit_2(
    tmp_path: Path, gguf: Path
) -> None:
    bad = corrupt_files(tmp_path, gguf)["magic"]
    p = subprocess.run([sys.executable, "-m", "onsite", "run", "Find the apple", "--planner",
                        "hybrid", "--knowledge", "paper_tables", "--model", f"local:{bad}"],
                       capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert p.returncode == 2, p.stderr[-800:]
    assert p.stderr.startswith("error: --model: cannot load magic.gguf") and p.stderr.count("\n") == 1
