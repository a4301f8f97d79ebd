"""The reproduction report (``zmpjax reproduce``).

Floors inside this package (imports point down only):

* :mod:`.claims` — the data types: :class:`~.claims.ClaimSpec` (a thesis
  statement, the thresholds that decide its verdict and the check that applies
  them), :class:`~.claims.Claim` (one judged claim) and :class:`~.claims.Section`;
* :mod:`.render` — Markdown and HTML rendering only; :mod:`.sweeps` — where
  the sweep files are and how a part runs one;
* the parts, one module each: :mod:`.chapter2` (with :mod:`.table_2_2`),
  :mod:`.chapter3` (with :mod:`.chapter3_figures`), :mod:`.pose`,
  :mod:`.predictive`, :mod:`.frontal` (with :mod:`.frontal_checks`);
* :mod:`.reproduce` — the orchestrator, which imports the parts statically.
"""
