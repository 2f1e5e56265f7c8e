"""The study file: a SQLite database holding the design and every finished run.

Each run is written and committed the moment it finishes, so a study killed at any instant loses
at most the runs still in flight; ``resume`` reads what is there and runs only the rest. A run's
primary key (stage, run_id) makes a duplicate impossible rather than merely unlikely.

``run_info`` holds each run's diagnostics (set-up and simulation seconds, which run of its worker
process it was) apart from ``runs``, so study files written before it existed still open.
"""

from __future__ import annotations

import json
import sqlite3
import time
from pathlib import Path

from judder.errors import StudyError

SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS runs (
    stage TEXT NOT NULL,            -- 'design' or 'verify'
    run_id INTEGER NOT NULL,
    point_type TEXT,
    coded TEXT, natural TEXT, params TEXT, responses TEXT,
    status TEXT NOT NULL CHECK (status IN ('ok', 'failed')),
    wall_time REAL, error TEXT, finished_at REAL, worker TEXT,
    PRIMARY KEY (stage, run_id)
);
CREATE TABLE IF NOT EXISTS run_info (
    stage TEXT NOT NULL, run_id INTEGER NOT NULL, info TEXT NOT NULL,
    PRIMARY KEY (stage, run_id)
);
"""


_OURS = {"meta", "runs", "run_info"}


def _guarded(fn):
    """A damaged study file (a corrupted page found while reading or writing) is a StudyError
    naming the file, not sqlite3's own exception."""
    import functools

    @functools.wraps(fn)
    def call(self, *a, **kw):
        try:
            return fn(self, *a, **kw)
        except sqlite3.IntegrityError:
            raise
        except sqlite3.DatabaseError as exc:
            raise StudyError(f"{self.path}: the study file is damaged ({exc}); restore it or remove it "
                             "to start again") from None
    return call


class StudyStore:
    def __init__(self, path):
        self.path = Path(path)
        if self.path.is_dir():
            raise StudyError(f"{self.path}: the study file is a directory")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            self.con = sqlite3.connect(self.path, timeout=30)
        except sqlite3.Error as exc:
            raise StudyError(f"{self.path}: cannot open the study file ({exc})") from None
        try:
            # refuse another program's database before adding tables to it (--store pointing at the
            # wrong file used to be altered silently), then check every page of ours
            tables = {r[0] for r in self.con.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
            if tables and not {"meta", "runs"} <= tables:
                raise StudyError(f"{self.path}: not a judder study file (it holds the tables "
                                 f"{sorted(tables - _OURS)}); give another --store")
            check = self.con.execute("PRAGMA quick_check").fetchone()[0]
            if check != "ok":
                raise StudyError(f"{self.path}: the study file is damaged ({check}); restore it or remove it "
                                 "to start again")
            self.con.executescript(SCHEMA)
            self.con.commit()
        except sqlite3.DatabaseError as exc:
            self.con.close()
            raise StudyError(f"{self.path}: not a judder study file ({exc})") from None
        except StudyError:
            self.con.close()
            raise

    def close(self) -> None:
        self.con.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # --- metadata ---------------------------------------------------------------------------
    @_guarded
    def get_meta(self, key: str, default=None):
        row = self.con.execute("SELECT value FROM meta WHERE key = ?", (key,)).fetchone()
        return default if row is None else json.loads(row[0])

    @_guarded
    def set_meta(self, key: str, value) -> None:
        self.con.execute("INSERT OR REPLACE INTO meta (key, value) VALUES (?, ?)", (key, json.dumps(value)))
        self.con.commit()

    # --- runs -------------------------------------------------------------------------------
    @_guarded
    def add_run(
        self,
        *,
        stage: str,
        run_id: int,
        point_type: str,
        coded,
        natural,
        params,
        responses,
        status: str,
        wall_time: float | None,
        error: str | None,
        worker: str | None = None,
        info: dict | None = None,
    ) -> None:
        try:
            with self.con:  # one transaction per run: committed at once
                self.con.execute(
                    "INSERT INTO runs VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                    (
                        stage,
                        int(run_id),
                        point_type,
                        json.dumps(list(map(float, coded))),
                        json.dumps(list(map(float, natural))),
                        json.dumps(params),
                        json.dumps(responses) if responses is not None else None,
                        status,
                        wall_time,
                        error,
                        time.time(),
                        worker,
                    ),
                )
                if info:
                    self.con.execute(
                        "INSERT INTO run_info VALUES (?, ?, ?)", (stage, int(run_id), json.dumps(info, default=float))
                    )
        except sqlite3.IntegrityError:
            raise StudyError(f"run {stage}:{run_id} is already in {self.path}") from None

    @_guarded
    def done_ids(self, stage: str = "design") -> set[int]:
        return {r[0] for r in self.con.execute("SELECT run_id FROM runs WHERE stage = ?", (stage,))}

    @_guarded
    def runs(self, stage: str | None = "design") -> list[dict]:
        q = (
            "SELECT runs.*, run_info.info FROM runs LEFT JOIN run_info USING (stage, run_id)"
            + (" WHERE runs.stage = ?" if stage else "")
            + " ORDER BY runs.stage, runs.run_id"
        )
        cur = self.con.execute(q, (stage,) if stage else ())
        cols = [c[0] for c in cur.description]
        out = []
        for row in cur.fetchall():
            d = dict(zip(cols, row, strict=True))
            for k in ("coded", "natural", "params", "responses", "info"):
                d[k] = json.loads(d[k]) if d[k] is not None else None
            out.append(d)
        return out
