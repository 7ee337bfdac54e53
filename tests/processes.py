"""Child processes that the tests start, and never leave behind (issue 28).

A suite started as a background job (``pytest &``) inherits SIGINT ignored, and so does
every child: a Ctrl-C sent to such a child is lost, and a server kept serving after its
test. :func:`child` starts a Python child with SIGINT's default handler installed first
(``KeyboardInterrupt``, as at a terminal) and, when its block ends, terminates it if it is
still running, then kills it if it does not stop.
"""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from typing import Any

#: Run before the child's module: Ctrl-C raises KeyboardInterrupt even where the parent
#: ignored SIGINT.
_BOOT = ("import runpy, signal, sys; signal.signal(signal.SIGINT, signal.default_int_handler); "
         "sys.argv = sys.argv[1:]; runpy.run_module(sys.argv[0], run_name='__main__', "
         "alter_sys=True)")  # fmt: skip


@contextmanager
def child(module: str, *args: str, grace: float = 20.0, **popen: Any) -> Iterator[subprocess.Popen]:
    """``python -m module args...`` as a child with SIGINT restored; ended when the block ends.

    Parameters
    ----------
    module : str
        The module to run (``aodi.cli``).
    *args : str
        Its arguments.
    grace : float
        Seconds it gets to stop after SIGTERM before it is killed.
    **popen
        Passed to :class:`subprocess.Popen` (``stdout=subprocess.PIPE``, ...).
    """
    proc = subprocess.Popen([sys.executable, "-c", _BOOT, module, *args], **popen)
    try:
        yield proc
    finally:
        end(proc, grace)


def end(proc: subprocess.Popen, grace: float = 20.0) -> None:
    """Terminate *proc* if it still runs, and kill it if it does not stop within *grace* s."""
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=grace)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    for stream in (proc.stdout, proc.stderr, proc.stdin):
        if stream is not None:
            stream.close()


def ends(procs: Sequence[subprocess.Popen], grace: float = 20.0) -> None:
    """:func:`end` for each of *procs*."""
    for p in procs:
        end(p, grace)
