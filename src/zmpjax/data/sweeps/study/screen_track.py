"""Print a Fig. 3.5b screen dataset: MPC's CoM RMS tracking error per variant, MFC's, and
their ratio (the thesis: MPC's error is three times MFC's), against the Kajita CoM
reference and against the CoM of the mapped joint reference q_ref.

usage: python sweeps/study/screen_track.py results/study/NAME FACTOR [FACTOR ...]
"""

import sys

import pandas as pd

import zmpjax

df = zmpjax.load(sys.argv[1])
factor = sys.argv[2:]
pd.set_option("display.width", 200, "display.max_columns", 20)
mfc = df[df.controller == "mfc"]
mpc = df[df.controller == "mpc"]
ref = float(mfc.com_rms_error.iloc[0])
ref_mapped = float(mfc.com_rms_error_mapped.iloc[0])
print(
    f"MFC CoM RMS error {ref * 1e3:.3f} mm vs the Kajita CoM, {ref_mapped * 1e3:.4f} mm vs "
    f"the CoM of q_ref; the mapping's own error {mfc.mapping_rms_error.iloc[0] * 1e3:.3f} mm "
    f"(all MFC rows equal: {bool((mfc.com_rms_error == ref).all())})"
)
for col, scale, label in (
    ("com_rms_error", 1e3, "MPC CoM RMS error [mm]"),
    ("com_rms_error_mapped", 1e3, "MPC CoM RMS error vs q_ref's CoM [mm]"),
    ("zmp_max_dev", 1e3, "MPC max |ZMP - planned| [mm]"),
):
    print(f"\n{label}")
    print(
        (mpc.pivot_table(index=factor[0], columns=factor[1:] or None, values=col) * scale).round(3)
    )
print("\nMPC / MFC CoM RMS error (thesis: 3)")
print(
    (
        mpc.pivot_table(index=factor[0], columns=factor[1:] or None, values="com_rms_error") / ref
    ).round(2)
)
print("\nMPC / MFC CoM RMS error vs q_ref's CoM")
print(
    (
        mpc.pivot_table(index=factor[0], columns=factor[1:] or None, values="com_rms_error_mapped")
        / ref_mapped
    ).round(1)
)
print("\nstable:", int(mpc.stable.sum()), "/", len(mpc))
