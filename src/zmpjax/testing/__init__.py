"""Test support shared by ``tests/`` and ``benchmarks/`` (as :mod:`numpy.testing` is).

* :mod:`~zmpjax.testing.numpy_cart` (on :mod:`~zmpjax.testing.numpy_preview`,
  gait and preview gains): an independent NumPy/SciPy implementation
  of the walking push test, the reference of ``cart_walking`` in the tests and
  the NumPy baseline of ``benchmarks/bench_cart_walking.py`` (needs SciPy, in
  the ``dev`` extra);
* :mod:`~zmpjax.testing.push_scan`: plain push-test runs per push size, the
  brute-force reference of the robustness search (issue 27);
* :mod:`~zmpjax.testing.toy_scenario`: a damped-oscillator scenario with a
  closed form, for the sweep-engine tests and ``benchmarks/bench_engine.py``;
  importing it registers ``toy_oscillator`` (nothing in the package imports it,
  so the registry of a normal run does not list it).

They import from the package's lower layers only and no library module imports
them: ``testing`` is the top layer of :mod:`zmpjax.layers`. Installed with the
package, they need no ``sys.path`` edits, and a Dask worker finds the toy
scenario's module (``Sweep.scenario_module``) wherever zmpjax is installed.
"""
