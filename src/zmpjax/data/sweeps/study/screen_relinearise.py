"""Compare a basin dataset's verdicts per ``mpc_relinearise_every`` with every-sample
linearisation (k = 1): stable counts, the starts whose verdict differs, and the ZMP margin
[m] those starts had at k = 1 (issue 14).

usage: python sweeps/study/screen_relinearise.py results/study/c3_basin_mpc_relinearise
"""

import sys

import numpy as np
import pandas as pd

import zmpjax

df = zmpjax.load(sys.argv[1])
pd.set_option("display.width", 200)
key = ["x0", "v0"]
base = df[df.mpc_relinearise_every == 1].set_index(key)
print(f"k = 1: {int(base.stable.sum())} of {len(base)} starts stable")
for k in sorted(set(df.mpc_relinearise_every) - {1}):
    o = df[df.mpc_relinearise_every == k].set_index(key).loc[base.index]
    flips = o.stable != base.stable
    both = (o.stable & base.stable).to_numpy()
    dm = np.abs(o.zmp_margin.to_numpy() - base.zmp_margin.to_numpy())[both]
    print(
        f"k = {k}: {int(o.stable.sum())} stable, {int(flips.sum())} verdicts differ "
        f"({int((o.stable & ~base.stable).sum())} gained, {int((~o.stable & base.stable).sum())} "
        f"lost); |ZMP margin at k = 1| of those <= {np.abs(base.zmp_margin[flips]).max():.2e} m; "
        f"least margin at k among them {o.zmp_margin[flips].min():.2e} m; "
        f"max |Δ margin| on starts stable in both {dm.max():.2e} m"
    )
