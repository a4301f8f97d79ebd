"""Sweep engine: YAML sweep -> validated grid -> chunked ``jit(vmap(run))`` -> parquet dataset.

Modules, in data-flow order: :mod:`~zmpjax.sweep.schema` (sweep files, validation),
:mod:`~zmpjax.sweep.grid` (Cartesian product, static groups, chunks),
:mod:`~zmpjax.sweep.engine` (compilation, execution, ``run_sweep``),
:mod:`~zmpjax.sweep.dataset` (writing a dataset folder: parts, manifest),
:mod:`~zmpjax.sweep.storage` (file layout, atomic writes, ``load``),
:mod:`~zmpjax.sweep.distributed` (Dask backend), :mod:`~zmpjax.sweep.commands` (CLI verbs).
"""
