"""Where a study's points run: serially, in a local process pool, or on Dask.

All three share one interface: :meth:`Executor.imap` takes a module-level function and a list
of ``(key, task)`` pairs and yields ``(key, result)`` as each task finishes (in any order).
The function must be a deterministic function of its task, so that the results are the same
whichever executor ran them; the runner stores each result as it arrives.

Workers end with their parent: a pool worker watches its parent process and exits when it is
gone (a SIGKILL of the main process leaves no worker behind), ignores Ctrl-C (the main
process stops the pool), and is terminated when the study stops on an error or a signal. A
Dask LocalCluster's worker processes likewise leave Ctrl-C to the main process and are
terminated when the study stops on an error or a signal; the cluster's logs are silenced.

Trust: a Dask scheduler receives the tasks and sends back pickled results, which this
process unpickles. An external scheduler is used only when the user names it (the
``address`` argument, ``--address``, or the environment variable :data:`ADDRESS_ENV`); an
address in a study file alone is refused (:func:`choose_address`).
"""

from __future__ import annotations

import logging
import os
from collections import deque
from collections.abc import Callable, Iterator

from ..errors import InputError, VibroError

KINDS = ("serial", "processes", "dask")
#: environment variable naming a trusted dask scheduler
ADDRESS_ENV = "VIBRO_DESIGN_SCHEDULER"
#: seconds between a pool worker's checks that its parent is alive
WATCH_INTERVAL = 0.2


def choose_address(file_address: str, given: str | None, how: str = "the address argument"):
    """The scheduler address to use: the user's (``given``, else :data:`ADDRESS_ENV`); a study
    file's ``executor.address`` only when the user confirms that same address.

    Parameters
    ----------
    file_address : str
        The study file's ``executor.address`` ("" when none).
    given : str or None
        The address the user gave (None: not given; "": a LocalCluster).
    how : str
        How the user confirms an address (for the message).
    """
    from .schema import check_address

    if given is not None:
        return check_address(given, "address") if given.strip() else ""
    env = os.environ.get(ADDRESS_ENV, "").strip()
    if env:
        return check_address(env, ADDRESS_ENV)
    if file_address:
        raise InputError(
            f"executor.address {file_address!r}: a study file cannot choose a scheduler on its "
            "own (the scheduler receives this process's tasks and sends back pickled results); "
            f"confirm it with {how} {file_address} or {ADDRESS_ENV}={file_address}"
        )
    return ""


class Executor:
    """Base class: ``with make_executor(...) as ex: for key, res in ex.imap(fn, items): ...``."""

    kind = "serial"
    workers = 1

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        self.close(abort=exc_type is not None)
        return False

    def close(self, abort: bool = False) -> None:
        """Release the workers (``abort``: stop them now, the study is ending)."""

    def imap(
        self,
        fn: Callable,
        items: list[tuple[str, dict]],
        then: Callable | None = None,
        started: Callable | None = None,
    ) -> Iterator[tuple[str, dict]]:
        """``(key, fn(task))`` for each item as it finishes; ``then(key, result)``, called
        as each result arrives, returns more ``(key, task)`` items to run (tasks that
        waited for that result); ``started()``, called once the items are with the workers
        and this process only waits (never serially: here the tasks run in this process)."""
        queue = deque(items)
        while queue:
            key, task = queue.popleft()
            res = fn(task)
            if then is not None:
                queue.extend(then(key, res))
            yield key, res

    def describe(self) -> dict:
        return {"kind": self.kind, "workers": self.workers}


class SerialExecutor(Executor):
    """In this process, one task after another."""


def _watch_parent(ppid: int) -> None:
    import time

    while True:
        time.sleep(WATCH_INTERVAL)
        if os.getppid() != ppid:  # the parent is gone: this worker was orphaned
            os._exit(1)


def worker_init(parent: int) -> None:
    """Initialiser of a pool worker: end with the ``parent`` process (its pid, given by the
    parent: a parent killed while this worker starts is noticed too), leave Ctrl-C to it,
    and die of SIGTERM (a forked worker inherits the parent's handler, which unwinds)."""
    import signal
    import threading

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if os.getppid() != parent:
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()


def preload() -> None:
    """Import what a point's solve needs (the optimiser, CasADi and IPOPT's plugin): in the
    main process before a ``fork`` pool starts, so that its workers begin with it; in a
    ``spawn`` worker as its first task."""
    import casadi

    from ..optimise import pipeline  # noqa: F401

    casadi.load_nlpsol("ipopt")


def _warm() -> int:
    """A spawned worker's first task: import the optimiser while the main process is still
    reading the study (the first solve then starts warm)."""
    preload()
    return os.getpid()


def start_method() -> str:
    """``fork`` on Linux: a worker starts in a few milliseconds with the main process's
    modules (the optimiser and CasADi, imported first; the pool is made before any solve,
    lock or progress thread exists in this process). Elsewhere ``spawn`` (macOS's system
    libraries are not safe to use after a fork): each worker imports the optimiser."""
    import sys

    return "fork" if sys.platform.startswith("linux") else "spawn"


class ProcessExecutor(Executor):
    """A local pool of ``workers`` processes, all started when the pool is made (see
    :func:`start_method`). Forked workers start with the optimiser imported; a warm epsilon
    point solves in about 10 ms, so a pool pays from a few dozen solves on."""

    kind = "processes"

    def __init__(self, workers: int, method: str | None = None):
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        self.workers = workers
        self.method = method or start_method()
        if self.method == "fork":
            preload()
        self._pool = ProcessPoolExecutor(
            max_workers=workers,
            mp_context=mp.get_context(self.method),
            initializer=worker_init,
            initargs=(os.getpid(),),
        )
        # every worker is started now: a forked pool starts them all at the first submit;
        # a spawned one starts one per submit that finds no idle worker, and each imports
        # the optimiser in parallel with the main process's own start
        for _ in range(workers):
            self._pool.submit(_warm if self.method != "fork" else os.getpid)

    def imap(self, fn, items, then=None, started=None):
        from concurrent.futures import FIRST_COMPLETED, wait
        from concurrent.futures.process import BrokenProcessPool

        futures: dict = {}

        def submit(batch) -> set:
            new = {self._pool.submit(fn, task): key for key, task in batch}
            futures.update(new)
            return set(new)

        pending = submit(items)
        if started is not None and pending:
            started()
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in sorted(done, key=lambda f: futures[f]):
                try:
                    res = fut.result()
                except BrokenProcessPool:
                    raise VibroError(
                        "study: a worker process ended unexpectedly; the points finished so "
                        "far are stored (run the study again to resume)"
                    ) from None
                key = futures.pop(fut)
                if then is not None:
                    pending |= submit(then(key, res))
                yield key, res

    def close(self, abort: bool = False):
        if abort:
            for p in list((getattr(self._pool, "_processes", None) or {}).values()):
                p.terminate()
        self._pool.shutdown(wait=True, cancel_futures=True)


class DaskExecutor(Executor):
    """``dask.distributed``: a scheduler at ``address``, or a LocalCluster of ``workers``.

    Parameters
    ----------
    workers : int
        Workers of the LocalCluster (ignored with ``address``).
    address : str
        Scheduler address (``tcp://host:8786``); empty: start a LocalCluster. Give only an
        address you trust (see the module docstring).
    processes : bool
        LocalCluster workers as processes (default) or as threads of this process.
    """

    kind = "dask"

    def __init__(
        self,
        workers: int,
        address: str = "",
        processes: bool = True,
        address_name: str = "address",
    ):
        try:
            from distributed import Client
        except ImportError:
            raise InputError(
                "executor dask: dask.distributed is not installed "
                "(pip install 'vibro-design[dask]')"
            ) from None
        self.workers = workers
        self.address = address
        self._cluster = self._client = None
        self._log_level = None
        if address:
            try:
                self._client = Client(address, timeout="10s")
            except (OSError, ValueError, TypeError) as exc:
                raise InputError(
                    f"{address_name} {address!r}: cannot connect to a scheduler ({exc})",
                    address_name,
                ) from None
            return
        # the cluster's scheduler and nannies log in this process: quiet for the cluster's
        # life (LocalCluster's silence_logs only while it starts), restored by close()
        self._log_level = _quiet_logs()
        try:
            self._cluster = _local_cluster(workers, processes)
            self._client = Client(self._cluster)
        except BaseException:  # e.g. Ctrl-C while the workers start: none is left behind
            self.close(abort=True)
            raise

    def imap(self, fn, items, then=None, started=None):
        from distributed import as_completed

        keys: dict = {}

        def submit(batch) -> list:
            futs = [self._client.submit(fn, t, key=f"vibro-{k}", pure=False) for k, t in batch]
            keys.update({f.key: k for f, (k, _) in zip(futs, batch, strict=True)})
            return futs

        done = as_completed(submit(items))
        if started is not None and items:
            started()
        for fut in done:
            try:
                res = fut.result()
            except Exception as exc:  # e.g. KilledWorker: the task killed every worker tried
                raise VibroError(
                    f"study: a point failed on the Dask cluster ({type(exc).__name__}: {exc}); "
                    "the points finished so far are stored (run the study again to resume)"
                ) from None
            key = keys.pop(fut.key)
            if then is not None:
                for f in submit(then(key, res)):
                    done.add(f)
            yield key, res

    def describe(self):
        workers = len(self._client.scheduler_info().get("workers", {})) or self.workers
        return {
            "kind": self.kind,
            "workers": workers,
            "address": self.address or "LocalCluster",
        }

    def close(self, abort: bool = False):
        if abort and self._cluster is not None:
            _stop_workers(self._cluster)
        if self._client is not None:
            self._client.close()
        if self._cluster is not None:
            self._cluster.close()
        if self._log_level is not None:  # the level before the cluster
            logging.getLogger("distributed").setLevel(self._log_level)
            self._log_level = None


def _quiet_logs() -> int:
    """Set the ``distributed`` loggers of this process to :data:`CLUSTER_LOG_LEVEL` (a
    study stopped mid-task would otherwise print the scheduler's INFO lines and tracebacks
    about its closed connections, "Batched Comm Closed", around its own line); the level
    before, to restore."""
    log = logging.getLogger("distributed")
    before = log.level
    log.setLevel(CLUSTER_LOG_LEVEL)
    return before


def _stop_workers(cluster) -> None:
    """End a LocalCluster's worker processes now (the study is ending on an error or a
    signal): each nanny is told not to start its worker again, then the process is
    terminated. A worker would otherwise finish its running solve first (seconds after a
    Ctrl-C). Threads of this process (``processes=False``) have nothing to end."""
    import signal

    for nanny in list(getattr(cluster, "workers", {}).values()):
        pid = getattr(nanny, "pid", None)
        if not isinstance(pid, int) or pid == os.getpid():
            continue
        if callable(getattr(nanny, "close_gracefully", None)):
            nanny.close_gracefully(reason="study-stopped")  # no restart when it ends
        try:
            os.kill(pid, signal.SIGTERM)
        except OSError:  # already gone
            pass


#: the level of the LocalCluster's logs (its scheduler and nannies in this process, its
#: workers in theirs): the study reports what goes wrong in its own words, and a study
#: stopped mid-task would otherwise print the cluster's warnings about the lost tasks
CLUSTER_LOG_LEVEL = logging.CRITICAL
#: seconds a LocalCluster's workers may take to start [s]
CLUSTER_START_S = 120.0


def _local_cluster(workers: int, processes: bool):
    """A quiet LocalCluster of ``workers`` single-threaded workers, no dashboard (its
    scheduler's HTTP server on a free port of this host only).

    Worker processes leave Ctrl-C to this process, which stops the cluster. The cluster's
    threads are started with SIGINT blocked (:class:`_sigint_blocked`), so the worker
    processes they start inherit the block: a Ctrl-C to the terminal's process group reaches
    none of them, even while it starts (where it would print a traceback); a worker a nanny
    starts again later ignores it from :func:`dask_setup` on. This process keeps its
    handler: it is blocked only while the scheduler starts (a few hundredths of a second;
    a Ctrl-C meanwhile is delivered as the block ends), not while the workers do."""
    from distributed import LocalCluster

    options = {
        "threads_per_worker": 1,
        "processes": processes,
        "dashboard_address": None,
        "scheduler_kwargs": {"dashboard_address": "127.0.0.1:0"},
        "silence_logs": CLUSTER_LOG_LEVEL,
    }
    if not processes:
        return LocalCluster(n_workers=workers, **options)
    _resource_tracker()
    with _sigint_blocked():
        cluster = LocalCluster(n_workers=0, preload=[__name__], **options)
    import multiprocessing

    before = set(multiprocessing.active_children())
    try:
        cluster.scale(workers)
        cluster.wait_for_workers(workers, timeout=CLUSTER_START_S)
    except BaseException as exc:  # e.g. Ctrl-C: end the starting workers, not wait for them
        _stop_workers(cluster)
        for proc in set(multiprocessing.active_children()) - before:
            proc.terminate()
        cluster.close()
        if isinstance(exc, Exception):
            raise VibroError(
                f"executor dask: the LocalCluster's {workers} workers did not start within "
                f"{CLUSTER_START_S:g} s ({type(exc).__name__}: {exc})"
            ) from None
        raise
    return cluster


def _resource_tracker() -> None:
    """Start multiprocessing's resource tracker (which a spawned process needs) from the
    main thread, before the cluster's threads: started from one of them, it would unblock
    SIGINT in that thread (``resource_tracker.ensure_running``)."""
    import dask

    if dask.config.get("distributed.worker.multiprocessing-method") != "fork":
        from multiprocessing import resource_tracker

        resource_tracker.ensure_running()


class _sigint_blocked:
    """SIGINT blocked in this thread (the main thread; elsewhere nothing): the threads it
    starts meanwhile inherit the block, and so do the processes they start. A SIGINT that
    arrives meanwhile waits, and is delivered as the block ends."""

    def __enter__(self):
        import signal
        import threading

        self.on = threading.current_thread() is threading.main_thread()
        if self.on:
            signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        return self

    def __exit__(self, *exc):
        import signal

        if self.on:
            signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
        return False


def dask_setup(worker) -> None:
    """Preload of a LocalCluster's worker process (dask calls it as the worker starts):
    SIGINT ignored from here on, Ctrl-C being the study's, which stops the cluster (a worker
    of :func:`_local_cluster` has it blocked from its start; one a nanny starts again later
    does not)."""
    import signal
    import threading

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    _quiet_logs()  # the worker's own: its closed connections when the study stops


def check_workers(kind: str, workers: int, address: str = "", name: str = "workers") -> None:
    """Refuse a number of workers the executor ``kind`` cannot start: below 1, or more local
    processes than max(64, the cores); :class:`InputError` naming ``name`` (the parameter,
    or the study file's key) otherwise."""
    if not isinstance(workers, int) or workers < 1:
        raise InputError(f"{name} {workers}: must be >= 1", name)
    most = max(64, os.cpu_count() or 1)
    if kind != "serial" and not address and workers > most:
        raise InputError(f"{name} {workers}: at most {most} local worker processes", name)


def make_executor(
    kind: str,
    workers: int = 2,
    address: str = "",
    processes: bool = True,
    address_name: str = "address",
) -> Executor:
    """The executor called ``kind`` (``serial``, ``processes`` or ``dask``).

    ``address_name``: how messages name the scheduler address (the parameter, or where the
    user gave it: ``VIBRO_DESIGN_SCHEDULER``)."""
    if kind not in KINDS:
        raise InputError(f"executor {kind!r}: must be one of {', '.join(KINDS)}", "executor")
    check_workers(kind, workers, address)
    if address and kind != "dask":
        raise InputError(f"{address_name} {address!r}: only with the dask executor", address_name)
    if kind == "serial":
        return SerialExecutor()
    if kind == "processes":
        return ProcessExecutor(workers)
    return DaskExecutor(workers, address, processes, address_name)
