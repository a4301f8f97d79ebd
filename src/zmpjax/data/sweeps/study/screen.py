"""Print the Fig. 2.8-like failure pattern of a study dataset per variant.

usage: python sweeps/study/screen.py results/study/NAME [FACTOR ...]
Rows: variant x z_c x T_S; columns f_DS; '#' stable, '.' unstable
(failure mode z = ZMP exit, c = CoM not recovered).
"""

import sys

import pandas as pd

import zmpjax

df = zmpjax.load(sys.argv[1])
factors = sys.argv[2:]
df["mark"] = df.apply(
    lambda r: "#" if r.stable else ("z" if r.failure_mode == "zmp_exit" else "c"), axis=1
)
idx = [*factors, "com_height", "step_time"]
t = df.pivot_table(index=idx, columns="double_support", values="mark", aggfunc="first")
t.columns = [f"{c:.1f}" for c in t.columns]
pd.set_option("display.width", 250, "display.max_columns", 20, "display.max_rows", 500)
print(t)
if "planned_zmp_error" in df:
    print(
        df.groupby([*factors, "double_support"] if factors else ["double_support"])[
            "planned_zmp_error"
        ]
        .max()
        .unstack(-1)
        .round(3)
        if factors
        else df.groupby("double_support")["planned_zmp_error"].max().round(3)
    )
