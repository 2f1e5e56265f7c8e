"""Issue 17, classes 10, 11 and 12: damaged or foreign study files, study YAML that is not YAML,
unusable caches, result files a library cannot read. Each gives judder's own error (or a repair
with a message), never a library's exception."""

import sqlite3
import sys
from importlib import resources

import numpy as np
import pytest
import yaml

from judder.errors import ModelError, StudyError

EXAMPLE = resources.files("judder") / "data" / "studies" / "paper_j_standin.yaml"


def _small(tmp_path):
    spec = yaml.safe_load(EXAMPLE.read_text())
    spec.update(evaluator="judder.doe.testfunctions:sphere", responses=[{"name": "y", "goal": "minimize"}],
                factors=spec["factors"][:3], steps=["fit"])
    p = tmp_path / "small.yaml"
    p.write_text(yaml.safe_dump(spec))
    return p


# --- class 10 -----------------------------------------------------------------------------------
def test_damaged_study_file_is_a_study_error(tmp_path):
    from judder.doe.study import run_study
    p = _small(tmp_path)
    run_study(p, workers=0, progress=False, report=None)
    db = tmp_path / "small.sqlite"
    data = bytearray(db.read_bytes())
    page = 4096
    assert len(data) >= 3 * page
    data[page:2 * page] = b"\xa5" * page            # one b-tree page overwritten
    db.write_bytes(bytes(data))
    with pytest.raises(StudyError, match=r"small\.sqlite: .*damaged|not a judder study file"):
        run_study(p, resume=True, workers=0, progress=False)


def test_store_pointing_at_another_database_is_refused_and_left_alone(tmp_path):
    from judder.doe.study import run_study
    other = tmp_path / "accounts.db"
    con = sqlite3.connect(other)
    con.execute("CREATE TABLE customers (id INTEGER, name TEXT)")
    con.execute("INSERT INTO customers VALUES (1, 'x')")
    con.commit()
    con.close()
    before = other.read_bytes()
    with pytest.raises(StudyError, match=r"not a judder study file \(it holds the tables \['customers'\]\)"):
        run_study(_small(tmp_path), workers=0, progress=False, store=str(other))
    assert other.read_bytes() == before


def test_study_yaml_that_is_a_directory_or_binary(tmp_path):
    from judder.doe.study import load_spec
    d = tmp_path / "study.yaml"
    d.mkdir()
    with pytest.raises(ModelError, match="cannot read file"):
        load_spec(d)
    b = tmp_path / "bin.yaml"
    b.write_bytes(bytes(range(256)) * 4)
    with pytest.raises(ModelError, match=r"bin\.yaml"):
        load_spec(b)


def test_duplicate_keys_in_study_yaml_are_refused_with_the_line(tmp_path):
    from judder.doe.study import load_spec
    p = tmp_path / "dup.yaml"
    text = EXAMPLE.read_text().replace("name: paper-j-standin\n", "name: paper-j-standin\nname: again\n", 1)
    p.write_text(text)
    line = text.splitlines().index("name: again") + 1
    with pytest.raises(ModelError, match=rf"dup\.yaml:{line}: name: duplicate key 'name'"):
        load_spec(p)


# --- class 11 -----------------------------------------------------------------------------------
def test_unwritable_cache_dir_falls_back_and_says_which_variable(monkeypatch, capsys):
    from judder.mbs import codegen
    monkeypatch.setenv("JUDDER_CACHE_DIR", "/proc/judder-cache")
    monkeypatch.setattr(codegen, "_CACHE", {})
    d = codegen.cache_dir()
    assert d.is_dir() and not str(d).startswith("/proc")
    err = capsys.readouterr().err
    assert "/proc/judder-cache is not writable" in err and "JUDDER_CACHE_DIR" in err and str(d) in err


def test_truncated_cached_module_is_rewritten(tmp_path, monkeypatch, capsys):
    from judder.mbs import codegen
    monkeypatch.setenv("JUDDER_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(codegen, "_CACHE", {})
    monkeypatch.setattr(codegen, "_loaded", None)
    mod = codegen.compiled_module()
    path = tmp_path / f"{mod.__name__}.py"
    good = path.read_bytes()
    path.write_bytes(good[: len(good) // 3])       # a killed writer or a full disk
    monkeypatch.setattr(codegen, "_loaded", None)
    monkeypatch.delitem(sys.modules, mod.__name__)
    mod2 = codegen.compiled_module()
    assert path.read_bytes() == good and hasattr(mod2, "rhs")
    assert "was damaged; written again" in capsys.readouterr().err


# --- class 12 -----------------------------------------------------------------------------------
@pytest.mark.parametrize("damage", ["truncated", "foreign", "text"])
def test_unreadable_result_files_are_model_errors(tmp_path, damage):
    import pyarrow as pa
    import pyarrow.parquet as pq

    from judder.results import Result
    p = tmp_path / "r.parquet"
    Result(np.arange(100.0), {"a": np.ones(100)}, {"a": "m"}).save(p)
    if damage == "truncated":
        p.write_bytes(p.read_bytes()[:-40])
    elif damage == "foreign":                       # a valid Parquet file without judder's columns
        pq.write_table(pa.table({"x": [1.0, 2.0]}), p)
    else:
        p.write_text("secret,data\n1,2\n")
    with pytest.raises(ModelError, match=r"r\.parquet: not a readable judder Parquet result") as info:
        Result.load(p)
    assert "secret" not in str(info.value)


def test_unreadable_csv_and_mat_results(tmp_path):
    from judder.results import Result
    c = tmp_path / "r.csv"
    c.write_bytes(b"\x00\xff\xfe" * 50)
    with pytest.raises(ModelError, match="not a readable judder CSV result"):
        Result.from_csv(c)
    m = tmp_path / "r.mat"
    m.write_bytes(b"MATLAB 5.0" + b"\x00" * 20)
    with pytest.raises(ModelError, match="not a readable judder MATLAB result"):
        Result.from_mat(m)
    with pytest.raises(ModelError, match="result file not found"):
        Result.load(tmp_path / "none.parquet")
