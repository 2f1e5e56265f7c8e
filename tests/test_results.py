"""Result: access, DataFrame, round trips through Parquet, CSV, MATLAB and MDF4; atomic writes."""

import os

import numpy as np
import pytest

from judder.io import atomic_open, atomic_write
from judder.model.examples import example_path
from judder.model.load import load_model, model_hash
from judder.results import Result, make_metadata

FORMATS = {
    "parquet": (Result.save, Result.load),
    "csv": (Result.to_csv, Result.from_csv),
    "mat": (Result.to_mat, Result.from_mat),
    "mf4": (Result.to_mdf, Result.from_mdf),
}


@pytest.fixture(scope="module")
def result():
    t = np.linspace(0.0, 0.5, 501)
    model = load_model(example_path("quarter_car"))
    md = make_metadata(model, overrides={"parameters.spring_rate": "26 N/mm"},
                       solver={"method": "bdf2", "step": 5e-4}, note="test")
    ch = {"body_acc.acc_z": np.sin(40 * t) * 1.3, "tyre.force": 3824.59 + 1e-9 * np.cos(t),
          "spring.length": 0.3 + 0.01 * t, "2nd-order cut": np.exp(-t), "time": t * 2}
    units = {"body_acc.acc_z": "m/s^2", "tyre.force": "N", "spring.length": "m", "time": "s"}
    return Result(t, ch, units, md)


def test_access_and_metadata(result):
    assert result.names[0] == "body_acc.acc_z"
    assert result["t"] is result.t and result.unit("tyre.force") == "N" and result.unit("2nd-order cut") == ""
    with pytest.raises(KeyError, match="did you mean"):
        result["tyre.forc"]
    md = result.metadata
    assert md["model_hash"] == model_hash(load_model(example_path("quarter_car")))
    assert len(md["model_hash"]) == 64
    assert md["overrides"] == {"parameters.spring_rate": "26 N/mm"}
    assert md["solver"]["step"] == 5e-4 and md["judder_version"] and md["created"]


def test_bad_results():
    with pytest.raises(ValueError, match="samples"):
        Result([0, 1], {"a": [1, 2, 3]})
    with pytest.raises(ValueError, match="reserved"):
        Result([0, 1], {"t": [1, 2]})
    with pytest.raises(ValueError, match="unknown channels"):
        Result([0, 1], {"a": [1, 2]}, {"b": "m"})


def test_dataframe(result):
    df = result.to_dataframe()
    assert list(df.columns) == ["t", *result.names]
    np.testing.assert_array_equal(df["tyre.force"].to_numpy(), result["tyre.force"])
    assert df.attrs["units"]["body_acc.acc_z"] == "m/s^2"
    assert result.to_dataframe(index=True).index.name == "t"


@pytest.mark.parametrize("fmt", sorted(FORMATS))
def test_round_trip(result, tmp_path, fmt):
    write, read = FORMATS[fmt]
    p = tmp_path / f"run.{fmt}"
    write(result, p)
    back = read(p)
    assert back.names == result.names
    assert back.units == result.units
    assert back.metadata == result.metadata
    np.testing.assert_array_equal(back.t, result.t)
    for n in result.names:
        np.testing.assert_array_equal(back[n], result[n])
    assert [f.name for f in tmp_path.iterdir()] == [p.name]  # no temporary files left


def test_csv_header_and_matlab_names(result, tmp_path):
    p = result.to_csv(tmp_path / "r.csv")
    lines = p.read_text().splitlines()
    assert lines[0].startswith("# judder-metadata: {")
    assert lines[1].split(",")[:3] == ["t [s]", "body_acc.acc_z [m/s^2]", "tyre.force [N]"]
    names = result.matlab_names()
    assert names["body_acc.acc_z"] == "body_acc_acc_z" and names["2nd-order cut"] == "x_2nd_order_cut"
    from scipy.io import loadmat
    d = loadmat(result.to_mat(tmp_path / "r.mat"), squeeze_me=True)
    assert set(names.values()) <= set(d) and "t" in d
    assert str(d["units"]["body_acc_acc_z"]) == "m/s^2"


def test_matlab_names_unique_and_short():
    r = Result([0.0], {"a.b": [1], "a_b": [2], "x" * 80: [3], "y" * 80 + "1": [4], "units": [5]})
    names = r.matlab_names()
    assert len(set(names.values())) == len(names)
    assert all(len(m) <= 63 and m[0].isalpha() for m in names.values())
    assert names["units"] != "units"


class Boom(RuntimeError):
    pass


def test_atomic_write_keeps_old_file_when_writer_raises(tmp_path):
    p = tmp_path / "r.csv"
    p.write_text("old and good\n")
    with pytest.raises(Boom):
        with atomic_open(p, "w") as fh:
            fh.write("half of the new")
            raise Boom()
    assert p.read_text() == "old and good\n"
    assert os.listdir(tmp_path) == ["r.csv"]
    with pytest.raises(Boom):
        with atomic_write(p) as tmp:
            tmp.write_bytes(b"partial")
            raise Boom()
    assert p.read_text() == "old and good\n" and os.listdir(tmp_path) == ["r.csv"]


def test_atomic_write_replaces_on_success(tmp_path):
    p = tmp_path / "sub" / "r.txt"
    with atomic_open(p, "w") as fh:
        fh.write("new")
    assert p.read_text() == "new" and os.listdir(p.parent) == ["r.txt"]


def test_result_writer_failure_keeps_old_file(result, tmp_path, monkeypatch):
    p = tmp_path / "run.parquet"
    result.save(p)
    before = p.read_bytes()
    import pyarrow.parquet as pq

    def broken(table, where, **kw):
        with open(where, "wb") as fh:
            fh.write(b"PAR1 partial")
        raise Boom()
    monkeypatch.setattr(pq, "write_table", broken)
    with pytest.raises(Boom):
        result.save(p)
    assert p.read_bytes() == before and os.listdir(tmp_path) == ["run.parquet"]
