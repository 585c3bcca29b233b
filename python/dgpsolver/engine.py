"""Calling the compiled engine (dgpsolver._core): long calls, and the options every feature
checks alike.

`call` runs an engine call made from the main thread in a worker thread and waits for it, so
that the main thread stays free to handle signals: Ctrl-C or SIGTERM during a solve of
minutes take effect at once instead of when the engine returns (the engine releases the
GIL, but a signal handler only runs when the thread that made the call gets back to
Python). With a handle (`_core.Progress`, passed on to the engine call as progress=), the
call is cancelled at its deadline or on a signal: the engine skips the paths not started
and returns within about one path's time, which `call` waits for (up to CANCEL_WAIT
seconds) so that no computation goes on behind the caller's back. Without a handle, an
abandoned call goes on in its thread until it returns, or until the process ends.

Thread counts: the engine builds a pool of the given size for each call, so counts above
the machine's cores are cut to the cores (`threads_option`).
"""

from __future__ import annotations

import atexit
import contextlib
import math
import numbers
import os
import re
import threading
import time
from collections.abc import Iterator
from typing import Any, Callable, Protocol, TextIO, TypeVar

from . import _core
from .errors import PROG

T = TypeVar("T")

SEED_LIMIT = 2**64  # the engine's seeds are unsigned 64-bit integers

# The path tracker's settings that can be changed, with the engine's defaults (the
# continuation crate's TrackerOptions::default): counts, then numbers.
TRACKER_COUNTS, TRACKER_NUMBERS = _core.tracker_defaults()


# Seconds a cancelled engine call is waited for: it returns within one path's time (0.2 s
# after the cancel for the slow robot of the tests, whose group takes two minutes).
CANCEL_WAIT = 10.0


class DeadlineReached(Exception):
    """An engine call still running at its deadline (cancelled or abandoned, see `call`)."""


class Handle(Protocol):
    """The engine's progress handle (_core.Progress): cancel flag and path counts."""

    def cancel(self) -> None: ...

    @property
    def cancelled(self) -> bool: ...

    @property
    def done(self) -> int: ...

    @property
    def total(self) -> int: ...


def call(
    fn: Callable[..., T],
    *args: Any,
    deadline: float | None = None,
    heartbeat: Callable[[], None] | None = None,
    heartbeat_seconds: float = 1.0,
    handle: Handle | None = None,
    **kwargs: Any,
) -> T:
    """fn(*args, **kwargs); from the main thread, in a worker thread waited for in a way
    that signals interrupt. deadline: a time.monotonic() value after which the call is
    stopped with DeadlineReached. heartbeat: called every heartbeat_seconds while the call
    runs (a progress display's clock). handle: passed to fn as progress=handle; it is
    cancelled at the deadline or when a signal interrupts the wait, and the call is then
    waited for (CANCEL_WAIT at most). In other threads than the main one fn runs directly,
    and the deadline cancels it through the handle (without one, the deadline is only
    checked before fn starts)."""
    if deadline is not None and time.monotonic() >= deadline:
        raise DeadlineReached()
    if handle is not None:
        kwargs["progress"] = handle
    if threading.current_thread() is not threading.main_thread():
        return _call_here(fn, args, kwargs, deadline, handle)
    outcome: dict[str, Any] = {}
    # A plain lock, held until the call returns: a signal that interrupts its acquire raises
    # there and leaves nothing half-done, where Event.wait, interrupted while it takes back
    # its condition's lock, fails with "release unlocked lock" instead of the signal's error.
    running = threading.Lock()
    running.acquire()

    def work() -> None:
        try:
            outcome["value"] = fn(*args, **kwargs)
        except BaseException as exc:  # handed to the waiting thread
            outcome["error"] = exc
        finally:
            outcome["finished"] = True
            running.release()

    worker = threading.Thread(target=work, name="dgpsolver-engine", daemon=True)
    with signals_held():
        worker.start()
        # listed once started: a signal just before the start leaves no thread that the
        # exit would try to join ("cannot join thread before it is started")
        _workers.add(worker)
    try:
        while True:
            wait = heartbeat_seconds if heartbeat is not None else 3600.0
            if deadline is not None:
                left = deadline - time.monotonic()
                if left <= 0:
                    raise DeadlineReached()
                wait = min(wait, left)
            if running.acquire(timeout=wait):
                break
            if heartbeat is not None:
                heartbeat()
    except BaseException:  # the deadline, a signal (KeyboardInterrupt, SystemExit), a failing heartbeat
        if handle is not None:
            handle.cancel()
            if _finishes(outcome, CANCEL_WAIT):
                _workers.discard(worker)
        raise
    _workers.discard(worker)
    if "error" in outcome:
        raise outcome["error"]
    return outcome["value"]  # type: ignore[no-any-return]


class _Held:
    """Signal handlers' exceptions held back (see `signals_held`)."""

    depth = 0
    pending: BaseException | None = None


@contextlib.contextmanager
def signals_held() -> Iterator[None]:
    """A block that a signal handler's exception must not cut in the middle: Thread.start
    waits on an Event, which an exception raised inside it can leave locked for ever. A
    handler that raises through `raise_unless_held` raises when the block ends instead."""
    _Held.depth += 1
    try:
        yield
    finally:
        _Held.depth -= 1
        if _Held.depth == 0 and _Held.pending is not None:
            exc, _Held.pending = _Held.pending, None
            raise exc


def raise_unless_held(exc: BaseException) -> None:
    """For a signal handler: raise exc now, or at the end of the `signals_held` block that
    the main thread is in."""
    if _Held.depth:
        _Held.pending = exc
        return
    raise exc


def _finishes(outcome: dict[str, Any], seconds: float) -> bool:
    """Whether the cancelled call of `call` returns within `seconds` (polled: no lock is
    taken that a second signal could leave half-acquired)."""
    end = time.monotonic() + seconds
    while not outcome.get("finished"):
        if time.monotonic() >= end:
            return False
        time.sleep(0.01)
    return True


def paths_heartbeat(progress: Callable[[int, int], None] | None, handle: Handle) -> Callable[[], None] | None:
    """A heartbeat for `call` that reports the handle's paths done and planned to progress."""
    if progress is None:
        return None
    report = progress
    return lambda: report(handle.done, handle.total)


class PathsProgress:
    """Paths done / planned of one long engine call on stderr (`dgpsolver taut`, `igp`): a
    line redrawn in place on a terminal, otherwise a line now and then once the call has
    lasted a while. Call with (done, total) while it runs, then close()."""

    QUIET_SECONDS = 10.0

    def __init__(self, stream: TextIO, what: str):
        self.stream = stream
        self.what = what
        self.tty = stream.isatty()
        self.start = time.monotonic()
        self.last_line = 0.0
        self.drawn = False

    def __call__(self, done: int, total: int) -> None:
        elapsed = time.monotonic() - self.start
        text = f"{self.what}: {done}/{total} paths, {elapsed:.0f} s"
        if self.tty:
            self.stream.write(f"\r{text}\033[K")
            self.stream.flush()
            self.drawn = True
        elif elapsed >= self.QUIET_SECONDS and elapsed - self.last_line >= self.QUIET_SECONDS:
            print(f"{PROG}: {text}", file=self.stream, flush=True)
            self.last_line = elapsed

    def close(self) -> None:
        if self.drawn:
            self.stream.write("\r\033[K")
            self.stream.flush()


def _call_here(
    fn: Callable[..., T],
    args: tuple[Any, ...],
    kwargs: dict[str, Any],
    deadline: float | None,
    handle: Handle | None,
) -> T:
    """fn in this thread, cancelled through the handle at the deadline."""
    if deadline is None or handle is None:
        return fn(*args, **kwargs)
    timer = threading.Timer(max(0.0, deadline - time.monotonic()), handle.cancel)
    timer.daemon = True
    timer.start()
    try:
        value = fn(*args, **kwargs)
    finally:
        timer.cancel()
    if handle.cancelled:
        raise DeadlineReached()
    return value


# The worker threads of `call`, until their call has been waited for: those still running
# belong to abandoned calls (without a handle, or that did not return after their cancel).
_workers: set[threading.Thread] = set()


def abandoned() -> bool:
    """Whether an abandoned engine call is still running. The interpreter must not shut
    down under it (the engine would abort the process when it returns): the command line
    then ends the process at once (os._exit), and for other programs the exit waits for it."""
    return any(t.is_alive() for t in _workers)


@atexit.register
def _wait_for_abandoned_calls() -> None:
    for worker in list(_workers):
        worker.join()


def available_cores() -> int:
    """The cores this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def integer_option(value: Any, name: str, minimum: int = 0, maximum: int | None = None) -> int:
    """An integer option in [minimum, maximum]; anything else is a one-line ValueError
    (booleans, floats such as 2.7, which would be truncated, and integers out of range)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"invalid option: {name} must be an integer, got {_shown(value)}")
    number = int(value)
    if number < minimum:
        raise ValueError(f"invalid option: {name} is {_shown(number)}, it must be at least {minimum}")
    if maximum is not None and number > maximum:
        raise ValueError(f"invalid option: {name} is {_shown(number)}, it must be at most {maximum}")
    return number


def threads_option(threads: Any, name: str = "threads") -> int | None:
    """None (every core) or a count of at least 1, cut to the available cores."""
    if threads is None:
        return None
    return min(integer_option(threads, name, minimum=1), available_cores())


def seed_option(seed: Any, name: str = "seed") -> int:
    """A seed of the engine: an integer between 0 and 2**64 - 1."""
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or not 0 <= int(seed) < SEED_LIMIT:
        raise ValueError(f"invalid option: {name} must be an integer between 0 and 2**64 - 1, got {_shown(seed)}")
    return int(seed)


def shown(value: Any, limit: int = 40) -> str:
    """repr for a message line: huge integers as their size, long texts cut in the middle."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**30:
        digits = int(abs(value).bit_length() * 0.30103) + 1
        return f"{'-' if value < 0 else ''}an integer of about {digits} digits"
    try:
        text = repr(value)
    except Exception:  # an object whose repr fails still gets a message
        text = f"<{type(value).__name__}>"
    return text if len(text) <= limit else text[: limit // 2] + "..." + text[-(limit // 2) :]


_shown = shown


def shown_name(name: str) -> str:
    """A file name as text that can be printed and written: the bytes of a name that is not
    UTF-8 (kept by Python as surrogates, which a UTF-8 file or terminal refuses) as \\xNN."""
    return os.fsencode(name).decode("utf-8", errors="backslashreplace")


def tracker_option(settings: Any) -> dict[str, float] | None:
    """Path-tracking settings checked as the engine would, with readable numbers in the
    messages: known names, positive finite values, whole counts, min_step <= max_step
    (each against the other's default when only one is given)."""
    if settings is None:
        return None
    if not hasattr(settings, "items"):
        raise ValueError(f"invalid option: tracker must be a mapping of settings, got {type(settings).__name__}")
    out: dict[str, float] = {}
    for key, value in settings.items():
        if key not in TRACKER_COUNTS and key not in TRACKER_NUMBERS:
            known = ", ".join([*TRACKER_COUNTS, *TRACKER_NUMBERS])
            raise ValueError(f"invalid option: unknown tracker setting {str(key)[:40]} (use {known})")
        if key in TRACKER_COUNTS:
            if isinstance(value, float) and value.is_integer():
                value = int(value)  # a count given as 20000.0
            if isinstance(value, bool) or not isinstance(value, numbers.Integral) or not 1 <= int(value) <= 2**53:
                raise ValueError(
                    f"invalid option: tracker setting {key} must be a positive number"
                    f" (a whole one, at most 2**53), got {_shown(value)}"
                )
            out[key] = int(value)
            continue
        if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value) or value <= 0:
            raise ValueError(f"invalid option: tracker setting {key} must be a positive number, got {_shown(value)}")
        out[key] = float(value)
    low = out.get("min_step", TRACKER_NUMBERS["min_step"])
    high = out.get("max_step", TRACKER_NUMBERS["max_step"])
    if low > high:

        def shown(name: str, value: float) -> str:
            return f"{name} {value:g}" + ("" if name in out else " (the default)")

        raise ValueError(f"invalid option: tracker {shown('min_step', low)} is larger than {shown('max_step', high)}")
    return out


def threads_note(threads: Any, where: str) -> str | None:
    """The warning to show when a thread count is cut to the cores (None when it is not)."""
    if isinstance(threads, bool) or not isinstance(threads, numbers.Integral) or threads <= available_cores():
        return None
    cores = available_cores()
    plural = "s" if cores != 1 else ""
    return f"warning: {where} {_shown(int(threads))}: this machine has {cores} core{plural}, using {cores}"


_INTEGER = re.compile(r"[+-]?[0-9]+")
_NUMBER = re.compile(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?")


def integer(text: str) -> int:
    """An integer written in ASCII digits ("12", "-3"); not "1_0", "١٢" or "1e3" (the
    argparse type of the command's integer options)."""
    if not isinstance(text, str) or not _INTEGER.fullmatch(text.strip()):
        raise ValueError(f"not an integer: {text!r}")
    return int(text.strip())


def number(text: str) -> float:
    """A finite decimal number in ASCII ("1.5", "-2e-3"); not "1_0", "inf" or "nan"."""
    if not isinstance(text, str) or not _NUMBER.fullmatch(text.strip()):
        raise ValueError(f"not a number: {text!r}")
    value = float(text.strip())
    if not math.isfinite(value):
        raise ValueError(f"not a finite number: {text!r}")
    return value
