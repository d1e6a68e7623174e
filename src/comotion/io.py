"""Saving and loading comotion objects: one versioned, checksummed JSON file per object.

Every saved object has ``to_dict()`` (its full state: constructor arguments and learned
attributes) and a classmethod ``from_dict(data)`` that rebuilds it and validates what it is
given (a :class:`~comotion.dmp.DMP`, a :class:`~comotion.coupling.CouplingILC` with its
learned term, an :class:`~comotion.spatial.ObjectLocationMemory`, ...). :func:`save_skill`
writes such an object, or a mapping of names to such objects, with JSON metadata;
:func:`load_skill` reads it back. Objects nested in a state (the DMPs of a cooperative skill)
are saved the same way, each under the PUBLIC path of its class (``comotion.dmp:DMP``).

Arrays are stored as base64 of their raw bytes and floats as hex, so a load gives back exactly
what was saved, NaN included. The file carries a SHA-256 checksum of its content, writes are
atomic (a crash leaves the previous file intact), and a load raises
:class:`~comotion.FileFormatError` with a one-line message on any problem: the structure and the
size of every entry are checked before anything is allocated (at most :data:`MAX_DEPTH` levels
of nesting, :data:`MAX_ARRAY_ELEMENTS` elements per array, :data:`MAX_FILE_BYTES` per file).

A checksum detects damage, not deliberate edits: whoever edits a file can recompute it. A robot
that must run only skills its operator released signs them with its key: ``save_skill(...,
key=)`` or :func:`sign_skill` add an HMAC-SHA256 signature, and ``load_skill(..., key=)``
refuses an unsigned file, a file signed with another key and any edit (see :func:`sign_skill`
for exactly what is signed). Loaded without a key, a signed file loads like any other.

Files of format version 1 (which recorded private class paths and ``get_params`` content) keep
loading; they cannot be signed.
"""

from __future__ import annotations

import base64
import binascii
import hashlib
import hmac
import importlib
import json
import os
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ._errors import ComotionError, FileFormatError, InvalidInputError
from ._fileio import atomic_write_text

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "MAX_ARRAY_ELEMENTS",
    "MAX_DEPTH",
    "MAX_FILE_BYTES",
    "MIN_KEY_BYTES",
    "SIGNATURE_ALGORITHM",
    "key_id",
    "load_metadata",
    "load_skill",
    "save_skill",
    "sign_skill",
]

FORMAT = "comotion-skill"
FORMAT_VERSION = 2
READABLE_VERSIONS = (1, 2)
MAX_FILE_BYTES = 256 * 2**20
MAX_ARRAY_ELEMENTS = 10_000_000
MAX_DEPTH = 48
MIN_KEY_BYTES = 16
SIGNATURE_ALGORITHM = "HMAC-SHA256"
# Prefixed to the signed bytes so that a skill signature is never a valid MAC of anything else
# the same key authenticates (the robot loop's datagrams).
_SIGNATURE_CONTEXT = b"comotion-skill signature\n"
_SIGNATURE_KEYS = frozenset({"alg", "key_id", "mac"})
_HEX = re.compile(r"[0-9a-f]*")
_MAX_NDIM = 8
_DTYPES = frozenset({"<f8", "<i8", "|b1"})
_PUBLIC_MODULE = re.compile(r"comotion(\.[a-z][a-z0-9]*)*")
# Version-1 files stored get_params() output; these keys were renamed since.
_V1_RENAMED = {
    "TimeDMP": {"duration": "execution_time"},
    "CooperativeDMP": {"duration": "epoch_time"},
}
# ... and these keys were added since, with the value that keeps version 1's behaviour.
_V1_ADDED = {"ForceCoupling": {"c_rotation": None}}


def _migrate_v1(class_name: str, data: dict[str, Any]) -> dict[str, Any]:
    """A version-1 state in today's keys and meanings.

    Version 1 had no automatic sub-stepping: an ``int_dt`` left out was stored as ``dt`` (one
    sub-step). It becomes None (automatic), which gives that same single sub-step wherever it
    was stable, and a stable integration where it was not.
    """
    renamed = _V1_RENAMED.get(class_name, {})
    data = {**_V1_ADDED.get(class_name, {}),
            **{renamed.get(key, key): item for key, item in data.items()}}
    if "int_dt" in data and data.get("int_dt") == data.get("dt"):
        data["int_dt"] = None
    return data


# -- saving --------------------------------------------------------------------------------
def save_skill(
    path: str | os.PathLike[str], skill: Any, *, metadata: Mapping[str, Any] | None = None,
    key: bytes | None = None,
) -> Path:
    """Save ``skill`` (a comotion object or a mapping of names to them) to ``path`` atomically.

    Parameters
    ----------
    path : path-like
        The file to write (JSON).
    skill : object or mapping
        An object with ``to_dict()`` and ``from_dict()``, or a non-empty mapping of names to such
        objects (a DMP together with its learned coupling term).
    metadata : mapping, optional
        JSON types (and arrays) stored beside the skill, read by :func:`load_metadata`.
    key : bytes, optional
        The robot's key (at least :data:`MIN_KEY_BYTES` bytes, e.g. from
        :func:`comotion.robot.read_key`): the file is signed with it, as by :func:`sign_skill`.

    Returns
    -------
    Path
        The path written.
    """
    if key is not None:
        key = _check_key(key)
    if isinstance(skill, Mapping):
        if not skill:
            raise InvalidInputError("skill must not be an empty mapping")
        content: Any = {"__dict__": {str(k): _encode_object(v) for k, v in skill.items()}}
    else:
        content = _encode_object(skill)
    if metadata is not None and not isinstance(metadata, Mapping):
        raise InvalidInputError(f"metadata must be a mapping, got {type(metadata).__name__}")
    document = {
        "format": FORMAT,
        "version": FORMAT_VERSION,
        "metadata": _encode(dict(metadata or {})),
        "content": content,
    }
    document["checksum"] = _checksum(document, "content")
    if key is not None:
        document["signature"] = _signature(document, key)
    return atomic_write_text(path, json.dumps(document, indent=1))


def sign_skill(path: str | os.PathLike[str], key: bytes, *,
               out: str | os.PathLike[str] | None = None) -> Path:
    """Sign the skill file at ``path`` with ``key``: in place, or written to ``out``.

    The file is read and checked as by :func:`load_skill` (checksum, structure, every object's
    state) and written back atomically with the same content, keeping the permissions of the
    file it replaces, plus ``"signature": {"alg": "HMAC-SHA256", "key_id": ..., "mac": ...}``
    (a signature already there is replaced).

    What is signed: ``mac`` is the hex HMAC-SHA256 under ``key`` of the bytes
    ``b"comotion-skill signature\\n"`` followed by the same canonical bytes the checksum is
    the SHA-256 of: the UTF-8 JSON of ``{"content": ..., "metadata": ..., "version": 2}`` with
    sorted keys and no whitespace. So the signature covers the format version, the metadata and
    the whole content, including the public class path of every object in it
    (``"__object__": "comotion.dmp:DMP"``) and every state value; it does not cover the
    ``checksum`` (derived from the same bytes), the ``format`` name (any other value is not a
    skill file) or the JSON layout. A signature moved to another file, or kept under an edited
    and re-checksummed content, does not match. ``key_id`` (:func:`key_id`) names the key
    in the messages of a mismatch.

    Parameters
    ----------
    path : path-like
        A skill file of format version 2.
    key : bytes
        The robot's key, at least :data:`MIN_KEY_BYTES` bytes.
    out : path-like, optional
        Where to write the signed file (default: ``path`` itself).

    Returns
    -------
    Path
        The path written.

    Raises
    ------
    FileFormatError
        If the file does not load, or is of format version 1 (load it and save it again).
    """
    key = _check_key(key)
    path = Path(path)
    document = _read_document(path, None)
    if document["version"] != FORMAT_VERSION:
        raise FileFormatError(
            f"skill file {path} has format version {document['version']}; only version"
            f" {FORMAT_VERSION} files can be signed (load it and save it again)")
    reader = _Reader(path, document["version"])
    reader.decode(document["metadata"], "metadata")
    reader.decode(document["content"], "content")
    document["signature"] = _signature(document, key)
    return atomic_write_text(path if out is None else out, json.dumps(document, indent=1))


def key_id(key: bytes) -> str:
    """The first 8 hex digits of the SHA-256 of ``key``: names a key without revealing it."""
    return hashlib.sha256(_check_key(key)).hexdigest()[:8]


def _check_key(key: Any) -> bytes:
    if not isinstance(key, bytes):
        raise InvalidInputError(
            f"key must be bytes (see comotion.robot.read_key), got {type(key).__name__}")
    if len(key) < MIN_KEY_BYTES:
        raise InvalidInputError(
            f"key holds {len(key)} bytes, a signing key needs at least {MIN_KEY_BYTES}")
    return key


def _mac(document: Mapping[str, Any], key: bytes) -> str:
    message = _SIGNATURE_CONTEXT + _canonical(document, "content")
    return hmac.new(key, message, hashlib.sha256).hexdigest()


def _signature(document: Mapping[str, Any], key: bytes) -> dict[str, str]:
    return {"alg": SIGNATURE_ALGORITHM, "key_id": key_id(key), "mac": _mac(document, key)}


def _encode(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        array = np.ascontiguousarray(value)
        if array.dtype.str not in _DTYPES:
            raise InvalidInputError(
                f"cannot save an array of dtype {array.dtype} (float64, int64 or bool expected)")
        return {"__ndarray__": base64.b64encode(array.tobytes()).decode("ascii"),
                "dtype": array.dtype.str, "shape": list(array.shape)}
    if isinstance(value, Mapping):
        return {"__dict__": {str(k): _encode(v) for k, v in value.items()}}
    if isinstance(value, (list, tuple)):
        return {"__list__": [_encode(v) for v in value], "tuple": isinstance(value, tuple)}
    if isinstance(value, (np.floating, float)):
        return {"__float__": float(value).hex()}
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if value is None or isinstance(value, (bool, int, str)):
        return value
    if _is_savable(type(value)):
        return _encode_object(value)
    raise InvalidInputError(f"cannot save a value of type {type(value).__name__} in a skill file")


def _is_savable(cls: type) -> bool:
    return callable(getattr(cls, "to_dict", None)) and callable(getattr(cls, "from_dict", None))


def _encode_object(obj: Any) -> dict[str, Any]:
    return {"__object__": _public_path(type(obj)), "state": _encode(obj.to_dict())}


def _public_path(cls: type) -> str:
    """``comotion.<package>:<Class>``: the public package that exports ``cls``."""
    parts = cls.__module__.split(".")
    public = []
    for part in parts:
        if part.startswith("_"):
            break
        public.append(part)
    module_name = ".".join(public)
    if parts[0] == "comotion" and _is_savable(cls):
        module = importlib.import_module(module_name)
        if cls.__name__ in getattr(module, "__all__", ()) and getattr(module, cls.__name__) is cls:
            return f"{module_name}:{cls.__name__}"
    raise InvalidInputError(
        "skill must be a public comotion object with to_dict() and from_dict(), got"
        f" {cls.__name__}")


def _canonical(document: Mapping[str, Any], content_key: str) -> bytes:
    """What the checksum and the signature cover: the version (from format 2 on), the metadata
    and the content, as compact JSON with sorted keys."""
    keys = ("metadata", content_key) if content_key == "skill" else (
        "version", "metadata", content_key)
    canonical = json.dumps({k: document[k] for k in keys}, sort_keys=True, separators=(",", ":"))
    return canonical.encode("utf-8")


def _checksum(document: Mapping[str, Any], content_key: str) -> str:
    return hashlib.sha256(_canonical(document, content_key)).hexdigest()


# -- loading -------------------------------------------------------------------------------
def load_skill(path: str | os.PathLike[str], *, key: bytes | None = None) -> Any:
    """Load what :func:`save_skill` wrote (format version 1 or 2).

    Parameters
    ----------
    path : path-like
        The skill file.
    key : bytes, optional
        The robot's key: the file must then carry a signature made with it that matches its
        content (see :func:`sign_skill`). Without a key a signed file loads like an unsigned
        one (its checksum and the form of its signature are still checked).

    Raises
    ------
    FileFormatError
        On any problem (missing, unreadable, corrupt, unknown version, bad structure or
        state; under a key, not signed or a signature that does not match), with a one-line
        message naming the file and the offending field.
    """
    key = None if key is None else _check_key(key)
    path = Path(path)
    document = _read_document(path, key)
    reader = _Reader(path, document["version"])
    return reader.decode(document[reader.content_key], reader.content_key)


def load_metadata(path: str | os.PathLike[str], *, key: bytes | None = None) -> dict[str, Any]:
    """The metadata stored with a skill file (``key`` and errors as :func:`load_skill`)."""
    key = None if key is None else _check_key(key)
    path = Path(path)
    document = _read_document(path, key)
    metadata = _Reader(path, document["version"]).decode(document["metadata"], "metadata")
    if not isinstance(metadata, dict):
        raise FileFormatError(f"skill file {path} is corrupt (metadata is not a mapping)")
    return metadata


def _read_document(path: Path, key: bytes | None) -> dict[str, Any]:
    try:
        if path.stat().st_size > MAX_FILE_BYTES:
            raise FileFormatError(f"skill file {path} is larger than {MAX_FILE_BYTES} bytes")
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise FileFormatError(f"skill file {path} does not exist") from None
    except (OSError, UnicodeDecodeError) as error:
        raise FileFormatError(f"cannot read skill file {path}: {_one_line(error)}") from None
    try:
        document = json.loads(text)
    except json.JSONDecodeError as error:
        raise FileFormatError(f"skill file {path} is corrupt (not JSON: {error.msg})") from None
    except (RecursionError, ValueError):  # deep nesting; integers beyond Python's digit limit
        raise FileFormatError(f"skill file {path} is corrupt (nesting or numbers too large)"
                              ) from None
    if not isinstance(document, dict) or document.get("format") != FORMAT:
        raise FileFormatError(f"{path} is not a comotion skill file")
    version = document.get("version")
    if type(version) is not int or version not in READABLE_VERSIONS:
        raise FileFormatError(
            f"skill file {path} has format version {_short(version)}; this comotion reads"
            f" versions {', '.join(map(str, READABLE_VERSIONS))}")
    content_key = "skill" if version == 1 else "content"
    missing = {"metadata", content_key, "checksum"} - set(document)
    if missing:
        raise FileFormatError(f"skill file {path} is corrupt (missing {sorted(missing)})")
    _check_depth(path, document)
    if document["checksum"] != _checksum(document, content_key):
        raise FileFormatError(f"skill file {path} is corrupt (checksum mismatch)")
    _check_signature(path, document, key)
    return document


def _check_signature(path: Path, document: dict[str, Any], key: bytes | None) -> None:
    """The signature's form whenever there is one; under a key, that it is there and matches."""
    signature = document.get("signature")
    if "signature" in document:
        _check_signature_form(path, document["version"], signature)
    if key is None:
        return
    if signature is None:
        raise FileFormatError(
            f"skill file {path} is not signed; sign it with `comotion skill sign`")
    own = key_id(key)
    matches = hmac.compare_digest(signature["mac"], _mac(document, key))
    if not matches or signature["key_id"] != own:
        raise FileFormatError(
            f"skill file {path}: the signature does not match (edited, or signed with another"
            f" key: key id {signature['key_id']}, this key's id {own})")


def _check_signature_form(path: Path, version: int, signature: Any) -> None:
    def corrupt(problem: str) -> FileFormatError:
        return FileFormatError(f"skill file {path} is corrupt (signature: {problem})")

    if version != FORMAT_VERSION:
        raise corrupt(f"a version-{version} file cannot be signed")
    if not isinstance(signature, dict) or set(signature) != _SIGNATURE_KEYS:
        keys = sorted(signature) if isinstance(signature, dict) else signature
        raise corrupt(f"{_short(keys)}, expected keys {sorted(_SIGNATURE_KEYS)}")
    if signature["alg"] != SIGNATURE_ALGORITHM:
        raise corrupt(f"algorithm {_short(signature['alg'])}, expected {SIGNATURE_ALGORITHM!r}")
    for name, digits in (("key_id", 8), ("mac", 64)):
        value = signature[name]
        if not isinstance(value, str) or len(value) != digits or not _HEX.fullmatch(value):
            raise corrupt(f"{name} {_short(value)} is not {digits} lower-case hex digits")


def _check_depth(path: Path, document: Any) -> None:
    stack = [(document, 0)]
    while stack:
        value, depth = stack.pop()
        if depth > MAX_DEPTH:
            raise FileFormatError(f"skill file {path} is nested deeper than {MAX_DEPTH} levels")
        children = value.values() if isinstance(value, dict) else (
            value if isinstance(value, list) else ())
        stack.extend((child, depth + 1) for child in children)


class _Reader:
    """Decodes the tagged JSON of one file, naming the field of every problem."""

    def __init__(self, path: Path, version: int) -> None:
        self.path = path
        self.version = version
        self.content_key = "skill" if version == 1 else "content"

    def fail(self, where: str, problem: str) -> FileFormatError:
        return FileFormatError(_one_line(f"skill file {self.path}: {where}: {problem}"))

    def decode(self, value: Any, where: str) -> Any:
        if isinstance(value, list):
            raise self.fail(where, "a bare JSON list (tagged entries expected)")
        if not isinstance(value, dict):
            return value
        tags = [key for key in ("__ndarray__", "__float__", "__dict__", "__list__",
                                "__object__", "__skill__") if key in value]
        if len(tags) != 1:
            raise self.fail(where, f"unknown entry with keys {_short(sorted(value))}")
        tag = tags[0]
        if tag == "__ndarray__":
            return self._array(value, where)
        if tag == "__float__":
            return self._float(value, where)
        if tag == "__dict__":
            return self._dict(value, where)
        if tag == "__list__":
            return self._list(value, where)
        return self._object(value, where)

    def _expect_keys(self, entry: dict[str, Any], keys: set[str], where: str) -> None:
        if set(entry) != keys:
            raise self.fail(where, f"entry keys {_short(sorted(entry))}, expected {sorted(keys)}")

    def _array(self, entry: dict[str, Any], where: str) -> np.ndarray:
        self._expect_keys(entry, {"__ndarray__", "dtype", "shape"}, where)
        data, dtype, shape = entry["__ndarray__"], entry["dtype"], entry["shape"]
        if not isinstance(dtype, str) or dtype not in _DTYPES:
            raise self.fail(where, f"array dtype {_short(dtype)} (one of {sorted(_DTYPES)})")
        if (not isinstance(shape, list) or len(shape) > _MAX_NDIM
                or not all(type(n) is int and n >= 0 for n in shape)):
            raise self.fail(where, f"array shape {_short(shape)} (up to {_MAX_NDIM} sizes >= 0)")
        size = 1
        for n in shape:
            size *= n
        if size > MAX_ARRAY_ELEMENTS:
            raise self.fail(where, f"array of {size} elements (at most {MAX_ARRAY_ELEMENTS})")
        n_bytes = size * np.dtype(dtype).itemsize
        if not isinstance(data, str) or len(data) != 4 * ((n_bytes + 2) // 3):
            raise self.fail(where, f"array data is not {n_bytes} bytes of base64")
        try:
            raw = base64.b64decode(data, validate=True)
        except (binascii.Error, ValueError):
            raise self.fail(where, "array data is not base64") from None
        if len(raw) != n_bytes:
            raise self.fail(where, f"array data is not {n_bytes} bytes of base64")
        return np.frombuffer(raw, dtype=np.dtype(dtype)).reshape(shape).copy()

    def _float(self, entry: dict[str, Any], where: str) -> float:
        self._expect_keys(entry, {"__float__"}, where)
        try:
            return float.fromhex(entry["__float__"])
        except (TypeError, ValueError, OverflowError):
            raise self.fail(where, f"float {_short(entry['__float__'])} is not hex") from None

    def _dict(self, entry: dict[str, Any], where: str) -> dict[str, Any]:
        self._expect_keys(entry, {"__dict__"}, where)
        items = entry["__dict__"]
        if not isinstance(items, dict):
            raise self.fail(where, "a __dict__ entry that is not a JSON object")
        return {key: self.decode(item, f"{where}.{key}") for key, item in items.items()}

    def _list(self, entry: dict[str, Any], where: str) -> list[Any] | tuple[Any, ...]:
        if not {"__list__"} <= set(entry) <= {"__list__", "tuple"}:
            raise self.fail(where, f"entry keys {_short(sorted(entry))}")
        items, is_tuple = entry["__list__"], entry.get("tuple", False)
        if not isinstance(items, list) or not isinstance(is_tuple, bool):
            raise self.fail(where, "a __list__ entry that is not a JSON list with a bool tuple")
        decoded = [self.decode(item, f"{where}[{i}]") for i, item in enumerate(items)]
        return tuple(decoded) if is_tuple else decoded

    def _object(self, entry: dict[str, Any], where: str) -> Any:
        if self.version == 1:
            self._expect_keys(entry, {"__skill__", "params"}, where)
            kind, state = entry["__skill__"], entry["params"]
        else:
            self._expect_keys(entry, {"__object__", "state"}, where)
            kind, state = entry["__object__"], entry["state"]
        cls = self._class(kind, where)
        data = self.decode(state, f"{where}({cls.__name__})")
        if not isinstance(data, dict):
            raise self.fail(where, f"the state of {cls.__name__} is not a mapping")
        if self.version == 1:
            data = _migrate_v1(cls.__name__, data)
        try:
            return cls.from_dict(data)
        except ComotionError as error:
            raise self.fail(f"{where}({cls.__name__})", str(error)) from None
        except (TypeError, ValueError, KeyError, IndexError, AttributeError,
                OverflowError) as error:  # a state from_dict did not foresee: still this error
            raise self.fail(f"{where}({cls.__name__})",
                            f"invalid state ({type(error).__name__}: {error})") from None

    def _class(self, kind: Any, where: str) -> type:
        if not isinstance(kind, str) or kind.count(":") != 1:
            raise self.fail(where, f"unknown kind {_short(kind)}")
        module_name, class_name = kind.split(":")
        if self.version == 1:  # version 1 recorded the private module (comotion.dmp._dmp)
            module_name = module_name.split("._")[0]
        if not _PUBLIC_MODULE.fullmatch(module_name):
            raise self.fail(where, f"unknown kind {_short(kind)}")
        try:
            module = importlib.import_module(module_name)
        except ImportError:
            raise self.fail(where, f"unknown kind {_short(kind)}") from None
        cls = getattr(module, class_name, None) if class_name in getattr(
            module, "__all__", ()) else None
        if not isinstance(cls, type) or not _is_savable(cls):
            raise self.fail(where, f"unknown kind {_short(kind)}")
        return cls


def _short(value: Any, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else f"{text[:limit]}..."


def _one_line(message: Any) -> str:
    return str(message).replace("\r", "\\r").replace("\n", "\\n")
