"""Loading a measured run: ASAM MDF4, CSV (``name [unit]`` headers) or MATLAB ``.mat``, through an
optional channel map (``channel_map``) into a :class:`judder.results.Result` in SI units.

Steps, each recorded in ``metadata["measurement"]["applied"]``: read the file's channels (each with
its own time base), convert every used channel to SI (``judder.units``; the map's unit overrides the
file's), bring them onto one uniform time grid (the map's ``rate``; otherwise the fastest channel's
rate, never lower), rotate triaxial sensors into judder directions, apply the signs. Going down in
rate uses an anti-alias filter: ``resample_poly`` (a Kaiser-windowed FIR, rational factor) or
``decimate`` (integer factor, zero-phase FIR); never plain interpolation. A sub-sample offset between
channels' time bases is taken up by a cubic spline at the same rate.
"""

from __future__ import annotations

import hashlib
import json
import re
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np

from judder.errors import ModelError
from judder.measurement.channel_map import ChannelMap, load_channel_map

FORMATS = {".mf4": "mdf4", ".mdf": "mdf4", ".csv": "csv", ".mat": "mat"}
_TIME_NAMES = ("t", "time", "Time", "TIME", "timestamps")


@dataclass
class RawChannel:
    name: str
    t: np.ndarray
    x: np.ndarray
    unit: str


@dataclass
class RawRun:
    file: str
    format: str
    channels: dict[str, RawChannel]
    metadata: dict


# --- reading -------------------------------------------------------------------------------------

def file_sha256(path: str | Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def read_raw(path: str | Path, time: str | None = None) -> RawRun:
    """The channels of a measured file as they are (names, units, time bases)."""
    p = Path(path)
    if not p.is_file():
        raise ModelError("measured file not found (or not a file)", file=str(p))
    fmt = FORMATS.get(p.suffix.lower())
    if fmt is None:
        raise ModelError(f"unknown measurement format {p.suffix!r}: use .mf4, .csv or .mat", file=str(p))
    try:
        run = {"mdf4": _read_mdf, "csv": _read_csv, "mat": _read_mat}[fmt](p, time)
    except ModelError:
        raise
    except Exception as exc:  # a reader's own error: the file is not what its suffix says
        raise ModelError(f"cannot read as {fmt}: {type(exc).__name__}: {exc}".splitlines()[0], file=str(p)) from None
    if not run.channels:
        raise ModelError("no channels in the file", file=str(p))
    for c in run.channels.values():
        _check_time(c, str(p))
    return run


def _check_time(c: RawChannel, file: str) -> None:
    if c.t.size < 2 or c.t.shape != c.x.shape:
        raise ModelError(f"{c.t.size} time samples for {c.x.size} values", file=file, field=c.name)
    if not np.all(np.isfinite(c.t)) or np.any(np.diff(c.t) <= 0):
        raise ModelError("time does not increase strictly", file=file, field=c.name)
    if not np.all(np.isfinite(c.x)):
        raise ModelError("values contain NaN or inf", file=file, field=c.name)


def _read_mdf(p: Path, time: str | None) -> RawRun:
    from asammdf import MDF

    from judder.results import _header_json
    mdf = MDF(str(p))
    try:
        md = _header_json(mdf.header.comment)
        chans: dict[str, RawChannel] = {}
        for gi, group in enumerate(mdf.groups):
            master = mdf.masters_db.get(gi)
            for ci, ch in enumerate(group.channels):
                if ci == master:
                    continue
                if ch.name in chans:
                    raise ModelError(f"channel {ch.name!r} appears in more than one channel group", file=str(p),
                                     field=ch.name)
                s = mdf.get(ch.name, group=gi, index=ci)
                chans[ch.name] = RawChannel(ch.name, np.asarray(s.timestamps, float),
                                            np.asarray(s.samples, float), s.unit or "")
    finally:
        mdf.close()
    return RawRun(str(p), "mdf4", chans, md)


def _read_csv(p: Path, time: str | None) -> RawRun:
    import pandas as pd
    md: dict = {}
    skip = 0
    with open(p, encoding="utf-8") as fh:
        for line in fh:
            if not line.startswith("#"):
                break
            skip += 1
            if line.startswith("# judder-metadata:"):
                md = json.loads(line.split(":", 1)[1])
    df = pd.read_csv(p, skiprows=skip)
    cols = {}
    for col in df.columns:
        m = re.fullmatch(r"\s*(.*?)\s*\[(.*)\]\s*", str(col))
        name, unit = (m.group(1), m.group(2).strip()) if m else (str(col).strip(), "")
        if name in cols:
            raise ModelError(f"column {name!r} appears twice", file=str(p), field=name)
        try:
            cols[name] = (df[col].to_numpy(dtype=float), unit)
        except ValueError:
            raise ModelError("column is not numeric", file=str(p), field=name) from None
    tname = _time_name(cols, time, str(p), first=next(iter(cols)) if cols else None)
    tv, tu = cols.pop(tname)
    t = _time_to_s(tv, tu, str(p), tname)
    return RawRun(str(p), "csv", {n: RawChannel(n, t, v, u) for n, (v, u) in cols.items()}, md)


def _read_mat(p: Path, time: str | None) -> RawRun:
    from scipy.io import loadmat
    d = loadmat(p, squeeze_me=True, simplify_cells=True)
    md: dict = {}
    names: dict[str, str] = {}          # MATLAB variable -> channel name
    units = d.get("units") if isinstance(d.get("units"), dict) else {}
    if "judder_info" in d:               # judder's own MAT layout (Result.to_mat)
        info = json.loads(str(d["judder_info"]))
        md = info.get("metadata", {})
        names = {m: n for n, m in info.get("names", {}).items()}
        units = {m: info["units"].get(n, "") for m, n in names.items()}
    skip = {"units", "names", "judder_info"}
    cols = {}
    for k, v in d.items():
        if k.startswith("__") or k in skip:
            continue
        a = np.asarray(v)
        if a.ndim == 1 and a.size >= 2 and np.issubdtype(a.dtype, np.number):
            cols[names.get(k, k)] = (a.astype(float), str(units.get(k, "") or ""))
    tname = _time_name(cols, time, str(p))
    tv, tu = cols.pop(tname)
    t = _time_to_s(tv, tu or "s", str(p), tname)
    chans = {n: RawChannel(n, t, v, u) for n, (v, u) in cols.items() if v.size == t.size}
    return RawRun(str(p), "mat", chans, md)


def _time_name(cols: dict, time: str | None, file: str, first: str | None = None) -> str:
    from judder.model.errors import did_you_mean
    if time is not None:
        if time not in cols:
            raise ModelError(f"no time channel {time!r} in the file" + did_you_mean(time, cols), file=file,
                             field="time")
        return time
    for n in _TIME_NAMES:
        if n in cols:
            return n
    if first is not None:
        return first
    raise ModelError("no time vector (t or time); name it in the channel map's time field", file=file, field="time")


def _time_to_s(t: np.ndarray, unit: str, file: str, name: str) -> np.ndarray:
    if not unit or unit == "s":
        return t
    scale, offset, si, _ = si_conversion(unit, file=file, field=name)
    if si != "s":
        raise ModelError(f"time column has unit {unit!r}, not a time", file=file, field=name)
    return scale * t + offset


# --- units ---------------------------------------------------------------------------------------

def si_conversion(unit: str | None, file: str | None = None, field: str | None = None):
    """``(scale, offset, si_unit, dimension)`` with ``si = scale * x + offset``. A unit written ``g``
    alone is the standard acceleration of gravity (as accelerometers are labelled), not the gram."""
    from judder.units import SI_UNITS, rate_kind, registry, to_si
    if not unit:
        return 1.0, 0.0, "", None
    text = "g0" if unit.strip() == "g" else unit.strip()
    ureg = registry()
    try:
        q = ureg.Quantity(1.0, text)
    except Exception:
        raise ModelError(f"unknown unit {unit!r}", file=file, field=field) from None
    dim = None
    if q.dimensionless:
        dim = "angle" if dict(q.to_root_units().unit_items()).get("radian", 0) == 1 else "dimensionless"
    elif str(q.dimensionality) == "1 / [time]":
        dim = "angular_velocity" if rate_kind(q) == "angular" else "frequency"
    else:
        for d, si in SI_UNITS.items():
            if d not in ("dimensionless", "angle", "frequency", "angular_velocity") and \
                    ureg.Quantity(1.0, si).dimensionality == q.dimensionality:
                dim = d
                break
    if dim is None:   # no judder dimension (a temperature, a current...): pint's base units
        off = float(ureg.Quantity(0.0, text).to_base_units().magnitude)
        b = ureg.Quantity(1.0, text).to_base_units()
        return float(b.magnitude) - off, off, f"{b.units:~}".replace(" ", ""), None
    if dim == "dimensionless" and q.units == ureg.dimensionless:
        return 1.0, 0.0, "", None
    try:
        off = to_si(f"0 {text}", dim)
        return to_si(f"1 {text}", dim) - off, off, SI_UNITS[dim] if dim != "dimensionless" else "", dim
    except ModelError as exc:
        raise ModelError(exc.reason, file=file, field=field) from None


# --- resampling ----------------------------------------------------------------------------------

def _rate(t: np.ndarray) -> tuple[float, bool]:
    dt = np.diff(t)
    h = float(np.median(dt))
    return 1.0 / h, bool(np.max(np.abs(dt - h)) <= 1e-6 * h)


def resample(t: np.ndarray, x: np.ndarray, fs: float, grid: np.ndarray, method: str = "poly",
             file: str | None = None, field: str | None = None) -> tuple[np.ndarray, str]:
    """``x(t)`` on the uniform ``grid`` (rate ``fs``) and a description of what was done."""
    from scipy import signal as sig
    from scipy.interpolate import CubicSpline
    fs_in, uniform = _rate(t)
    note = []
    if not uniform:   # jittered time stamps: onto a uniform grid at their own median rate first
        tu = t[0] + np.arange(int(np.floor((t[-1] - t[0]) * fs_in + 1e-9)) + 1) / fs_in
        x, t = CubicSpline(t, x)(tu), tu
        note.append(f"non-uniform time stamps splined onto {fs_in:.6g} Hz")
    ratio = fs / fs_in
    if abs(ratio - 1.0) > 1e-9:
        if method == "decimate":
            q = 1.0 / ratio
            if abs(q - round(q)) > 1e-6 or round(q) < 2:
                raise ModelError(f"method decimate needs an integer rate ratio, {fs_in:.6g} Hz -> {fs:.6g} Hz is not",
                                 file=file, field="method")
            x = sig.decimate(x, int(round(q)), ftype="fir", zero_phase=True)
            note.append(f"{fs_in:.6g} Hz -> {fs:.6g} Hz (decimate by {int(round(q))}, zero-phase FIR)")
        else:
            fr = Fraction(ratio).limit_denominator(1000)
            if abs(fr.numerator / fr.denominator - ratio) > 1e-9 * ratio:
                raise ModelError(f"{fs_in:.6g} Hz -> {fs:.6g} Hz is no ratio of integers up to 1000; "
                                 "choose a rate that is", file=file, field="rate")
            # padtype="line": the filter sees the trend continued past the ends, not a step to zero
            x = sig.resample_poly(x, fr.numerator, fr.denominator, padtype="line")
            note.append(f"{fs_in:.6g} Hz -> {fs:.6g} Hz (resample_poly up {fr.numerator} down {fr.denominator})")
        t = t[0] + np.arange(x.size) / fs
    if t.size == grid.size and np.allclose(t, grid, rtol=0, atol=1e-9 / fs):
        return x, "; ".join(note)
    # the same rate, a sub-sample (or whole-sample) offset of the start: a cubic spline, no filtering
    y = CubicSpline(t, x)(grid)
    if abs((grid[0] - t[0]) * fs - round((grid[0] - t[0]) * fs)) > 1e-6:
        note.append("sub-sample offset taken up by a cubic spline")
    return y, "; ".join(note)


def common_grid(chans: list[RawChannel], rate: float | None) -> tuple[np.ndarray, float]:
    t0 = max(c.t[0] for c in chans)
    t1 = min(c.t[-1] for c in chans)
    if t1 <= t0:
        raise ValueError("the channels' time ranges do not overlap")
    fs = rate if rate is not None else max(_rate(c.t)[0] for c in chans)
    n = int(np.floor((t1 - t0) * fs + 1e-6)) + 1
    return t0 + np.arange(n) / fs, fs


# --- the measured run as a Result ----------------------------------------------------------------

def load_measurement(path: str | Path, channel_map: ChannelMap | str | Path | None = None):
    """A measured file as a Result: through ``channel_map`` (a ChannelMap or a map file) its mapped
    channels under judder names in SI units; without one, every channel under its own name, in SI."""
    from judder.model.errors import did_you_mean
    from judder.results import Result, make_metadata
    cm = channel_map if isinstance(channel_map, ChannelMap) or channel_map is None else load_channel_map(channel_map)
    raw = read_raw(path, time=cm.time if cm else None)
    file = raw.file
    applied: list[dict] = []
    # (output name, raw channel, unit text, sign) of the single channels, then the triaxial sensors
    if cm is None:
        singles = [(n, n, None, 1) for n in raw.channels]
        tris = []
    else:
        singles = [(c.judder, n, c.unit, c.sign) for n, c in cm.channels.items()]
        tris = list(cm.triaxial.items())
    needed = [s[1] for s in singles] + [m for _, tri in tris for m in tri.channels]
    for name in needed:
        if name not in raw.channels:
            reason = f"no channel {name!r} in {file}" + did_you_mean(name, raw.channels)
            if cm is None:
                raise ModelError(reason, file=file, field=name)
            sname = next((k for k, tri in tris if name in tri.channels), None)
            raise cm.error(reason, *(("channels", name) if sname is None else ("triaxial", sname, "channels")))
    units_of = {n: u for _, n, u, _ in singles}
    for _, tri in tris:
        units_of.update({m: tri.unit for m in tri.channels})
    si: dict[str, RawChannel] = {}
    for name in dict.fromkeys(needed):
        c = raw.channels[name]
        unit = units_of.get(name) or c.unit
        where = (cm.file, "channels." + name) if cm and units_of.get(name) else (file, name)
        scale, offset, si_unit, _ = si_conversion(unit, file=where[0], field=where[1])
        x = scale * c.x + offset
        step = {"channel": name, "unit": unit, "si_unit": si_unit, "scale": scale, "offset": offset}
        if si_unit == "rad":        # an encoder that wraps at 360 deg: unwrap before any filtering
            xu = np.unwrap(x)
            if not np.array_equal(xu, x):
                x, step["unwrapped"] = xu, True
        si[name] = RawChannel(name, c.t, x, si_unit)
        if units_of.get(name) and c.unit and c.unit != units_of[name]:
            step["note"] = f"the file says {c.unit!r}, the map {units_of[name]!r}: the map's unit is used"
        applied.append(step)
    try:
        grid, fs = common_grid([si[n] for n in dict.fromkeys(needed)], cm.rate if cm else None)
    except ValueError as exc:
        raise ModelError(str(exc), file=file) from None
    on_grid: dict[str, np.ndarray] = {}
    for name in dict.fromkeys(needed):
        on_grid[name], note = resample(si[name].t, si[name].x, fs, grid, cm.method if cm else "poly",
                                       file=cm.file if cm else file)
        if note:
            applied.append({"channel": name, "resample": note})
    channels, units = {}, {}
    for out, name, _, sign in singles:
        channels[out] = sign * on_grid[name]
        units[out] = si[name].unit
        if sign != 1:
            applied.append({"channel": name, "sign": sign})
    for sname, tri in tris:
        us = {si[m].unit for m in tri.channels}
        if len(us) != 1:
            raise cm.error(f"the three channels have different units {sorted(us)}", "triaxial", sname)
        R = tri.rotation()
        v = R @ np.vstack([on_grid[m] for m in tri.channels])
        for k, j in enumerate(tri.judder):
            if j is not None:
                channels[j] = v[k]
                units[j] = si[tri.channels[0]].unit
        applied.append({"triaxial": sname, "channels": list(tri.channels), "rotation": R.tolist(),
                        "judder": list(tri.judder)})
    md = make_metadata(measurement={
        "source": str(Path(file).resolve()), "sha256": file_sha256(file), "format": raw.format,
        "map": cm.describe() if cm else None, "rate_hz": fs, "applied": applied,
        "source_metadata": raw.metadata})
    label = raw.metadata.get("label", "")
    if raw.metadata.get("SYNTHETIC") is True or (isinstance(label, str) and "SYNTHETIC" in label):
        md["measurement"]["synthetic"] = True
    return Result(grid, channels, units, md)
