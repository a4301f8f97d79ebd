"""The stability-map kinds of :mod:`zmpjax.analysis.maps` (``zmpjax plot --kind``), as
plain data, so the command line's parser lists them without importing matplotlib or
pandas (issue 26)."""

from __future__ import annotations

# --kind name: plot_map keyword arguments
KINDS = {
    "step_map": {"x": "step_time", "y": "step_size"},  # Fig. 2.7
    "ds_map": {"x": "double_support", "y": "step_time"},  # Fig. 2.8
    "ds_speed_map": {"x": "double_support", "y": "speed"},  # Fig. 2.8, speed axis
    "margin_map": {"x": "step_time", "y": "step_size", "value": "worst_zmp_margin", "agg": "min"},
}
# robustness datasets (cart_walking_robustness, issue 15): the least over the averaged axes
ROBUSTNESS_KINDS = {
    "robustness_map": {"x": "step_time", "y": "step_size", "value": "robustness", "agg": "min"},
    "robustness_ds_map": {
        "x": "double_support",
        "y": "step_time",
        "value": "robustness",
        "agg": "min",
    },
}
ALL_KINDS = {**KINDS, **ROBUSTNESS_KINDS}
