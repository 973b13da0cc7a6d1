"""The experiment command: Table 1 and the three figures are written and non-empty."""

from __future__ import annotations

import pathlib

import motion_align as ma
from motion_align.experiments.report import write_report

from conftest import DATA, NEEDS_MATPLOTLIB
from test_cli import run

PNG = b"\x89PNG\r\n\x1a\n"


@NEEDS_MATPLOTLIB
def test_write_report(tmp_path):
    motions = {"karate_right_arm_1.bvh": ma.load_bvh(DATA / "karate_right_arm_1.bvh")}
    paths = write_report(motions, str(tmp_path), runs=2, frames=(60, 90))
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["correspondence.png", "elevation.png", "energy.png", "table.md"]
    for p in paths[1:]:
        data = pathlib.Path(p).read_bytes()
        assert data.startswith(PNG) and len(data) > 20_000
    table = (tmp_path / "table.md").read_text()
    for label in ("SRVT in R³", "Gram matrices", "Moving frames", "SRVT on S²", "Baseline"):
        assert label in table
    assert table.index("SRVT in R³") < table.index("Baseline")


@NEEDS_MATPLOTLIB
def test_table_command(tmp_path):
    r = run(
        "table",
        str(DATA / "karate_right_arm_2.bvh"),
        "--runs",
        "2",
        "--frames",
        "60:80",
        "--out",
        str(tmp_path / "t"),
    )
    assert r.returncode == 0, r.stderr
    assert "| SRVT in R³ |" in r.stdout
    assert (tmp_path / "t" / "energy.png").stat().st_size > 10_000
