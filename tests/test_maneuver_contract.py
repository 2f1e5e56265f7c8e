"""Every shipped maneuver, shortened by its type's ``quick`` settings, runs on the default car and
records every response its file declares, each finite; its metadata names the maneuver and its
settings, and the stages are timed."""

import math

import pytest

from judder.maneuvers.base import run_maneuver
from judder.maneuvers.files import load_maneuver, maneuver_types, shipped_maneuvers


@pytest.mark.parametrize("name", sorted(shipped_maneuvers()))
def test_shipped_maneuver_runs_and_records_its_responses(name, tmp_path):
    first = load_maneuver(name)
    m = load_maneuver(name, {f"maneuver.{k}": v for k, v in type(first).quick.items()})
    assert type(first).quick, f"maneuver type {first.type} needs `quick` settings for this test"
    run = run_maneuver(m, progress=False)
    assert set(run.responses) == set(m.response_specs)
    assert all(math.isfinite(v) for v in run.responses.values())
    md = run.result.metadata
    assert md["maneuver"]["type"] == m.type and md["maneuver"]["file"].endswith(f"{name}.yaml")
    assert {"load_s", "prepare_s", "compile_s", "statics_s"} <= set(md["setup_timings"])
    assert run.result.t[-1] > run.result.t[0]
    summary = m.report(run, tmp_path / "report")          # every maneuver writes its report
    assert (tmp_path / "report" / "summary.json").is_file() and (tmp_path / "report" / "result.parquet").is_file()
    assert summary


def test_every_type_has_a_shipped_file():
    files = {load_maneuver(n).type for n in shipped_maneuvers()}
    assert files == set(maneuver_types())
