"""Running independent trials in parallel: local worker processes, or an existing Ray cluster.

Every trial carries its own seed, so the results are the same whichever executor runs them
and however many workers it has; they come back in the order of the jobs.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor


def map_runs(
    fn: Callable, jobs: Iterable, *, workers: int = 2, ray_address: str | None = None
) -> Iterator:
    """Yields fn(job) for each job, in order.

    ``ray_address`` is passed to ``ray.init`` ("auto" for a running cluster, "local" starts
    one on this machine); otherwise ``workers`` local processes run the jobs.
    """
    jobs = list(jobs)
    if ray_address is None:
        if workers == 1:
            yield from map(fn, jobs)
            return
        with ProcessPoolExecutor(max_workers=workers) as pool:
            yield from pool.map(fn, jobs)
        return
    try:
        import ray
    except ImportError:
        raise RuntimeError("--ray needs the ray package: pip install 'ray>=2.9'") from None
    started = not ray.is_initialized()
    if started:
        ray.init(
            address=None if ray_address == "local" else ray_address,
            num_cpus=workers if ray_address == "local" else None,
            include_dashboard=False,
            log_to_driver=False,
        )
    try:
        remote = ray.remote(fn)
        refs = [remote.remote(job) for job in jobs]
        for ref in refs:
            yield ray.get(ref)
    finally:
        if started:
            ray.shutdown()
