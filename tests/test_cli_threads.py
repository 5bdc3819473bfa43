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


@pytest.mark.parametrize("load, expected", [(0.0, 4), (0.4, 4), (0.6, 3), (1.2, 3), (2.0, 2),
                                            (3.6, 1), (9.0, 1)])
def test_auto_leaves_the_busy_cores(load, expected):
    n, why = resolve_threads("auto", cores=4, load=load, environ={})
    assert n == expected and "load average" in why


def test_auto_follows_numba_num_threads_and_explicit_counts():
    n, why = resolve_threads("auto", cores=3, load=5.0, environ={"NUMBA_NUM_THREADS": "3"})
    assert (n, why) == (3, "NUMBA_NUM_THREADS")
    assert resolve_threads(2, cores=2, load=5.0, environ={}) == (2, "--threads")
    with pytest.raises(ValueError, match="--threads: 3 is more than the 2"):
        resolve_threads(3, cores=2, environ={})


def test_cli_reports_too_many_threads(capsys):
    top = numba.config.NUMBA_NUM_THREADS
    assert main(["verify", "--threads", str(top + 1), "haff-cooling"]) == 2
    assert f"--threads: {top + 1} is more than" in capsys.readouterr().err
