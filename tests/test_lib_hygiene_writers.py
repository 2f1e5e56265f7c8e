"""Issue 21 item 6: one atomic file writer (judder.io.atomic_write), not one per module."""

import re
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src/judder"
# measurement/report.py builds a whole report in a temporary directory and moves the finished
# files in (a directory-level swap atomic_write does not do); its files go through judder.io
ALLOWED = {"io.py", "measurement/report.py"}


def test_no_hand_written_temp_and_rename_outside_judder_io():
    hits = []
    for f in sorted(SRC.rglob("*.py")):
        rel = f.relative_to(SRC).as_posix()
        if rel in ALLOWED:
            continue
        for n, line in enumerate(f.read_text().splitlines(), 1):
            if ".probe." in line:  # mbs.codegen's can-I-write-here probe of the cache directory
                continue
            if re.search(r"\bos\.replace\(|tempfile\.mkstemp\(|NamedTemporaryFile\(", line):
                hits.append(f"{rel}:{n}: {line.strip()}")
    assert hits == []


def test_tire_plot_failure_leaves_the_old_file_and_no_temporary(tmp_path):
    from judder.tire import rig

    target = tmp_path / "tire_fx.png"
    target.write_bytes(b"old")

    class Broken:
        def savefig(self, name, **kw):
            Path(name).write_bytes(b"half")
            raise OSError("disk full")

    try:
        rig._save_atomic(Broken(), target)
    except OSError:
        pass
    assert target.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["tire_fx.png"]
