"""Where a study's points run: serially, in a local process pool, or on Dask.

All three share one interface: :meth:`Executor.imap` takes a module-level function and a list
of ``(key, task)`` pairs and yields ``(key, result)`` as each task finishes (in any order).
The function must be a deterministic function of its task, so that the results are the same
whichever executor ran them; the runner stores each result as it arrives.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

from ..errors import InputError

KINDS = ("serial", "processes", "dask")


class Executor:
    """Base class: ``with make_executor(...) as ex: for key, res in ex.imap(fn, items): ...``."""

    kind = "serial"
    workers = 1

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def close(self) -> None:
        """Release the workers."""

    def imap(self, fn: Callable, items: list[tuple[str, dict]]) -> Iterator[tuple[str, dict]]:
        for key, task in items:
            yield key, fn(task)

    def describe(self) -> dict:
        return {"kind": self.kind, "workers": self.workers}


class SerialExecutor(Executor):
    """In this process, one task after another."""


class ProcessExecutor(Executor):
    """A local pool of ``workers`` processes (``spawn``: no state inherited by fork)."""

    kind = "processes"

    def __init__(self, workers: int):
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        self.workers = workers
        self._pool = ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn"))

    def imap(self, fn, items):
        from concurrent.futures import FIRST_COMPLETED, wait

        futures = {self._pool.submit(fn, task): key for key, task in items}
        pending = set(futures)
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in sorted(done, key=lambda f: futures[f]):
                yield futures[fut], fut.result()

    def close(self):
        self._pool.shutdown(wait=True, cancel_futures=True)


class DaskExecutor(Executor):
    """``dask.distributed``: a scheduler at ``address``, or a LocalCluster of ``workers``.

    Parameters
    ----------
    workers : int
        Workers of the LocalCluster (ignored with ``address``).
    address : str
        Scheduler address (``tcp://host:8786``); empty: start a LocalCluster.
    processes : bool
        LocalCluster workers as processes (default) or as threads of this process.
    """

    kind = "dask"

    def __init__(self, workers: int, address: str = "", processes: bool = True):
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise InputError(
                "--executor dask: dask.distributed is not installed "
                "(pip install 'vibro-design[dask]')"
            ) from None
        self.workers = workers
        self.address = address
        self._cluster = None
        if address:
            try:
                self._client = Client(address, timeout="10s")
            except OSError as exc:
                raise InputError(f"executor.address {address!r}: cannot connect ({exc})") from None
        else:
            self._cluster = LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=processes,
                dashboard_address=None,
            )
            self._client = Client(self._cluster)

    def imap(self, fn, items):
        from distributed import as_completed

        futures = [
            self._client.submit(fn, task, key=f"vibro-{key}", pure=False) for key, task in items
        ]
        keys = {f.key: key for f, (key, _) in zip(futures, items, strict=True)}
        for fut in as_completed(futures):
            yield keys[fut.key], fut.result()

    def describe(self):
        workers = len(self._client.scheduler_info().get("workers", {})) or self.workers
        return {
            "kind": self.kind,
            "workers": workers,
            "address": self.address or "LocalCluster",
        }

    def close(self):
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()


def make_executor(
    kind: str, workers: int = 2, address: str = "", processes: bool = True
) -> Executor:
    """The executor called ``kind`` (``serial``, ``processes`` or ``dask``)."""
    if kind not in KINDS:
        raise InputError(f"executor {kind!r}: must be one of {', '.join(KINDS)}", "executor")
    if workers < 1:
        raise InputError(f"workers {workers}: must be >= 1", "workers")
    if kind == "serial":
        return SerialExecutor()
    if kind == "processes":
        return ProcessExecutor(workers)
    return DaskExecutor(workers, address, processes)
