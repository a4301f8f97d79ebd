"""Print the Fig. 3.7b screen: four-link vs cart basin (Jaccard inside / outside the RoT)
per ZMP-test tolerance, and how far the four-link ZMP leaves the RoT where the cart is
stable but the four-link fails the strict test inside the RoT.

usage: python sweeps/study/screen_basin.py results/study/c3_basin_mfc [more datasets ...]
"""

import sys

import numpy as np
import pandas as pd

import zmpjax
from zmpjax.models.four_link import ROT

TOLERANCES = (0.0, 0.5e-3, 1e-3, 2e-3, 5e-3, 10e-3, 20e-3)  # m beyond the RoT

rows, over = [], []
for path in sys.argv[1:]:
    df = zmpjax.load(path)
    name = df.controller.iloc[0].upper() if "controller" in df else path
    inside = (df.x0 >= ROT[0]) & (df.x0 <= ROT[1])
    for tol in TOLERANCES:
        ok = df.end_ok & df.qp_ok & (df.zmp_margin >= -tol)
        row = {"controller": name, "tolerance [mm]": tol * 1e3}
        for region, m in (("inside", inside), ("outside", ~inside)):
            c, f = df.cart_stable[m], ok[m]
            union = int((c | f).sum())
            row[f"Jaccard {region}"] = (c & f).sum() / union if union else 1.0
            row[f"4-link/cart {region}"] = f"{int(f.sum())}/{int(c.sum())}"
        rows.append(row)
    # cart stable, four-link strict-unstable, inside the RoT: by how much and why
    miss = inside & df.cart_stable & ~df.stable
    m = df[miss]
    over.append(
        {
            "controller": name,
            "cart-stable inside RoT": int((inside & df.cart_stable).sum()),
            "four-link strict fails there": len(m),
            "of which end state ok": int(m.end_ok.sum()),
            "ZMP beyond the RoT median [mm]": float(np.median(-m.zmp_margin)) * 1e3
            if len(m)
            else 0.0,
            "max [mm]": float(np.max(-m.zmp_margin)) * 1e3 if len(m) else 0.0,
        }
    )
pd.set_option("display.width", 200, "display.max_columns", 20)
print(pd.DataFrame(rows).round(2).to_string(index=False))
print()
print(pd.DataFrame(over).round(2).to_string(index=False))
