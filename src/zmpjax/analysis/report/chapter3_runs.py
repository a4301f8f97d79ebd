"""The time-domain measures of the report part "Thesis chapter 3" (Fig. 3.5b, 3.7a, 3.8b, Table 3.2).

Each is a single configuration of the ``four_link_tracking``, ``four_link_basin`` or
``four_link_impulse`` scenario in record mode (:func:`zmpjax.sweep.engine.run_one`,
2 s simulated), a measure of :data:`.chapter3.PART` (``measure(data, build) -> facts``).
Table 3.2's single-run times are the median wall seconds of the configurations
:data:`TRACKING` and :func:`pushes` declare, all timed in one quiet window
(:func:`run_times`); its amortised batch times come from the basin sweeps' chunk
timings (their manifests, :func:`amortised`).
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from zmpjax.analysis.report.steps import quiet
from zmpjax.config import load_config
from zmpjax.scenarios import four_link_basin as fb
from zmpjax.scenarios import four_link_impulse as imp
from zmpjax.scenarios import four_link_tracking as trk
from zmpjax.sweep.engine import run_one
from zmpjax.sweep.schema import load_sweep

DT, N_SUB, T_SIM = 1e-3, 20, 2.0  # RK4 step, steps per MPC sample, simulated time [s]
N = round(T_SIM / DT)
PUSH = 35.0  # kg m/s, thesis Fig. 3.8b
PUSH_HEIGHT = 0.7  # m, our choice (the thesis does not give the height of Fig. 3.8b)
HEEL_TOLERANCE = 0.01  # m: the RoT lies 1 cm inside the heel (four_link.ROT)
VARIANT = "four_link_max_impulse_thesis_match"  # the thesis-matching variant's dataset

# one unbatched scenario at a time: the QP's unconstrained-first shortcut applies (mpc.py)
MPC_SINGLE = {"controller": "mpc", "mpc_qp_shortcut": True}
_TRACK = {"step_at": 1.0, "sim_time": T_SIM, "mapping": "counter"}
TRACKING = {  # Fig. 3.5b's runs, which Table 3.2 times: {controller: (scenario, overrides)}
    "mfc": (trk.SCENARIO, {**_TRACK, "controller": "mfc"}),
    "mpc": (trk.SCENARIO, {**_TRACK, **MPC_SINGLE}),
}


def pushes(impulse: float = PUSH, com_height: float = PUSH_HEIGHT, overrides=None) -> dict:
    """Fig. 3.8b's runs {controller: (scenario, overrides)}: one impulse [kg m/s] on the
    centre of body at CoM height ``com_height`` [m]; ``overrides``: further
    ``four_link_impulse`` parameters (a variant's, e.g. ``impulse_point``)."""
    base = {**(overrides or {}), "impulse": impulse, "com_height": com_height, "sim_time": T_SIM}
    return {
        "mfc": (imp.SCENARIO, {**base, "controller": "mfc"}),
        "mpc": (imp.SCENARIO, {**base, **MPC_SINGLE}),
        "atr": (imp.SCENARIO, {**base, "controller": "atr"}),
    }


def _recorded(scenario, overrides: dict) -> SimpleNamespace:
    """One configuration's record through :func:`zmpjax.sweep.engine.run_one` (compiles)."""
    return SimpleNamespace(**run_one(scenario, overrides))


def run_times(runs: dict, repeats: int = 3) -> dict:
    """Median wall seconds of one run of each ``key: (scenario, overrides)`` (Table 3.2).

    All runs are timed in one quiet window of the report (:func:`.steps.quiet`): with
    several parts at once (``zmpjax reproduce --jobs 2``, stage 2 of the pipeline: other
    parts' builds and parts run whole) the others wait at their next step, so each time
    is that of a lone run on this machine (another process's load had made a quick run
    read 47-63x instead of >= 100x, flipping the Table 3.2 verdict). Each configuration
    is run once before the window (it compiles, or is already compiled), so the window
    holds only the repeats.
    """
    for scenario, overrides in runs.values():
        run_one(scenario, overrides)
    times = {}
    with quiet():
        for key, (scenario, overrides) in runs.items():
            ts = []
            for _ in range(repeats):
                t0 = time.perf_counter()
                run_one(scenario, overrides)
                ts.append(time.perf_counter() - t0)
            times[key] = float(np.median(ts))
    return times


def tracking_runs() -> dict:
    """Fig. 3.5b: MFC and MPC on the same Kajita reference (ZMP step at 1 s, 2 s, y_c 0.7 m)."""
    traces = {k: _recorded(*v) for k, v in TRACKING.items()}
    mfc = traces["mfc"]
    return dict(
        ref=(mfc.com_ref, mfc.planned, mfc.desired),
        traces=traces,
        rms={k: float(tr.com_rms_error) for k, tr in traces.items()},
        rms_mapped={k: float(tr.com_rms_error_mapped) for k, tr in traces.items()},
        mapping_rms=float(mfc.mapping_rms_error),
        zmp_dev={k: float(tr.zmp_max_dev) for k, tr in traces.items()},
        stable={k: bool(tr.stable) for k, tr in traces.items()},
    )


def basin_example(x0: float = 0.0, v0: float = 0.65) -> dict:
    """Fig. 3.7a: cart reference from (x0, ẋ0) and the four-link CoM under MFC and MPC."""
    base = {"x0": x0, "v0": v0, "sim_time": T_SIM}
    traces = {
        "mfc": _recorded(fb.SCENARIO, {**base, "controller": "mfc"}),
        "mpc": _recorded(fb.SCENARIO, {**base, **MPC_SINGLE}),
    }
    mfc = traces["mfc"]
    return dict(
        cart=(mfc.cart_x, mfc.cart_v, mfc.cart_a, mfc.cart_zmp),
        traces=traces,
        stable={k: bool(tr.stable) for k, tr in traces.items()},
        x0=x0,
        v0=v0,
    )


def push_responses(impulse: float = PUSH, com_height: float = PUSH_HEIGHT, overrides=None):
    """Fig. 3.8b: responses to one impulse on the centre of body under MFC, ATR and MPC
    (the runs of :func:`pushes`, same arguments)."""
    traces = {k: _recorded(*v) for k, v in pushes(impulse, com_height, overrides).items()}
    return dict(
        traces=traces,
        stable={k: bool(tr.stable) for k, tr in traces.items()},
        impulse=impulse,
        com_height=com_height,
    )


def variant_overrides(sweep: Path) -> dict:
    """The ``four_link_impulse`` parameters of the base config of the variant's sweep file
    (``configs/thesis_match_four_link.yaml``: ``impulse_point: com``)."""
    known = set(imp.SCENARIO.param_names)
    config = load_sweep(sweep).config_path
    return {k: v for k, v in load_config(config).items() if k in known}


def amortised(folder: Path) -> tuple[float, int]:
    """(execution seconds per configuration, batch size) from a sweep's chunk timings."""
    manifest = json.loads((Path(folder) / "manifest.json").read_text())
    chunks = [c for c in manifest["chunks"] if c.get("status") == "done"]
    rows = sum(c["rows"] for c in chunks)
    return sum(c["seconds"] for c in chunks) / max(rows, 1), int(manifest["batch"])


# ----------------------------------------------------------------------------- measures


def tracking(data, build) -> dict:
    """Measure: Fig. 3.5b's runs (:func:`tracking_runs`)."""
    return dict(track=tracking_runs())


def example(data, build) -> dict:
    """Measure: Fig. 3.7a's run (:func:`basin_example`)."""
    return dict(example=basin_example())


def push(data, build) -> dict:
    """Measure: Fig. 3.8b's runs, default and thesis-matching variant (the variant sweep
    file's base config)."""
    overrides = variant_overrides(build.files[VARIANT])
    return dict(push=push_responses(), push_variant=push_responses(overrides=overrides))


def times(data, build) -> dict:
    """Measure: Table 3.2's times [s]: ``single`` {(problem, controller): median of one
    run}, all in one quiet window (:func:`run_times`); ``amortised`` {controller:
    (seconds per basin run in a sweep batch, batch size)} from the basin sweeps' manifests."""
    runs = {("track", c): run for c, run in TRACKING.items()}
    runs |= {("push", c): run for c, run in pushes().items() if c != "atr"}
    return dict(
        single=run_times(runs),
        amortised={c: amortised(build.folders[f"four_link_basin_{c}"]) for c in ("mfc", "mpc")},
    )
