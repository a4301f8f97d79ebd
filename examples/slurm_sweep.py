"""Run a zmpjax sweep on SLURM worker jobs through dask-jobqueue.

    pip install dask-jobqueue
    python examples/slurm_sweep.py sweeps/table_2_2.yaml --jobs 4 --cores 16 --queue normal
    python examples/slurm_sweep.py sweeps/table_2_2.yaml --dry-run     # print the job script only

This process (on a login node) is the client: it plans the sweep, starts a Dask
scheduler, asks SLURM for ``--jobs`` jobs of ``--cores`` single-threaded worker
processes each (``SLURMCluster``, ``cluster.scale(jobs=N)``) and writes every
parquet part itself, so the workers need the package (same checkout, same
version: ``pip install -e .`` in a shared environment) but no shared results
folder. The job script exports what a JAX worker needs:

* ``JAX_PLATFORMS=cpu`` (or ``cuda`` with ``--gpu``): no probing for other backends;
* one device and one XLA thread pool per process (``JAX_NUM_CPU_DEVICES=1``,
  ``XLA_FLAGS=--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1``,
  ``OMP/OPENBLAS/MKL_NUM_THREADS=1``): ``--cores`` processes fill the node
  without oversubscribing it, and each chunk is already a vectorised batch;
* with ``--gpu``: ``XLA_PYTHON_CLIENT_PREALLOCATE=false`` so processes share the GPU;
* ``ZMPJAX_COMPILATION_CACHE``: a folder on the shared file system, so only the
  first worker traces and compiles each function (benchmarks/RESULTS.md,
  "Cluster compilation cache"). Float64 is switched on by importing zmpjax.

A killed or pre-empted job's chunks are recomputed on the others; if the whole
allocation ends, run the same command again: finished chunks are kept.
"""

from __future__ import annotations

import argparse
from pathlib import Path


def worker_environment(cache: Path, gpu: bool) -> list[str]:
    """The ``export`` lines of the job script."""
    env = {
        "JAX_PLATFORMS": "cuda" if gpu else "cpu",
        "JAX_NUM_CPU_DEVICES": "1",
        "XLA_FLAGS": '"--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1"',
        "OMP_NUM_THREADS": "1",
        "OPENBLAS_NUM_THREADS": "1",
        "MKL_NUM_THREADS": "1",
        "ZMPJAX_COMPILATION_CACHE": str(cache),
    }
    if gpu:
        env["XLA_PYTHON_CLIENT_PREALLOCATE"] = "false"
    return [f"export {k}={v}" for k, v in env.items()]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep", type=Path, help="sweep file, e.g. sweeps/table_2_2.yaml")
    ap.add_argument(
        "--out", type=Path, default=None, help="dataset folder (default results/<name>)"
    )
    ap.add_argument("--jobs", type=int, default=2, help="SLURM jobs (default 2)")
    ap.add_argument("--cores", type=int, default=8, help="cores = worker processes per job")
    ap.add_argument("--memory", default="16GB", help="memory per job (default 16GB)")
    ap.add_argument("--walltime", default="02:00:00", help="time limit per job")
    ap.add_argument("--queue", default=None, help="SLURM partition")
    ap.add_argument("--account", default=None, help="SLURM account")
    ap.add_argument("--gpu", action="store_true", help="one GPU per job (JAX_PLATFORMS=cuda)")
    ap.add_argument(
        "--cache",
        type=Path,
        default=Path.home() / ".cache" / "zmpjax" / "jax",
        help="compilation cache on a file system every node sees (default ~/.cache/zmpjax/jax)",
    )
    ap.add_argument("--dry-run", action="store_true", help="print the job script and stop")
    args = ap.parse_args(argv)

    from dask_jobqueue import SLURMCluster
    from distributed import Client

    from zmpjax.sweep.engine import run_sweep

    cluster = SLURMCluster(
        cores=args.cores,
        processes=args.cores,  # one thread per worker process
        memory=args.memory,
        walltime=args.walltime,
        queue=args.queue,
        account=args.account,
        job_script_prologue=worker_environment(args.cache, args.gpu),
        job_extra_directives=["--gres=gpu:1"] if args.gpu else [],
    )
    with cluster:
        if args.dry_run:
            print(cluster.job_script())
            return 0
        cluster.scale(jobs=args.jobs)
        with Client(cluster) as client:
            folder = run_sweep(
                args.sweep, args.out, client=client, compilation_cache=args.cache, quiet=False
            )
    print(f"dataset: {folder}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
