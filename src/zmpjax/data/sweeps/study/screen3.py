"""Print a chapter-3 screen dataset: the largest admissible impulse per variant and CoM
height, and its ratio to the cart-on-table line (Fig. 3.8a).

usage: python sweeps/study/screen3.py results/study/NAME FACTOR [FACTOR ...]
"""

import sys

import pandas as pd

import zmpjax

df = zmpjax.load(sys.argv[1])
factor = sys.argv[2:]
pd.set_option("display.width", 200, "display.max_columns", 20)
imp = df.pivot_table(index=factor, columns="com_height", values="max_impulse")
cart = df.groupby("com_height").cart_max_impulse.first()
print("largest admissible impulse [kg m/s]; last row: the cart line")
print(pd.concat([imp, cart.to_frame().T.rename(index={"cart_max_impulse": "cart"})]).round(1))
print("\nlargest admissible impulse / cart line")
print((imp / cart).round(2))
if "saturated" in df and df.saturated.any():
    print("\nsaturated bisections:", int(df.saturated.sum()))
