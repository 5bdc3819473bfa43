"""``--threads``: parsing, the ``auto`` rule, and a clear error for too many."""
import argparse

import pytest

from kinetic_flow.cli import main
from kinetic_flow.cli.common import resolve_threads, threads_arg

numba = pytest.importorskip("numba")


def test_threads_arg():
    assert threads_arg("auto") == "auto" and threads_arg(" AUTO ") == "auto"
    assert threads_arg("2") == 2
    for bad in ("0", "-1", "two", "1.5"):
        with pytest.raises(argparse.ArgumentTypeError, match="positive integer"):
            threads_arg(bad)


@pytest.mark.parametrize("busy, expected", [(0.0, 4), (0.4, 4), (0.6, 3), (1.2, 3), (2.0, 2),
                                            (3.6, 1), (9.0, 1)])
def test_auto_leaves_the_busy_cores(busy, expected):
    n, why = resolve_threads("auto", cores=4, busy=busy, environ={})
    assert n == expected and "busy" in why


def test_busy_cores_from_proc_stat(tmp_path, monkeypatch):
    """Busy = 1 − (Δidle + Δiowait)/Δtotal of the first 8 fields, times the CPUs."""
    from kinetic_flow.cli import common
    stat = tmp_path / "stat"
    lines = iter(["cpu  100 0 50 800 50 0 0 0 0 0\n", "cpu  250 0 100 900 50 0 0 0 0 0\n"])

    def fake_sleep(_):
        stat.write_text(next(lines))
    stat.write_text(next(lines))
    monkeypatch.setattr(common.time, "sleep", fake_sleep)
    monkeypatch.setattr(common.os, "cpu_count", lambda: 2)
    busy, how = common.busy_cores(0.1, str(stat))
    assert busy == pytest.approx(2 * 200 / 300) and "busy over" in how
    # no such file: the load average
    busy, how = common.busy_cores(0.0, str(tmp_path / "missing"))
    assert how == "1-minute load average"


def test_auto_follows_numba_num_threads_and_explicit_counts():
    n, why = resolve_threads("auto", cores=3, busy=5.0, environ={"NUMBA_NUM_THREADS": "3"})
    assert (n, why) == (3, "NUMBA_NUM_THREADS")
    assert resolve_threads(2, cores=2, busy=5.0, environ={}) == (2, "--threads")
    with pytest.raises(ValueError, match="--threads: 3 is more than the 2"):
        resolve_threads(3, cores=2, environ={})


def test_cli_reports_too_many_threads(capsys):
    top = numba.config.NUMBA_NUM_THREADS
    assert main(["verify", "--threads", str(top + 1), "haff-cooling"]) == 2
    assert f"--threads: {top + 1} is more than" in capsys.readouterr().err


def test_only_the_solver_commands_take_threads():
    from kinetic_flow.cli import COMMANDS, THREADED, build_parser
    p = build_parser()
    assert THREADED <= set(COMMANDS)
    assert p.parse_args(["run"]).threads == "auto" and p.parse_args(["run", "--threads", "1"]).threads == 1
    assert p.parse_args(["mesh"]).threads is None
    with pytest.raises(SystemExit):
        p.parse_args(["mesh", "--threads", "1"])
