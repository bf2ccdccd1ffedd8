"""Grade a batch in worker processes: a worker that dies loses one submission, not the batch.

``grade_in_workers(tasks, function, workers, ...)`` grades each ``Task`` in a
worker process of its own, forked from the grader (the CPU budgets measured
once are shared; nothing is pickled on the way in), at most ``workers`` at
once; each worker sends its result back as JSON through a pipe. A worker
that ends without a result is retried in a fresh worker after the waiting
ones; after ``ATTEMPTS`` = 2 deaths the submission is lost (``lost(task,
how)``, e.g. ``"signal 9"``) and the batch goes on. Workers die with the grader.

Design notes: docs/internals.md, section autograder/grader/workers.py.
"""
from __future__ import annotations

import json
import multiprocessing
import os
import signal
from collections import deque
from dataclasses import dataclass
from multiprocessing.connection import wait
from typing import Callable

from .batch import die_with_parent

ATTEMPTS = 2          # workers a submission may kill before it is lost
JOIN_SECONDS = 60.0   # a worker that sent its result and does not exit within this is killed


@dataclass(frozen=True)
class Task:
    """One submission to grade: ``function(*arguments)`` in a worker."""
    name: str
    arguments: tuple


def how_it_ended(exitcode: int | None) -> str:
    """``"signal 9"`` for a worker killed by SIGKILL, else ``"exit status N"``."""
    if exitcode is not None and exitcode < 0:
        return f"signal {-exitcode}"
    return f"exit status {exitcode}"


def _work(writer, function: Callable[..., dict], arguments: tuple, grader: int):
    """The worker: grade, send the result as JSON, exit. Ctrl-C is the grader's to
    handle (it ends the workers), not each worker's."""
    die_with_parent(grader)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    result = function(*arguments)
    writer.send_bytes(json.dumps(result).encode("utf-8"))
    writer.close()


def _receive(reader) -> dict | None:
    """The worker's result, or None when it died before sending all of it."""
    try:
        return json.loads(reader.recv_bytes().decode("utf-8"))
    except (EOFError, OSError, ValueError):
        return None
    finally:
        reader.close()


def _end(process):
    """Reap a worker that is done (or kill it, if it hangs on after its result)."""
    process.join(JOIN_SECONDS)
    if process.exitcode is None:
        process.kill()
        process.join()


def grade_in_workers(tasks: list[Task], function: Callable[..., dict], workers: int,
                     finished: Callable[[Task, dict], None], lost: Callable[[Task, str], None],
                     died: Callable[[Task, str], None] = lambda task, how: None,
                     attempts: int = ATTEMPTS):
    """Call ``function(*task.arguments)`` for every task, each in a fresh worker process,
    ``workers`` at once.

    Parameters
    ----------
    tasks : list of Task
        The submissions, in the order to start them.
    function : callable
        Grades one submission; returns its results (a JSON-serialisable dict).
        It must not raise (``cli._grade_one`` keeps every error in the result).
    workers : int
        How many run at once (at least 1).
    finished : callable
        ``finished(task, result)``, in the grader's process, as each result comes.
    lost : callable
        ``lost(task, how)`` for a task whose worker died ``attempts`` times;
        ``how`` says how the last one ended (``how_it_ended``).
    died : callable, optional
        ``died(task, how)`` each time a worker dies and its task is graded again.
    attempts : int, optional
        Workers a task may lose before it is lost (default ``ATTEMPTS``).
    """
    context = multiprocessing.get_context("fork")   # the workers share the grader's state
    waiting = deque(tasks)
    deaths: dict[str, int] = {}
    running = {}   # reader of a worker's pipe -> (task, process)
    try:
        while waiting or running:
            while waiting and len(running) < workers:
                task = waiting.popleft()
                reader, writer = context.Pipe(duplex=False)
                process = context.Process(target=_work, args=(writer, function, task.arguments, os.getpid()),
                                          name=f"grading {task.name}")
                process.start()
                writer.close()   # the worker holds the only writer: its death is EOF here
                running[reader] = (task, process)
            for reader in wait(list(running)):
                task, process = running.pop(reader)
                result = _receive(reader)
                _end(process)
                if result is not None:
                    finished(task, result)
                    continue
                deaths[task.name] = deaths.get(task.name, 0) + 1
                how = how_it_ended(process.exitcode)
                if deaths[task.name] >= attempts:
                    lost(task, how)
                else:
                    died(task, how)
                    waiting.append(task)
    finally:   # the grader stops (an error, Ctrl-C): no worker grades on without it
        for task, process in running.values():
            process.kill()
            process.join()
