"""The evaluation journal: one JSON line per evaluation (the result folder's
``evaluations.jsonl``, and a multi-case study's journal of single cases, ``cases.jsonl``:
tcsim.study.folder).

Each line is written with one ``os.write`` on a file opened with O_APPEND, then fsync'ed, so a
kill leaves at most one partial last line; that line is dropped when the journal is opened again.
Every record carries the study's fingerprint (a hash of what decides the numbers); a journal of
another study in the same folder is refused rather than silently mixed in.
"""

from __future__ import annotations

import errno
import json
import os
from pathlib import Path

import numpy as np

EVALUATIONS, CASES = "evaluations", "cases"  # the two kinds of journal
# the keys the optimizer's replay, the figures and the report read from each line
RECORD_KEYS = {EVALUATIONS: ("i", "params", "QF", "status", "violation", "simulated", "phi"),
               CASES: ("params", "case", "QF", "status")}


class JournalError(ValueError):
    """A journal that cannot be used: a damaged line, or another study's records."""


class JournalMismatch(JournalError):
    """The journal in the output folder belongs to a study with other settings."""


def _plain(value):
    """JSON fallback for numpy scalars and arrays."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"not JSON serializable: {type(value).__name__}")


def dumps(record: dict) -> str:
    return json.dumps(record, default=_plain, sort_keys=False)


def read_records(path, kind: str | None = None) -> list[dict]:
    """All complete records of a journal file ([] when it does not exist); with ``kind``
    (EVALUATIONS or CASES) each checked for the keys its readers need (RECORD_KEYS), else
    JournalError."""
    path = Path(path)
    if not path.exists():
        return []
    records = []
    with open(path, "rb") as fh:
        data = fh.read()
    complete = data[: data.rfind(b"\n") + 1]
    for n, line in enumerate(complete.splitlines(), 1):
        if line.strip():
            try:
                rec = json.loads(line)
            except (json.JSONDecodeError, UnicodeDecodeError) as exc:
                raise JournalError(f"{path}: line {n} is not a JSON record ({exc}); repair or "
                                   "delete that line, or use another output folder (--out)"
                                   ) from None
            if not isinstance(rec, dict):
                _not_a_record(path, n, f"a JSON {type(rec).__name__}, not a record of keys")
            records.append(rec)
    if kind is not None:
        _check_keys(path, records, kind)
    return records


def check_journal(path, fingerprint: str, kind: str = EVALUATIONS) -> list[dict]:
    """The records of the journal (of ``kind``) at ``path``, all of them written by the study
    of ``fingerprint`` (raises JournalMismatch otherwise); reads only."""
    records = read_records(path)
    for rec in records:
        if rec.get("study") != fingerprint:
            raise JournalMismatch(
                f"{path}: the journal was written by a study with other settings "
                f"(fingerprint {rec.get('study')!r}, this study {fingerprint!r}); "
                "use another output folder (--out) or delete the journal"
            )
    return _check_keys(path, records, kind)


def _check_keys(path, records, kind):
    required = RECORD_KEYS[kind]
    for n, rec in enumerate(records, 1):
        missing = [k for k in required if k not in rec]
        if missing:
            _not_a_record(path, n, f"it lacks {', '.join(missing)}")
        if not isinstance(rec.get("params", []), list) or not all(
                _finite(v) for v in rec.get("params", [])):
            _not_a_record(path, n, "its params are not a list of finite numbers")
        # (a case's value may be NaN: its evaluation is then failed, in evaluations.jsonl)
        if kind == EVALUATIONS and rec.get("QF") is not None and not _finite(rec["QF"]):
            _not_a_record(path, n, f"its QF is {rec['QF']!r}, not a finite number or null")
    return records


def _finite(value) -> bool:
    return (isinstance(value, (int, float)) and not isinstance(value, bool)
            and bool(np.isfinite(value)))


def _not_a_record(path, n, why):
    raise JournalError(f"{path}: record {n} is not an evaluation record ({why}); repair or "
                       "delete that line, or use another output folder (--out)")


class Journal:
    """Append-only journal (of ``kind``) of one study at ``path``."""

    def __init__(self, path, fingerprint: str, kind: str = EVALUATIONS):
        self.path = Path(path)
        self.fingerprint, self.kind = fingerprint, kind
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._drop_partial_line()

    def _drop_partial_line(self):
        if not self.path.exists():
            return
        data = self.path.read_bytes()
        end = data.rfind(b"\n") + 1
        if end != len(data):
            with open(self.path, "r+b") as fh:
                fh.truncate(end)

    def records(self) -> list[dict]:
        return check_journal(self.path, self.fingerprint, self.kind)

    def append(self, record: dict):
        record["study"] = self.fingerprint
        line = (dumps(record) + "\n").encode()
        fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        size = os.fstat(fd).st_size
        try:
            if os.write(fd, line) != len(line):
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
            os.fsync(fd)
        except OSError as exc:  # e.g. a full disk: no partial line left behind
            os.ftruncate(fd, size)
            raise OSError(exc.errno, exc.strerror, str(self.path)) from None
        finally:
            os.close(fd)
