"""The reproduction report (``zmpjax reproduce``).

Floors inside this package (imports point down only):

* :mod:`.claims` — the data types: :class:`~.claims.ClaimSpec` (a thesis
  statement, the thresholds that decide its verdict and the check that applies
  them), :class:`~.claims.Claim` (one judged claim) and :class:`~.claims.Section`;
* :mod:`.render` — Markdown and HTML rendering only; :mod:`.sweeps` — where
  the sweep files are and how a part runs one;
* :mod:`.pipeline` — :class:`~.pipeline.Part`, a part declared as data, and the plan of
  every part's sweeps;
* the parts, one module each (its ``PART``): :mod:`.chapter2` (with
  :mod:`.chapter2_claims`, :mod:`.single_support`, :mod:`.table_2_2`),
  :mod:`.chapter3` (with :mod:`.chapter3_runs`, :mod:`.chapter3_figures`,
  :mod:`.chapter3_claims`), :mod:`.pose`, :mod:`.stepping`, :mod:`.robustness`,
  :mod:`.predictive` (with :mod:`.predictive_records`), :mod:`.generator_comparison`,
  :mod:`.frontal` (with :mod:`.frontal_checks`);
* :mod:`.runner` — plans and runs the sweeps, builds the parts;
  :mod:`.reproduce` — the orchestrator, which imports the parts statically.
"""
