"""SIGINT and SIGTERM as requests to stop, honoured from a command's first moment.

Python's own SIGINT handler raises KeyboardInterrupt wherever the main thread happens to be,
and while JAX, torch or Minari load that goes wrong three ways: in the middle of an import it
leaves a half-initialised extension behind (a raw traceback, at worst an abort at exit);
inside a garbage-collector callback or a ``__del__`` (JAX's ``_xla_gc_callback``) Python
prints "Exception ignored in ..." and drops it, so the command runs on to the end and exits
0; and SIGTERM has no handler at all, so the process ends without its cleanup. Here:

* :func:`handling`, the first thing ``arm6r`` does, records the first SIGINT or SIGTERM
  (:func:`arrived`) and raises KeyboardInterrupt for it (:func:`interrupt`), but never in
  the middle of an import: there it is raised the moment the outermost import has returned
  (a second signal, the user insisting, raises at once);
* a KeyboardInterrupt of a recorded signal that a library swallows is not printed, and is
  raised again at the next instruction; the record stays, for the command's later checks (nor
  is the AttributeError of a finalizer whose object the interrupt cut short in its making,
  a PyBullet client that never got its connection);
* the stop blocks of :class:`~arm6r_gym.agents.evaluate.SignalStop`, which take the signals
  over while their work runs, register here (:func:`entered`): a block adopts a signal that
  arrived before it (:func:`take`) and hands its own to the block around it (:func:`left`),
  and a stop requested from another thread (:func:`request`: a sweep's trial, told by the
  sweep's driver) reaches the blocks of every thread of the process.

A record lives as long as its outermost :func:`scope` (a command, or a stop block used from
Python on its own): a later call starts with none. Nothing here imports more than the
standard library, so a command installs it before anything heavy loads.
"""

from __future__ import annotations

import _thread
import contextlib
import signal
import sys
import threading
import time

__all__ = ["SIGNALS", "arrived", "entered", "handling", "interrupt", "left", "note", "request", "retried", "scope",
           "take"]

#: The signals handled: Ctrl-C, and what `kill`, Slurm and Kubernetes send.
SIGNALS = (signal.SIGINT, signal.SIGTERM)
#: How often a signal held back by an import is offered again to the main thread, s.
RETRY_S = 0.02

_lock = threading.RLock()
_state = {"depth": 0,               # open scopes
          "arrived": None,          # the first signal of the outermost scope
          "hook": None,             # sys.unraisablehook outside the outermost scope
          "epoch": 0,               # bumped when the outermost scope ends: a late retry drops
          "deferred": None,         # the signal an import holds back, while it is retried
          "retry": False}           # the next handler call is a retry, not a new signal
_stops: list = []                   # (thread id, stop block) of the blocks open now, oldest first


def arrived() -> int | None:
    """The first SIGINT/SIGTERM (its number) since the outermost :func:`scope` began, else None."""
    return _state["arrived"]


def note(signum: int) -> None:
    """Record ``signum`` as arrived, inside a scope (the first one is kept)."""
    with _lock:
        if _state["arrived"] is None and _state["depth"]:
            _state["arrived"] = int(signum)


def take() -> int | None:
    """A stop block takes over the signal that arrived before it (:func:`arrived`): it is not
    offered again to the main thread. Returns it."""
    with _lock:
        _state["deferred"] = None
        return _state["arrived"]


@contextlib.contextmanager
def scope():
    """A span of work whose signals are recorded: the outermost one starts with no record and
    lets no KeyboardInterrupt of a recorded signal be swallowed unseen (see the module)."""
    with _lock:
        _state["depth"] += 1
        if _state["depth"] == 1:
            _state.update(arrived=None, deferred=None, retry=False, hook=sys.unraisablehook)
            sys.unraisablehook = _unraisable
    try:
        yield
    finally:
        with _lock:
            _state["depth"] -= 1
            if _state["depth"] == 0:
                if sys.unraisablehook is _unraisable:
                    sys.unraisablehook = _state["hook"]
                _state.update(arrived=None, deferred=None, retry=False, hook=None, epoch=_state["epoch"] + 1)


@contextlib.contextmanager
def handling():
    """A command's own: from here on the first SIGINT/SIGTERM is recorded and raises
    KeyboardInterrupt (after the running import, if one runs); the previous handlers come
    back at the end. Only in the main thread, and not for a signal ignored at the start (a
    job started with ``nohup`` or in the background keeps ignoring it)."""
    previous = {}
    with scope():
        if threading.current_thread() is threading.main_thread():
            for signum in SIGNALS:
                if signal.getsignal(signum) is not signal.SIG_IGN:
                    previous[signum] = signal.signal(signum, _handle)
        try:
            yield
        finally:
            for signum, handler in previous.items():
                signal.signal(signum, handler)


def _handle(signum, frame) -> None:
    note(signum)
    interrupt(signum, frame, retried())


def retried() -> bool:
    """Whether this call of a signal handler offers a held-back signal again (see
    :func:`interrupt`) rather than bringing a new one; a handler asks once, first thing."""
    with _lock:
        retry, _state["retry"] = _state["retry"], False
        return retry


def interrupt(signum: int, frame=None, retry: bool = False) -> None:
    """Raise KeyboardInterrupt for ``signum`` (from a signal handler in the main thread, with
    the handler's ``frame``, and :func:`retried`'s answer): at once, or, where ``frame`` runs
    inside an import, once the outermost import has returned (the handler is called again
    then, ``retry`` true). A new signal while one is held back raises at once."""
    with _lock:
        held = _state["deferred"] is not None
        if frame is not None and _not_now(frame) and (retry or not held):
            _defer(signum)
            return
        _state["deferred"] = None
    raise KeyboardInterrupt


def _defer(signum: int) -> None:
    """Hold ``signum`` back, to be offered to the main thread again shortly (:func:`_retry`)."""
    with _lock:
        if _state["deferred"] is None:
            _state["deferred"] = signum
            threading.Thread(target=_retry, args=(signum, _state["epoch"]), name="arm6r-interrupt",
                             daemon=True).start()


def _retry(signum: int, epoch: int) -> None:
    """Offer the held-back ``signum`` to the main thread again (its handler is called, as for a
    signal, but no signal is sent: nothing in a C library sees an interrupted system call)
    until it is raised, taken over, or the scope ends."""
    while True:
        time.sleep(RETRY_S)
        with _lock:
            if _state["deferred"] != signum or _state["epoch"] != epoch:
                return
            _state["retry"] = True
            _thread.interrupt_main(signum)


def request(signum: int) -> None:
    """Stop as ``signum`` would, from any thread: recorded (in an open scope) and given to every
    open stop block, each of which stops at its next step or check."""
    note(signum)
    with _lock:
        stops = [stop for _, stop in _stops]
    for stop in stops:
        stop.request(signum)


def entered(stop) -> None:
    """A stop block opens in this thread (inside a :func:`scope` of its own)."""
    with _lock:
        _stops.append((threading.get_ident(), stop))


def left(stop) -> None:
    """A stop block closes: the signal it got goes to the block around it in the same thread."""
    ident = threading.get_ident()
    with _lock:
        _stops[:] = [(i, s) for i, s in _stops if s is not stop]
        outer = [s for i, s in _stops if i == ident]
    if outer and stop.signum and outer[-1].signum is None:
        outer[-1].signum = stop.signum


def _unraisable(unraisable) -> None:
    """A KeyboardInterrupt of a recorded signal that a library could not pass on (a gc
    callback, a ``__del__``): offered again to the main thread's handler (raised at its next
    instruction) instead of printed and lost."""
    signum = _state["arrived"]
    if (signum is not None and isinstance(unraisable.exc_value, KeyboardInterrupt)
            and threading.current_thread() is threading.main_thread()):
        _defer(signum)                           # not raised here: this hook would drop it too
        return
    if (signum is not None and isinstance(unraisable.exc_value, AttributeError)
            and getattr(unraisable.object, "__name__", "") == "__del__"):
        return                                   # the finalizer of an object the interrupt cut short in its making
    (_state["hook"] or sys.__unraisablehook__)(unraisable)


def _not_now(frame) -> bool:
    """Whether a KeyboardInterrupt raised in ``frame`` would do harm or be lost: inside an
    import (a frame of importlib's bootstrap under it) or inside :func:`_unraisable`."""
    while frame is not None:
        code = frame.f_code
        if code.co_filename.startswith("<frozen importlib._bootstrap") or code is _unraisable.__code__:
            return True
        frame = frame.f_back
    return False
