"""`onsite tasks` against the real service, and `onsite serve`'s refusals: each bad input one
line and exit code 2, nothing started and no database overwritten."""

from __future__ import annotations

import json
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest
from served import Served, free_port, wait_for

from onsite.cli import run_cli
from onsite.errors import OnsiteError
from onsite.service.client import Client


@pytest.fixture
def using(service: Served, monkeypatch: pytest.MonkeyPatch) -> Served:
    monkeypatch.setenv("ONSITE_SERVE_URL", service.url)
    monkeypatch.setenv("ONSITE_SERVE_TOKEN", service.token)
    return service


def _json(capsys: pytest.CaptureFixture[str], *args: str) -> object:
    assert run_cli([*args, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_submit_watch_show_list_and_cancel(using: Served, capsys: pytest.CaptureFixture[str]) -> None:
    task = _json(capsys, "tasks", "submit", "Find the fruits juice.")
    assert isinstance(task, dict)
    assert run_cli(["tasks", "watch", str(task["id"])]) == 0
    watched = capsys.readouterr().out
    assert f"task {task['id']}: succeeded" in watched
    assert run_cli(["tasks", "show", str(task["id"])]) == 0
    shown = capsys.readouterr().out
    assert "s1 -> robot1" in shown and "fruits_juice: delivered" in shown
    listed = _json(capsys, "tasks", "list", "--state", "succeeded")
    assert isinstance(listed, list) and task["id"] in [t["id"] for t in listed]
    assert run_cli(["tasks", "cancel", str(task["id"])]) == 2
    assert "409" in capsys.readouterr().err


def test_the_token_file_is_private(service: Served) -> None:
    assert (service.data / "token").stat().st_mode & 0o777 == 0o600


@pytest.mark.parametrize(("args", "says"), [
    (["tasks", "show", "99999"], "404: no task 99999"),
    (["tasks", "submit", "   "], "the instruction is empty"),
    (["tasks", "list", "--url", "ftp://x"], "http://HOST:PORT"),
])
def test_a_client_mistake_is_one_line(using: Served, capsys: pytest.CaptureFixture[str],
                                      args: list[str], says: str) -> None:
    assert run_cli(args) == 2
    err = capsys.readouterr().err
    assert says in err and err.count("\n") == 1


def test_an_unreachable_service_is_one_line(monkeypatch: pytest.MonkeyPatch,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setenv("ONSITE_SERVE_TOKEN", "t")
    assert run_cli(["tasks", "list", "--url", "http://127.0.0.1:9"]) == 1
    err = capsys.readouterr().err
    assert "cannot reach the service" in err and err.count("\n") == 1


def _serve(capsys: pytest.CaptureFixture[str], data: Path, *args: str) -> tuple[int, str]:
    """`onsite serve` in this process (each case is refused before anything starts): its exit
    code and stderr."""
    code = run_cli(["serve", "--data", str(data), *args])
    return code, capsys.readouterr().err


def test_a_corrupt_database_is_one_line_and_left_as_it_is(tmp_path: Path,
                                                         capsys: pytest.CaptureFixture[str]) -> None:
    db = tmp_path / "tasks.sqlite3"
    db.write_bytes(b"not a database at all" * 100)
    code, err = _serve(capsys, tmp_path)
    assert code == 2 and "not a readable task database" in err
    assert err.count("\n") == 1 and db.read_bytes() == b"not a database at all" * 100


def test_a_newer_database_is_refused_and_left_as_it_is(tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    from onsite.service.store import APPLICATION_ID, SCHEMA_VERSION

    db = tmp_path / "tasks.sqlite3"
    with sqlite3.connect(db) as made:
        made.execute("CREATE TABLE tasks (id INTEGER)")
        made.execute(f"PRAGMA application_id = {APPLICATION_ID}")
        made.execute(f"PRAGMA user_version = {SCHEMA_VERSION + 1}")
    before = db.read_bytes()
    code, err = _serve(capsys, tmp_path)
    assert code == 2 and f"schema version {SCHEMA_VERSION + 1}, newer" in err
    assert db.read_bytes() == before


def test_a_second_service_on_the_same_folder_is_refused(service: Served,
                                                       capsys: pytest.CaptureFixture[str]) -> None:
    code, err = _serve(capsys, service.data)
    pid = (service.data / "serve.pid").read_text().strip()
    assert code == 2 and f"another onsite serve (pid {pid}) uses" in err
    assert service.anonymous().call("GET", "/v1/health")["status"] == "ok"


def test_serve_refuses_a_port_in_use(service: Served, tmp_path: Path,
                                     capsys: pytest.CaptureFixture[str]) -> None:
    code, err = _serve(capsys, tmp_path, "--port", str(service.port))
    assert code == 2 and f"--port: cannot listen on 127.0.0.1:{service.port}" in err


@pytest.mark.parametrize(("args", "says"), [
    (["--host", "0.0.0.0"], "--host: listening on 0.0.0.0 lets other machines in"),
    (["--host", "192.0.2.1", "--tls-cert", "c.pem"], "both a certificate and its key"),
    (["--planner", "nonesuch"], "unknown planner"),
])
def test_serve_refuses_what_it_cannot_do_safely(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                args: list[str], says: str) -> None:
    code, err = _serve(capsys, tmp_path, *args)
    assert code == 2 and says in err and err.count("\n") == 1


def _self_signed(folder: Path) -> tuple[Path, Path]:
    """A certificate for 127.0.0.1 and its key (PEM files), as a user's own CA would sign."""
    import datetime
    import ipaddress

    from cryptography import x509
    from cryptography.hazmat.primitives import hashes, serialization
    from cryptography.hazmat.primitives.asymmetric import ec
    from cryptography.x509.oid import NameOID

    key = ec.generate_private_key(ec.SECP256R1())
    name = x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, "127.0.0.1")])
    now = datetime.datetime.now(datetime.UTC)
    cert = (x509.CertificateBuilder().subject_name(name).issuer_name(name).public_key(key.public_key())
            .serial_number(x509.random_serial_number()).not_valid_before(now)
            .not_valid_after(now + datetime.timedelta(days=1))
            .add_extension(x509.SubjectAlternativeName([x509.IPAddress(ipaddress.ip_address("127.0.0.1"))]),
                           critical=False)
            .add_extension(x509.BasicConstraints(ca=True, path_length=None), critical=True)
            .sign(key, hashes.SHA256()))
    cert_file, key_file = folder / "cert.pem", folder / "key.pem"
    cert_file.write_bytes(cert.public_bytes(serialization.Encoding.PEM))
    key_file.write_bytes(key.private_bytes(serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8,
                                           serialization.NoEncryption()))
    return cert_file, key_file


def test_a_service_on_a_given_fleet_over_tls(service: Served, tmp_path: Path) -> None:
    """A service on a fleet it did not start (the shared one's), over HTTPS; stopping it leaves
    that fleet up."""
    cert, key = _self_signed(tmp_path)
    state = json.loads((service.root / "cache" / "fleet" / f"{service.name}.json").read_text())
    port = free_port()
    proc = subprocess.Popen(
        [sys.executable, "-m", "onsite", "serve", "--fleet", "--fleet-name", service.name, "--connect",
         state["endpoint"], "--port", str(port), "--tls-cert", str(cert), "--tls-key", str(key),
         "--data", str(tmp_path / "data"), "--planner", "grounded", "--model", "scripted"],
        env=service.env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        anonymous = Client(f"https://127.0.0.1:{port}", "", cafile=str(cert))
        wait_for("the TLS service", lambda: _answers(anonymous), 60, 0.1)
        client = Client(f"https://127.0.0.1:{port}", (tmp_path / "data" / "token").read_text().strip(),
                        cafile=str(cert))
        assert sorted(r["robot"] for r in client.call("GET", "/v1/robots")) == ["robot1", "robot2"]
        with pytest.raises(OnsiteError):
            Client(f"http://127.0.0.1:{port}", "").call("GET", "/v1/health")  # plain HTTP: no answer
    finally:
        proc.terminate()
        _, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, err
    assert len(service.client().call("GET", "/v1/robots")) == 2  # its fleet is not stopped


def _answers(client: Client) -> bool:
    try:
        return bool(client.call("GET", "/v1/health"))
    except OnsiteError:
        return False
