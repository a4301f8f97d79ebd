"""Sweep engine: YAML sweep -> validated grid -> chunked ``jit(vmap(run))`` -> parquet dataset.

Modules, in data-flow order: :mod:`~zmpjax.sweep.spec` (a sweep file's structure),
:mod:`~zmpjax.sweep.schema` (sweep files, validation),
:mod:`~zmpjax.sweep.grid` (Cartesian product, static groups, chunks),
:mod:`~zmpjax.sweep.plan` (checks and static sizes per block, before tracing),
:mod:`~zmpjax.sweep.execute` (compiled batched call per chunk, its cache, ``run_one``),
:mod:`~zmpjax.sweep.columns` (Arrow <-> NumPy columns),
:mod:`~zmpjax.sweep.storage` (file layout, atomic writes, ``load``),
:mod:`~zmpjax.sweep.dataset` (writing a dataset folder: parts, manifest),
:mod:`~zmpjax.sweep.distributed` (Dask backend),
:mod:`~zmpjax.sweep.engine` (``run_sweep``: wires them, in process or on Dask).
Imports point down this list; the CLI verbs over them are :mod:`zmpjax.cli`.
"""
