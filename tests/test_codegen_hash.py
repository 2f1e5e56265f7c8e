"""The generated model code is keyed by the sources it depends on: an edit to a kernel, or to a
helper a kernel imports, makes a new module; an edit to a report, a maneuver or the command line
does not (no 1-2 minute recompile for it)."""

import shutil

from judder.mbs.codegen import _PKG, _kernel_modules, _source_hash, kernel_sources


def test_the_closure_holds_the_kernels_and_their_helpers_only():
    rel = {str(f.relative_to(_PKG)) for f in kernel_sources(_kernel_modules())}
    assert {"elements/tire_mf.py", "tire/mf.py", "tire/road.py", "solve/newton.py", "solve/kernels.py",
            "mbs/bodies.py", "elements/hydraulic_chamber.py"} <= rel
    assert not any(r.startswith(("report/", "maneuvers/", "doe/", "analysis/", "vehicle/")) for r in rel)
    assert not {"cli.py", "mbs/compile.py", "solve/simulate.py", "bench.py"} & rel


def test_edits_outside_the_closure_keep_the_hash(tmp_path):
    root = tmp_path / "judder"
    shutil.copytree(_PKG, root, ignore=shutil.ignore_patterns("__pycache__", "data"))
    mods = _kernel_modules()
    h0 = _source_hash(root, mods)
    for rel in ("report/html.py", "maneuvers/judder_braking.py", "cli.py", "solve/simulate.py"):
        (root / rel).write_text((root / rel).read_text() + "\n# edited\n")
    assert _source_hash(root, mods) == h0
    (root / "tire" / "mf.py").write_text((root / "tire" / "mf.py").read_text() + "\n# edited\n")
    h1 = _source_hash(root, mods)
    assert h1 != h0
    (root / "solve" / "newton.py").write_text((root / "solve" / "newton.py").read_text() + "\n# edited\n")
    assert _source_hash(root, mods) not in (h0, h1)
