"""Results of a simulation: time, named channels with units, metadata; saved and exported.

Channel names are dotted paths (``body_acc.acc_z``); each has a unit (SI text, ``""`` if none).
Formats, all written atomically (``judder.io.atomic_write``), all readable back:

- Parquet (``save``/``load``, the native format): column ``t`` and one column per channel; units and
  metadata as JSON in the schema metadata (key ``judder``), units also per field.
- CSV (``to_csv``/``from_csv``): the first line is ``# judder-metadata: {json}``; the header row names
  each column ``name [unit]`` (``t [s]`` first); values with 17 significant digits (exact round trip).
- MATLAB (``to_mat``/``from_mat``): one variable per channel with a valid MATLAB name (non-letters and
  dots become ``_``, prefixed ``x_`` when needed, at most 63 characters, made unique), ``t``, the
  structs ``units`` and ``names`` (MATLAB name -> unit / original name) and ``judder_info`` (JSON).
- ASAM MDF4 (``to_mdf``/``from_mdf``): one channel group, each signal with its unit, the metadata as
  JSON in the file header comment.
"""

from __future__ import annotations

import datetime as _dt
import io as _io
import json
import re
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from judder.io import atomic_open, atomic_write

_RESERVED = {"t"}


def _reader(kind: str):
    """A result reader raises ModelError naming the file for a missing, truncated or foreign file,
    never the reading library's own exception (pyarrow, scipy, asammdf, json, KeyError)."""
    import functools

    def wrap(fn):
        @functools.wraps(fn)
        def read(cls, path, *a, **kw):
            from judder.errors import JudderError, ModelError
            try:
                return fn(cls, path, *a, **kw)
            except JudderError:
                raise
            except FileNotFoundError:
                raise ModelError("result file not found", file=str(path)) from None
            except Exception as exc:  # the libraries raise many unrelated types
                why = (str(exc).splitlines() or [""])[0][:200]   # their words, never the file's bytes
                raise ModelError(f"not a readable judder {kind} result ({type(exc).__name__}: {why})",
                                 file=str(path)) from None
        return read
    return wrap


def _jsonable(o: Any):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (Path, _dt.datetime)):
        return str(o)
    raise TypeError(f"metadata value of type {type(o).__name__} is not JSON serialisable")


def make_metadata(model=None, overrides: dict | None = None, solver: dict | None = None, **extra) -> dict:
    """Metadata for a Result: model hash, overrides, solver settings, package version, created time."""
    from judder import __version__
    md: dict[str, Any] = {"judder_version": __version__,
                          "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")}
    if model is not None:
        from judder.model.load import model_hash
        md["model_name"] = getattr(model, "name", None)
        md["model_hash"] = model_hash(model)
    md["overrides"] = dict(overrides or {})
    if solver is not None:
        md["solver"] = dict(solver)
    md.update(extra)
    return json.loads(json.dumps(md, default=_jsonable))


class Result:
    """``Result(t, channels, units, metadata)``: ``t`` shape (n,) in s; each channel shape (n,)."""

    def __init__(self, t: Iterable[float], channels: dict[str, Any], units: dict[str, str] | None = None,
                 metadata: dict | None = None):
        self.t = np.asarray(t, dtype=float).reshape(-1)
        self.channels: dict[str, np.ndarray] = {}
        for name, v in channels.items():
            name = str(name)
            if name in _RESERVED:
                raise ValueError(f"channel name {name!r} is reserved for time")
            a = np.asarray(v, dtype=float).reshape(-1)
            if a.shape != self.t.shape:
                raise ValueError(f"channel {name!r} has {a.size} samples, time has {self.t.size}")
            self.channels[name] = a
        units = dict(units or {})
        unknown = set(units) - set(self.channels)
        if unknown:
            raise ValueError(f"units given for unknown channels {sorted(unknown)}")
        self.units = {n: str(units.get(n, "")) for n in self.channels}
        md = dict(metadata or {})
        if "judder_version" not in md or "created" not in md:
            md = {**make_metadata(), **md}
        self.metadata = json.loads(json.dumps(md, default=_jsonable))

    # --- access -----------------------------------------------------------------------------------
    def __getitem__(self, name: str) -> np.ndarray:
        if name == "t":
            return self.t
        try:
            return self.channels[name]
        except KeyError:
            from judder.model.errors import did_you_mean
            raise KeyError(f"no channel {name!r}" + did_you_mean(name, self.channels)) from None

    def __contains__(self, name: str) -> bool:
        return name in self.channels

    @property
    def names(self) -> list[str]:
        return list(self.channels)

    def unit(self, name: str) -> str:
        return "s" if name == "t" else self.units[name]

    def __repr__(self) -> str:
        span = f"{self.t[0]:.6g}..{self.t[-1]:.6g} s" if self.t.size else "empty"
        return f"Result({len(self.channels)} channels, {self.t.size} samples, {span})"

    def to_dataframe(self, index: bool = False):
        """pandas DataFrame with column ``t`` (or index ``t`` with ``index=True``) and one column per
        channel; ``df.attrs`` holds ``units`` and ``metadata``."""
        import pandas as pd
        df = pd.DataFrame({"t": self.t, **self.channels})
        if index:
            df = df.set_index("t")
        df.attrs["units"] = dict(self.units)
        df.attrs["metadata"] = dict(self.metadata)
        return df

    def _info(self) -> str:
        return json.dumps({"format": 1, "units": self.units, "metadata": self.metadata}, default=_jsonable)

    # --- any format by suffix --------------------------------------------------------------------
    FORMATS = {".parquet": "save", ".csv": "to_csv", ".mat": "to_mat", ".mf4": "to_mdf", ".mdf": "to_mdf"}

    @classmethod
    def check_format(cls, path: str | Path, field: str = "--out") -> None:
        """ModelError unless ``path``'s suffix is a result format (checked before a run, not after)."""
        from judder.errors import ModelError
        suffix = Path(path).suffix.lower()
        if suffix not in cls.FORMATS:
            raise ModelError(f"unknown result format {suffix!r}; use .parquet, .csv, .mat or .mf4", field=field)

    def write(self, path: str | Path) -> Path:
        """Write in the format the suffix names (Parquet, CSV, MAT, MDF 4)."""
        self.check_format(path)
        return getattr(self, self.FORMATS[Path(path).suffix.lower()])(path)

    # --- Parquet ----------------------------------------------------------------------------------
    def save(self, path: str | Path) -> Path:
        import pyarrow as pa
        import pyarrow.parquet as pq
        fields = [pa.field("t", pa.float64(), metadata={b"unit": b"s"})]
        fields += [pa.field(n, pa.float64(), metadata={b"unit": self.units[n].encode()})
                   for n in self.channels]
        schema = pa.schema(fields, metadata={b"judder": self._info().encode()})
        table = pa.Table.from_arrays([pa.array(self.t), *(pa.array(v) for v in self.channels.values())],
                                     schema=schema)
        with atomic_write(path) as tmp:
            pq.write_table(table, tmp)
        return Path(path)

    @classmethod
    @_reader("Parquet")
    def load(cls, path: str | Path) -> Result:
        import pyarrow.parquet as pq
        table = pq.read_table(path)
        info = json.loads((table.schema.metadata or {}).get(b"judder", b"{}"))
        cols = {n: table.column(n).to_numpy() for n in table.column_names if n != "t"}
        units = info.get("units") or {n: (table.schema.field(n).metadata or {}).get(b"unit", b"").decode()
                                      for n in cols}
        return cls(table.column("t").to_numpy(), cols, units, info.get("metadata", {}))

    # --- CSV --------------------------------------------------------------------------------------
    def to_csv(self, path: str | Path) -> Path:
        import pandas as pd
        cols = {"t [s]": self.t}
        for n, v in self.channels.items():
            cols[f"{n} [{self.units[n]}]" if self.units[n] else n] = v
        buf = _io.StringIO()
        buf.write("# judder-metadata: " + json.dumps(self.metadata, default=_jsonable) + "\n")
        pd.DataFrame(cols).to_csv(buf, index=False, float_format="%.17g", lineterminator="\n")
        with atomic_open(path, "w", newline="") as fh:
            fh.write(buf.getvalue())
        return Path(path)

    @classmethod
    @_reader("CSV")
    def from_csv(cls, path: str | Path) -> Result:
        import pandas as pd
        with open(path, encoding="utf-8") as fh:
            first = fh.readline()
        metadata, skip = {}, 0
        if first.startswith("# judder-metadata:"):
            metadata = json.loads(first.split(":", 1)[1])
            skip = 1
        df = pd.read_csv(path, skiprows=skip)
        t_col, *rest = df.columns
        channels, units = {}, {}
        for col in rest:
            m = re.fullmatch(r"(.*) \[(.*)\]", col)
            name, unit = (m.group(1), m.group(2)) if m else (col, "")
            channels[name] = df[col].to_numpy(dtype=float)
            units[name] = unit
        return cls(df[t_col].to_numpy(dtype=float), channels, units, metadata)

    # --- MATLAB -----------------------------------------------------------------------------------
    def matlab_names(self) -> dict[str, str]:
        """Channel name -> MATLAB variable name (valid, unique, not ``t`` and not the info variables)."""
        used = {"t", "units", "names", "judder_info"}
        out = {}
        for n in self.channels:
            base = re.sub(r"[^A-Za-z0-9_]", "_", n)
            if not base[:1].isalpha():
                base = "x_" + base
            base = base[:63]
            cand, k = base, 2
            while cand in used:
                suffix = f"_{k}"
                cand = base[:63 - len(suffix)] + suffix
                k += 1
            used.add(cand)
            out[n] = cand
        return out

    def to_mat(self, path: str | Path) -> Path:
        from scipy.io import savemat
        names = self.matlab_names()
        data: dict[str, Any] = {"t": self.t.reshape(-1, 1)}
        for n, m in names.items():
            data[m] = self.channels[n].reshape(-1, 1)
        data["units"] = {m: self.units[n] for n, m in names.items()}
        data["names"] = {m: n for n, m in names.items()}
        data["judder_info"] = json.dumps({"format": 1, "names": names, "units": self.units,
                                          "metadata": self.metadata}, default=_jsonable)
        with atomic_write(path) as tmp:
            with open(tmp, "wb") as fh:
                savemat(fh, data, do_compression=True, long_field_names=True, oned_as="column")
        return Path(path)

    @classmethod
    @_reader("MATLAB")
    def from_mat(cls, path: str | Path) -> Result:
        from scipy.io import loadmat
        d = loadmat(path, squeeze_me=True, chars_as_strings=True)
        info = json.loads(str(d["judder_info"]))
        channels = {n: np.atleast_1d(d[m]) for n, m in info["names"].items()}
        return cls(np.atleast_1d(d["t"]), channels, info["units"], info["metadata"])

    # --- ASAM MDF4 --------------------------------------------------------------------------------
    def to_mdf(self, path: str | Path) -> Path:
        from asammdf import MDF, Signal
        mdf = MDF(version="4.10")
        try:
            sigs = [Signal(v, self.t, name=n, unit=self.units[n]) for n, v in self.channels.items()]
            if sigs:
                mdf.append(sigs, comment="judder result")
            mdf.header.comment = json.dumps(self.metadata, default=_jsonable)
            with atomic_write(path) as tmp:
                written = mdf.save(tmp, overwrite=True)
                if Path(written) != tmp:  # asammdf may normalise the suffix
                    Path(written).replace(tmp)
        finally:
            mdf.close()
        return Path(path)

    @classmethod
    @_reader("MDF4")
    def from_mdf(cls, path: str | Path) -> Result:
        from asammdf import MDF
        mdf = MDF(str(path))
        try:
            metadata = _header_json(mdf.header.comment)
            channels, units, t = {}, {}, None
            for gi, group in enumerate(mdf.groups):
                master = mdf.masters_db.get(gi)
                for ci, ch in enumerate(group.channels):
                    if ci == master:
                        continue
                    s = mdf.get(ch.name, group=gi, index=ci)
                    channels[ch.name] = np.asarray(s.samples, float)
                    units[ch.name] = s.unit or ""
                    t = np.asarray(s.timestamps, float)
        finally:
            mdf.close()
        return cls(t if t is not None else np.zeros(0), channels, units, metadata)


def _header_json(comment: str) -> dict:
    """The JSON metadata from an MDF header comment (asammdf wraps it in ``<HDcomment><TX>``)."""
    text = comment or ""
    if text.lstrip().startswith("<"):
        import xml.etree.ElementTree as ET
        try:
            tx = ET.fromstring(text).find("TX")
            text = tx.text if tx is not None and tx.text else ""
        except ET.ParseError:
            return {}
    try:
        v = json.loads(text) if text else {}
    except json.JSONDecodeError:
        return {"comment": text}
    return v if isinstance(v, dict) else {"comment": v}
