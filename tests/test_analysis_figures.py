"""Report figures: each writes a real PNG atomically; a failing writer leaves nothing behind."""

import numpy as np
import pytest
from matplotlib.figure import Figure

from judder.analysis import orders as O
from judder.analysis import signals as S
from judder.report import figures as F
from judder.results import Result

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def run():
    fs, r = 500.0, 0.3
    t = np.arange(int(15.57 * fs)) / fs
    v = 50 - 1.962 * t
    th = O.shaft_angle(t, v / r)
    x = np.cos(th) + 0.3 * np.cos(2 * th) + 0.2 * np.sin(2 * np.pi * 15 * t)
    return Result(t, {"sw.acc_y": x, "tierod.acc_y": 2 * x, "speed": v},
                  {"sw.acc_y": "m/s^2", "tierod.acc_y": "m/s^2", "speed": "m/s"})


def _is_png(p):
    assert p.exists() and p.stat().st_size > 1000
    assert p.read_bytes()[:8] == PNG
    assert not [q for q in p.parent.iterdir() if q.name.startswith(".")]  # no temp files left


def test_all_figures_are_written(run, tmp_path):
    _is_png(F.time_histories(run, ["sw.acc_y", "speed"], tmp_path / "th.png", t_range=(1, 3), title="run"))
    f, a = S.amplitude_spectrum_of(run, "sw.acc_y", df=0.5)
    f2, a2 = S.amplitude_spectrum_of(run, "tierod.acc_y", df=0.5)
    _is_png(F.spectra({"steering wheel": (f, a), "tie rod": (f2, a2)}, tmp_path / "sp.png",
                      ylabel="m/s^2 peak", xlim=(0, 60), peaks={"steering wheel": [15.0]}))
    wf = O.waterfall_of(run, "sw.acc_y", omega="speed", radius=0.3, ref="speed", df=1.0)
    wf.ref = wf.ref * 3.6
    _is_png(F.waterfall(wf, tmp_path / "wf.png", orders=(1, 2), ylabel="speed [km/h]", fmax=80,
                        unit="m/s^2"))
    _is_png(F.waterfall(wf, tmp_path / "wf_t.png", y="t", db=False))
    c = O.order_cuts_of(run, "sw.acc_y", omega="speed", radius=0.3, ref="speed")
    _is_png(F.order_cuts(c, tmp_path / "oc.png", unit="m/s^2"))
    sp = O.order_spectrum_of(run, "sw.acc_y", omega="speed", radius=0.3)
    _is_png(F.order_cuts(sp, tmp_path / "oc_sp.png", x="omega"))
    fr = np.logspace(-1, 2, 300)
    s = 2j * np.pi * fr
    wn = 2 * np.pi * 17
    H = wn**2 / (s**2 + 2 * 0.1 * wn * s + wn**2)
    _is_png(F.bode(fr, np.column_stack([H, 2 * H]), tmp_path / "bode.png", labels=["a", "b"]))
    _is_png(F.bode(fr, H, tmp_path / "bode_db.png", db=True, unwrap=False))
    assert (F.bode(fr, H, tmp_path / "b.svg")).read_bytes().lstrip().startswith(b"<?xml")


def test_bad_inputs(run, tmp_path):
    with pytest.raises(ValueError):
        F.time_histories(run, [], tmp_path / "x.png")
    with pytest.raises(ValueError):
        F.bode(np.arange(3.0), np.ones(4), tmp_path / "x.png")
    wf = O.waterfall_of(run, "sw.acc_y", df=1.0)  # no speeds: no speed axis
    with pytest.raises(ValueError):
        F.waterfall(wf, tmp_path / "x.png")
    assert list(tmp_path.iterdir()) == []


def test_failing_writer_leaves_no_partial_file(run, tmp_path, monkeypatch):
    target = tmp_path / "fig.png"
    F.time_histories(run, ["sw.acc_y"], target)
    before = target.read_bytes()

    def broken(self, fname, **kw):
        with open(fname, "wb") as fh:
            fh.write(PNG + b"half a figure")
        raise RuntimeError("disk full")

    monkeypatch.setattr(Figure, "savefig", broken)
    with pytest.raises(RuntimeError):
        F.time_histories(run, ["sw.acc_y"], target)
    with pytest.raises(RuntimeError):
        F.bode([1.0, 2.0], [1.0, 1j], tmp_path / "new.png")
    assert target.read_bytes() == before  # old figure untouched
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig.png"]  # no new file, no temp file
