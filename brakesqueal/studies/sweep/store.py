"""The resumable Parquet store of a sweep: one part file per finished task, written atomically.

Layout of ``DIR/points/``::

    _study.json          the sweep spec (as_dict), its fingerprint, the package version
    part-<first point>-<n>.parquet   rows of finished points; the same JSON in the file's
                                     key-value metadata (key ``brakesqueal.sweep``)

A part is written to a hidden temporary file in the folder and renamed into place
(``os.replace``, atomic on POSIX), so an interrupted study (Ctrl-C, a killed process) leaves
only whole parts (pyarrow's dataset reader skips names starting with '_' or '.', so
``pyarrow.parquet.read_table("DIR/points")`` reads the whole store). :meth:`SweepStore.done` reads the point ids back
and a resumed study skips them; a store made by another spec (fingerprint) is refused. Columns: ``point``, one per
axis key, ``status`` ('ok' / 'error'), ``error``, ``worker``, ``cpu_s`` and the analysis columns of
:mod:`brakesqueal.studies.sweep.points`.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from ... import __version__
from ...errors import ParameterError
from .points import CEA_COLUMNS, NONLINEAR_COLUMNS
from .spec import SweepSpec

__all__ = ["SweepStore", "METADATA_KEY", "schema_of"]

METADATA_KEY = b"brakesqueal.sweep"
_KINDS = {
    "f": pa.float64(),
    "i": pa.int64(),
    "b": pa.bool_(),
    "s": pa.string(),
    "lf": pa.list_(pa.float64()),
    "ls": pa.list_(pa.string()),
}


def schema_of(spec: SweepSpec) -> pa.Schema:
    """The store's columns for ``spec`` (module docstring).

    Parameters
    ----------
    spec : SweepSpec
        The sweep.

    Returns
    -------
    pyarrow.Schema
    """
    cols = CEA_COLUMNS if spec.analysis == "cea" else NONLINEAR_COLUMNS
    axes = [pa.field(a.key, pa.float64() if a.numeric else pa.string()) for a in spec.axes]
    fields = [
        pa.field("point", pa.int64()),
        *axes,
        pa.field("status", pa.string()),
        pa.field("error", pa.string()),
        pa.field("worker", pa.string()),
        pa.field("cpu_s", pa.float64()),
    ]
    fields += [pa.field(name, _KINDS[kind]) for name, kind in cols]
    return pa.schema(fields)


class SweepStore:
    """The folder ``path`` holding the parts of one sweep (module docstring)."""

    def __init__(self, path: str | Path, spec: SweepSpec):
        self.path = Path(path)
        self.spec = spec
        self.schema = schema_of(spec)
        self.info = {"spec": spec.as_dict(), "fingerprint": spec.fingerprint(), "brakesqueal_version": __version__}
        self._meta = {METADATA_KEY: json.dumps(self.info, default=str).encode()}

    @classmethod
    def open(cls, path: str | Path, spec: SweepSpec) -> "SweepStore":
        """Create the store, or reopen one of the same spec (another spec is refused)."""
        store = cls(path, spec)
        study = store.path / "_study.json"
        if study.is_file():
            old = json.loads(study.read_text())
            if old.get("fingerprint") != store.info["fingerprint"]:
                raise ParameterError(
                    "--out",
                    str(store.path.parent),
                    "holds a sweep of another spec (base, design, "
                    "axes, analysis or options differ); choose a new folder or remove it",
                )
        elif store.path.exists() and any(store.path.iterdir()):
            raise ParameterError("--out", str(store.path.parent), "has a points/ folder that is not a sweep store")
        else:
            store.path.mkdir(parents=True, exist_ok=True)
            _atomic_write(study, json.dumps(store.info, indent=2, default=str).encode())
        return store

    def parts(self) -> list[Path]:
        return sorted(self.path.glob("part-*.parquet"))

    def done(self) -> set[int]:
        """Point ids already stored."""
        ids: set[int] = set()
        for p in self.parts():
            ids.update(pq.read_table(p, columns=["point"]).column("point").to_pylist())
        return ids

    def write(self, rows: list[dict]) -> Path:
        """Store the rows of one finished task (atomically, module docstring)."""
        cols = {f.name: [r.get(f.name) for r in rows] for f in self.schema}
        table = pa.table(cols, schema=self.schema).replace_schema_metadata(self._meta)
        first = min(r["point"] for r in rows)
        target = self.path / f"part-{first:09d}-{len(rows):05d}.parquet"
        fd, tmp = tempfile.mkstemp(prefix=".part-", suffix=".tmp", dir=self.path)
        os.close(fd)
        try:
            pq.write_table(table, tmp)
            os.replace(tmp, target)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        return target

    def read(self) -> pa.Table:
        """All stored rows, sorted by point (the store's schema, metadata kept)."""
        parts = [pq.read_table(p, schema=self.schema) for p in self.parts()]
        table = pa.concat_tables(parts) if parts else self.schema.empty_table()
        table = table.sort_by("point")
        return table.replace_schema_metadata(self._meta)


def _atomic_write(path: Path, data: bytes) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    with os.fdopen(fd, "wb") as fh:
        fh.write(data)
    os.replace(tmp, path)
