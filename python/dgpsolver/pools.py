"""Where the independent solves of a study or a map run: local threads (LocalPool) or a
dask.distributed cluster (DaskPool), both with the same small interface (Pool)."""

from __future__ import annotations

import concurrent.futures
import os
from typing import Any, Callable, Protocol


class Pool(Protocol):
    """submit(fn, *args) -> a future; share(value) -> what to pass to the tasks for a value
    they all read; wait_first(futures) -> the futures done (at least one); close(). `window`:
    how many tasks to keep submitted at a time."""

    window: int

    def submit(self, fn: Callable[..., Any], *args: Any) -> Any: ...

    def share(self, value: Any) -> Any: ...

    def wait_first(self, futures: list[Any]) -> set[Any]: ...

    def close(self) -> None: ...


class LocalPool:
    """`workers` threads of this process (default: one per core)."""

    def __init__(self, workers: int | None, name: str = "dgpsolver-study"):
        self.workers = workers or os.cpu_count() or 1
        self.executor = concurrent.futures.ThreadPoolExecutor(self.workers, thread_name_prefix=name)
        self.window = 2 * self.workers

    def submit(self, fn: Callable[..., Any], *args: Any) -> Any:
        return self.executor.submit(fn, *args)

    def share(self, value: Any) -> Any:
        return value  # the threads share the process

    def wait_first(self, futures: list[Any]) -> set[Any]:
        done, _ = concurrent.futures.wait(futures, return_when=concurrent.futures.FIRST_COMPLETED)
        return done

    def close(self) -> None:
        # Running solves cannot be interrupted; queued ones are dropped.
        self.executor.shutdown(wait=True, cancel_futures=True)


class DaskPool:
    """The workers of a dask.distributed cluster: `scheduler` is its address or a
    distributed.Client (left open at close; a client made from an address is closed)."""

    def __init__(self, scheduler: Any):
        try:
            import distributed
        except ImportError:
            raise ValueError(
                "invalid option: a scheduler needs dask.distributed (pip install 'dgpsolver[dask]')"
            ) from None
        self.distributed = distributed
        if isinstance(scheduler, distributed.Client):
            self.client, self.own = scheduler, False
        else:
            try:
                self.client, self.own = distributed.Client(str(scheduler), timeout="30s"), True
            except (OSError, TimeoutError) as exc:
                raise ValueError(f"cannot reach the dask scheduler {scheduler}: {exc}") from None
        threads = sum(self.client.nthreads().values()) or 1
        # Enough tasks queued for workers that join later, few enough to stay light.
        self.window = max(64, 4 * threads)

    def submit(self, fn: Callable[..., Any], *args: Any) -> Any:
        return self.client.submit(fn, *args, pure=False)

    def share(self, value: Any) -> Any:
        # Sent to every worker once, not with each task (the family starts weigh a few MB).
        return self.client.scatter(value, broadcast=True)

    def wait_first(self, futures: list[Any]) -> set[Any]:
        return set(self.distributed.wait(futures, return_when="FIRST_COMPLETED").done)

    def close(self) -> None:
        if self.own:
            self.client.close()


def pool_for(scheduler: Any | None, workers: int | None, name: str = "dgpsolver-study") -> LocalPool | DaskPool:
    """A DaskPool on `scheduler` when one is given, else a LocalPool of `workers` threads."""
    return DaskPool(scheduler) if scheduler is not None else LocalPool(workers, name)
