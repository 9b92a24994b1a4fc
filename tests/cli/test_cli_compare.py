"""``mrac-twr compare``: table on stdout, overlays on disk, JSON, errors."""

import json

import pytest

from mrac_control.cli import main


def test_compare_prints_table_and_writes_figures(tmp_path, capsys):
    code = main(["compare", "--scenario", "paper", "--controller", "lqr",
                 "kanayama", "--horizon", "2", "--out", str(tmp_path)])
    assert code == 0
    out = capsys.readouterr().out
    table = [line for line in out.splitlines() if line.startswith("|")]
    assert len(table) == 2 + 2
    assert table[2].startswith("| paper | lqr |")
    assert table[3].startswith("| paper | kanayama |")
    for suffix in ("paths", "error"):
        path = tmp_path / f"compare_paper_{suffix}.png"
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_compare_json(tmp_path, capsys):
    code = main(["compare", "--scenario", "line", "--scenario", "paper",
                 "--controller", "lqr", "--horizon", "1", "--json",
                 "--out", str(tmp_path)])
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    assert [row["scenario"] for row in data["rows"]] == ["line", "paper"]
    # LQR does not settle within 5 cm in 1 s: null, not NaN
    assert data["rows"][0]["settling_time"] is None
    assert data["rows"][0]["peak_position"] >= 1.0
    assert len(data["figures"]) == 4


def test_compare_unknown_scenario(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["compare", "--scenario", "oval"])
    assert exc.value.code == 2
    assert "invalid choice: 'oval'" in capsys.readouterr().err


def test_compare_listed_in_help(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    assert "compare" in capsys.readouterr().out
