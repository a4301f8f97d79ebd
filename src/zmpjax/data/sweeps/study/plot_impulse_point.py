"""Plot the impulse-point screen (Fig. 3.8a with the push on the torso CoM and on the
whole-body CoM) into docs/img/c3_impulse_point.png.

usage: python sweeps/study/plot_impulse_point.py results/study/c3_impulse_point
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import zmpjax

df = zmpjax.load(sys.argv[1])
fig, ax = plt.subplots(figsize=(7, 4.2))
colors = {"mfc": "C0", "atr": "C2", "mpc": "C3"}
for ctrl, color in colors.items():
    for point, ls in (("torso", "-"), ("com", "--")):
        s = df[(df.controller == ctrl) & (df.impulse_point == point)].sort_values("com_height")
        where = "torso CoM (appendix C)" if point == "torso" else "whole-body CoM"
        ax.plot(
            s.com_height,
            s.max_impulse,
            ls,
            marker="o",
            color=color,
            label=f"{ctrl.upper()}, push on the {where}",
        )
cart = df.groupby("com_height").cart_max_impulse.first()
ax.plot(cart.index, cart.values, "k-.", label="cart-on-table line (eq. 2.25)")
ax.axhline(35.0, color="0.5", lw=0.8, ls=":", label="35 kg m/s (Fig. 3.8b)")
ax.set(
    xlabel="CoM height y_c [m]",
    ylabel="largest admissible forward impulse [kg m/s]",
    title="Fig. 3.8a: where the push hits (sweeps/study/c3_impulse_point.yaml)",
)
ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
out = Path(__file__).resolve().parents[5] / "docs" / "img" / "c3_impulse_point.png"
fig.savefig(out, dpi=110, bbox_inches="tight")
print(out)
