import json
import subprocess
import sys

import pytest

from ucql.agent import initial_q_function
from ucql.cli import COMMANDS, main
from ucql.policy_io import load_policy


def test_help_lists_every_subcommand(capsys):
    assert main([]) == 0
    out = capsys.readouterr().out
    for name in COMMANDS:
        assert name in out


def test_console_script_help_runs_in_a_subprocess():
    proc = subprocess.run(
        [sys.executable, "-m", "ucql.cli", "--help"], capture_output=True, text=True, check=False
    )
    assert proc.returncode == 0 and "stats" in proc.stdout


def test_stats_json_is_one_object_with_the_papers_figures(capsys):
    assert main(["stats", "--before", "11,59,0,17", "--after", "7,23,0,92", "--json"]) == 0
    out = capsys.readouterr().out.strip()
    result = json.loads(out)
    assert set(result) == {"before", "after", "z", "p_value"}
    assert set(result["before"]) == {"tp", "fp", "fn", "tn", "episodes", "accuracy"}
    assert round(result["before"]["accuracy"], 3) == 0.322
    assert round(result["after"]["accuracy"], 3) == 0.811
    assert f"{result['p_value']:.2e}" == "4.46e-13"


def test_stats_table_shows_both_conditions_and_the_test(capsys):
    assert main(["stats", "--before", "11,59,0,17", "--after", "7,23,0,92"]) == 0
    out = capsys.readouterr().out
    assert "0.322" in out and "0.811" in out and "p = 4.46e-13" in out


@pytest.mark.parametrize(
    "before,fragment",
    [
        ("11,x,0,17", "FP must be a whole number"),
        ("11,-1,0,17", "FP must not be negative"),
        ("11,59,0", "expected four counts"),
        ("0,0,0,0", "all four counts are zero"),
    ],
)
def test_bad_counts_give_one_line_and_exit_code_2(capsys, before, fragment):
    assert main(["stats", "--before", before, "--after", "7,23,0,92"]) == 2
    err = capsys.readouterr().err
    assert fragment in err and err.count("\n") == 1 and "Traceback" not in err


def test_policy_init_writes_q_b_and_show_renders_a_heat_map(tmp_path, capsys):
    out = tmp_path / "qb.npz"
    assert main(["policy", "init", str(out)]) == 0
    assert (load_policy(out).q == initial_q_function()).all()
    png = tmp_path / "qb.png"
    assert main(["policy", "show", str(out), "--png", str(png)]) == 0
    text = capsys.readouterr().out
    assert "s_01 Not Found->Passing By" in text and "a9" in text
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000


def test_policy_show_of_a_missing_or_corrupt_file_exits_2(tmp_path, capsys):
    assert main(["policy", "show", str(tmp_path / "missing.npz")]) == 2
    (tmp_path / "bad.npz").write_bytes(b"not a zip")
    assert main(["policy", "show", str(tmp_path / "bad.npz")]) == 2
    err = capsys.readouterr().err
    assert "not found" in err and "unreadable" in err and "Traceback" not in err


def test_unknown_subcommand_exits_2(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["frobnicate"])
    assert exc.value.code == 2
