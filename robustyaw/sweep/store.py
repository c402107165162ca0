"""Incremental Parquet storage of a sweep: one file per finished task.

Layout of a sweep directory::

    study.json               the study (plain data), its digest, the task count
    tasks/<task key>.parquet one file per finished task (written atomically)

A task file exists only once its task has finished (it is written to a temporary
name and renamed), so the set of files is the set of finished tasks: an interrupted
sweep resumes by running the others. Each file carries the task's rows plus the
provenance columns :data:`PROVENANCE_COLUMNS` (run id, worker, wall and CPU time).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from robustyaw.errors import RobustYawError
from robustyaw.sweep.study import Study

__all__ = ["SweepError", "SweepStore", "PROVENANCE_COLUMNS"]

#: Columns that describe how a row was computed (not what): left out of comparisons.
PROVENANCE_COLUMNS = ("task", "run_id", "worker", "task_seconds", "task_cpu_seconds")

_FORMAT = "robustyaw-sweep/1"


class SweepError(RobustYawError, ValueError):
    """A sweep cannot run as asked (existing output, mismatching study, bad scheduler)."""


@dataclass(frozen=True)
class SweepStore:
    """A sweep directory (see the module docstring)."""

    root: Path

    @property
    def task_dir(self) -> Path:
        """Where the task files live."""
        return self.root / "tasks"

    @property
    def manifest_path(self) -> Path:
        """``study.json``."""
        return self.root / "study.json"

    def exists(self) -> bool:
        """True if the directory already holds a sweep."""
        return self.manifest_path.is_file()

    def create(self, study: Study, n_tasks: int) -> None:
        """Start a new sweep directory (it must not hold one)."""
        if self.root.exists() and not self.root.is_dir():
            raise SweepError(f"`out` {str(self.root)!r} exists and is not a directory")
        self.task_dir.mkdir(parents=True, exist_ok=True)
        manifest = {"format": _FORMAT, "digest": study.digest(), "n_tasks": n_tasks,
                    "study": study.to_dict()}
        tmp = self.manifest_path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(manifest, indent=1, sort_keys=True), encoding="utf-8")
        os.replace(tmp, self.manifest_path)

    def manifest(self) -> dict[str, Any]:
        """The stored manifest (``format``, ``digest``, ``n_tasks``, ``study``)."""
        try:
            data = json.loads(self.manifest_path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise SweepError(f"`out` {str(self.root)!r}: cannot read study.json: {exc}") from None
        fmt = data.get("format") if isinstance(data, dict) else None
        if fmt != _FORMAT:
            raise SweepError(f"`out` {str(self.root)!r}: study.json is not a robustyaw sweep "
                             f"manifest (format {fmt!r}, expected {_FORMAT!r})")
        return data

    def study(self) -> Study:
        """The stored study."""
        return Study.from_dict(self.manifest()["study"])

    def finished(self) -> set[str]:
        """Keys of the finished tasks."""
        if not self.task_dir.is_dir():
            return set()
        return {p.stem for p in self.task_dir.glob("*.parquet")}

    def task_path(self, key: str) -> Path:
        """File of task ``key``."""
        return self.task_dir / f"{key}.parquet"

    def write(self, key: str, columns: dict[str, Any], provenance: dict[str, Any],
              run_id: str) -> Path:
        """Write one finished task atomically; returns the file."""
        table = pa.table(columns)
        n = table.num_rows
        extra = {"task": [key] * n, "run_id": [run_id] * n,
                 "worker": [str(provenance["worker"])] * n,
                 "task_seconds": [float(provenance["task_seconds"])] * n,
                 "task_cpu_seconds": [float(provenance["task_cpu_seconds"])] * n}
        for name, values in extra.items():
            table = table.append_column(name, pa.array(values))
        path = self.task_path(key)
        tmp = path.with_name(f".{key}.{run_id}.tmp")
        pq.write_table(table, tmp)
        os.replace(tmp, path)
        return path

    def read(self, provenance: bool = True) -> pa.Table:
        """All finished tasks' rows, in task-key order (an empty table if none)."""
        keys = sorted(self.finished())
        if not keys:
            return pa.table({})
        tables = [pq.read_table(self.task_path(k)) for k in keys]
        table = pa.concat_tables(tables, promote_options="default")
        if not provenance:
            table = table.drop_columns([c for c in PROVENANCE_COLUMNS
                                        if c in table.column_names])
        return table
