"""A fleet's own certificate authority and one certificate per process (``onsite fleet keys``).

Every certificate is signed by the fleet's CA and names its holder in its common name:
``robot-<id>`` for a robot, ``coordinator``, ``world`` and ``router``; the router's ACL grants
each name its own keys (``acl``). Keys are EC P-256; private keys are written 0600. The CA's key
stays on the machine that made the keys: it signs new certificates, it is never copied.
"""

from __future__ import annotations

import datetime
import ipaddress
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from onsite import files

if TYPE_CHECKING:
    from cryptography import x509
    from cryptography.hazmat.primitives.asymmetric.ec import EllipticCurvePrivateKey

VALID_DAYS = 825
"""How long a certificate is valid (the longest leaf lifetime browsers accept)."""
ROLES = ("coordinator", "world", "router")


def robot_name(robot: str) -> str:
    """The common name of robot ``robot``'s certificate."""
    return f"robot-{robot}"


@dataclass(frozen=True)
class Pem:
    """A certificate and its private key, PEM-encoded."""

    cert: bytes
    key: bytes


def write_private(path: Path, data: bytes) -> None:
    """Write a secret (a private key, a config holding one) readable by its owner only (0600),
    atomically and never through a symbolic link (a new file replaces the old, mode and all)."""
    files.write_atomic(path, data, "private file", mode=files.PRIVATE)


def _new_key() -> EllipticCurvePrivateKey:
    from cryptography.hazmat.primitives.asymmetric import ec

    return ec.generate_private_key(ec.SECP256R1())


def _key_pem(key: EllipticCurvePrivateKey) -> bytes:
    from cryptography.hazmat.primitives import serialization

    return key.private_bytes(serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8,
                             serialization.NoEncryption())


def _name(common_name: str) -> x509.Name:
    from cryptography import x509
    from cryptography.x509.oid import NameOID

    return x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, common_name)])


def _builder(subject: str, issuer: x509.Name, key: EllipticCurvePrivateKey) -> x509.CertificateBuilder:
    from cryptography import x509

    now = datetime.datetime.now(datetime.UTC)
    return (x509.CertificateBuilder().subject_name(_name(subject)).issuer_name(issuer)
            .public_key(key.public_key()).serial_number(x509.random_serial_number())
            .not_valid_before(now - datetime.timedelta(minutes=5))
            .not_valid_after(now + datetime.timedelta(days=VALID_DAYS)))


def ca_name(fleet: str) -> str:
    return f"onsite fleet {fleet} CA"


def new_ca(fleet: str) -> Pem:
    """A fleet's self-signed CA (it signs leaf certificates only)."""
    from cryptography import x509
    from cryptography.hazmat.primitives import hashes

    key = _new_key()
    usage = x509.KeyUsage(digital_signature=True, key_cert_sign=True, crl_sign=True,
                          content_commitment=False, key_encipherment=False, data_encipherment=False,
                          key_agreement=False, encipher_only=False, decipher_only=False)
    cert = (_builder(ca_name(fleet), _name(ca_name(fleet)), key)
            .add_extension(x509.BasicConstraints(ca=True, path_length=0), critical=True)
            .add_extension(usage, critical=True)
            .add_extension(x509.SubjectKeyIdentifier.from_public_key(key.public_key()), critical=False)
            .sign(key, hashes.SHA256()))
    return Pem(cert=_cert_pem(cert), key=_key_pem(key))


def _cert_pem(cert: x509.Certificate) -> bytes:
    from cryptography.hazmat.primitives import serialization

    return cert.public_bytes(serialization.Encoding.PEM)


def _san(hosts: list[str]) -> x509.SubjectAlternativeName:
    """Host names and addresses the certificate is valid for (a router's, checked by clients)."""
    from cryptography import x509

    names: list[x509.GeneralName] = []
    for host in dict.fromkeys(["localhost", "127.0.0.1", *hosts]):
        try:
            names.append(x509.IPAddress(ipaddress.ip_address(host)))
        except ValueError:
            names.append(x509.DNSName(host))
    return x509.SubjectAlternativeName(names)


def new_leaf(ca: Pem, name: str, hosts: list[str]) -> Pem:
    """A certificate for ``name`` signed by ``ca``, for both ends of a TLS link."""
    from cryptography import x509
    from cryptography.hazmat.primitives import hashes, serialization
    from cryptography.x509.oid import ExtendedKeyUsageOID

    ca_key = serialization.load_pem_private_key(ca.key, password=None)
    ca_cert = x509.load_pem_x509_certificate(ca.cert)
    key = _new_key()
    usage = x509.ExtendedKeyUsage([ExtendedKeyUsageOID.SERVER_AUTH, ExtendedKeyUsageOID.CLIENT_AUTH])
    cert = (_builder(name, ca_cert.subject, key)
            .add_extension(x509.BasicConstraints(ca=False, path_length=None), critical=True)
            .add_extension(_san(hosts), critical=False)
            .add_extension(usage, critical=False)
            .add_extension(x509.AuthorityKeyIdentifier.from_issuer_public_key(
                ca_cert.public_key()), critical=False)  # type: ignore[arg-type]
            .sign(ca_key, hashes.SHA256()))  # type: ignore[arg-type]
    return Pem(cert=_cert_pem(cert), key=_key_pem(key))


def common_name(cert: bytes) -> str:
    """The common name a PEM certificate names."""
    from cryptography import x509
    from cryptography.x509.oid import NameOID

    attrs = x509.load_pem_x509_certificate(cert).subject.get_attributes_for_oid(NameOID.COMMON_NAME)
    return str(attrs[0].value) if attrs else ""


def load_pem(folder: Path, name: str) -> Pem | None:
    """``name.crt`` and ``name.key`` in ``folder``, or None when either is missing."""
    cert, key = folder / f"{name}.crt", folder / f"{name}.key"
    if not cert.is_file() or not key.is_file():
        return None
    return Pem(cert=cert.read_bytes(), key=key.read_bytes())


def save_pem(folder: Path, name: str, pem: Pem) -> None:
    """The certificate (readable) and its private key (0600) as ``name.crt`` / ``name.key``."""
    files.write_atomic(folder / f"{name}.crt", pem.cert, "certificate")
    write_private(folder / f"{name}.key", pem.key)
