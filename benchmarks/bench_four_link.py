"""Four-link rollouts (issue 5): robot-steps/s of zmpjax vs MuJoCo, 2 s at 1 ms, CPU.

Rows, side by side in one run:
* zmpjax MFC (eq. 3.8) through the library's rollout (:func:`zmpjax.sim.four_link.rollout`),
  vmapped + jitted, batches 1…4096 (compile timed apart);
* MuJoCo MFC in a Python ``mj_step`` loop (controller in Python, M via mj_fullM);
* joint PD + gravity compensation, the same controller in both: zmpjax
  (τ = G(q) + Kp (q* − q) − Kd q̇) and ``mujoco.rollout`` with ``position``
  actuators (kp, kv) and body ``gravcomp`` inside the engine (C speed, threads);
* the same PD + gravity compensation in MJX (``mujoco.mjx``, optional ``bench``
  extra): ``jit(vmap(scan(mjx.step)))`` over a batch of ``mjx.Data``, the PD in
  JAX around ``mjx.step`` (held over the step, as in zmpjax) and the gravity
  compensation by body ``gravcomp`` inside MJX's RK4 (as in ``mujoco.rollout``);
  float64 like zmpjax, compile timed apart.

Each PD row checks that it ends at the same state as zmpjax PD (max |Δq|).

Usage: python benchmarks/bench_four_link.py [--batches 1 16 256 4096] [--steps 2000] [--no-mjx]
"""

from __future__ import annotations

import argparse
import os
import time

import jax
import jax.numpy as jnp
import numpy as np

import zmpjax  # noqa: F401  (float64)
from zmpjax.control import mfc
from zmpjax.models import four_link as fl
from zmpjax.models.poses import reference_pose
from zmpjax.sim.four_link import CONTROLLERS, constant, rollout

KP_PD, KD_PD = 2000.0, 200.0
DT = 1e-3

MJCF = """
<mujoco>
  <option gravity="0 0 -9.81" timestep="{dt}" integrator="RK4"/>
  <worldbody>
    <body name="shank" gravcomp="{gc}">
      <joint name="j1" type="hinge" axis="0 -1 0"/>
      <inertial pos="0 0 {lc0}" mass="{m0}" diaginertia="{J0} {J0} {J0}"/>
      <body name="thigh" pos="0 0 {L0}" gravcomp="{gc}">
        <joint name="j2" type="hinge" axis="0 -1 0"/>
        <inertial pos="0 0 {lc1}" mass="{m1}" diaginertia="{J1} {J1} {J1}"/>
        <body name="torso" pos="0 0 {L1}" gravcomp="{gc}">
          <joint name="j3" type="hinge" axis="0 -1 0"/>
          <inertial pos="0 0 {lc2}" mass="{m2}" diaginertia="{J2} {J2} {J2}"/>
          <body name="arms" pos="0 0 {L2}" gravcomp="{gc}">
            <joint name="j4" type="hinge" axis="0 -1 0"/>
            <inertial pos="0 0 {lc3}" mass="{m3}" diaginertia="{J3} {J3} {J3}"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>{act}</actuator>
</mujoco>
"""


def mj_model(pd: bool, gravcomp: bool | None = None):
    """MuJoCo model of the robot: position actuators (kp, kv) if ``pd`` else motors;
    body gravcomp on if ``gravcomp`` (default: same as ``pd``)."""
    import mujoco

    P = fl.DEFAULT
    fmt = dict(dt=DT, gc=int(pd if gravcomp is None else gravcomp))
    for i in range(4):
        fmt.update(
            {
                f"m{i}": float(P.mass[i]),
                f"J{i}": float(P.inertia[i]),
                f"L{i}": float(P.length[i]),
                f"lc{i}": float(P.com[i]),
            }
        )
    if pd:
        act = "".join(f'<position joint="j{i}" kp="{KP_PD}" kv="{KD_PD}"/>' for i in range(1, 5))
    else:
        act = "".join(f'<motor joint="j{i}"/>' for i in range(1, 5))
    return mujoco, mujoco.MjModel.from_xml_string(MJCF.format(act=act, **fmt))


def initial_states(n, seed=0):
    q_ref = np.asarray(reference_pose(0.7, params=fl.DEFAULT))
    rng = np.random.default_rng(seed)
    return q_ref, q_ref + rng.uniform(-0.05, 0.05, (n, 4)), rng.uniform(-0.2, 0.2, (n, 4))


def zmpjax_rollout(controller: str, n_steps: int):
    q_ref = jnp.asarray(reference_pose(0.7, params=fl.DEFAULT))
    zero = jnp.zeros(4)

    def one(q0, v0):
        if controller == "mfc":  # the library's closed loop (zmpjax.sim.four_link.rollout)
            ctrl = mfc.MFCController(gains=mfc.MFCGains(), params=fl.DEFAULT)
            reference = constant((q_ref, zero, zero))
            return rollout(
                CONTROLLERS["mfc"], ctrl, (q0, v0), reference, n_steps, 1, DT, params=fl.DEFAULT
            ).q_end

        def body(s, _):
            q, v = s
            tau = fl.gravity_torque(q, params=fl.DEFAULT) + KP_PD * (q_ref - q) - KD_PD * v
            return fl.rk4_step(q, v, tau, DT, params=fl.DEFAULT), None

        (q, _), _ = jax.lax.scan(body, (q0, v0), None, length=n_steps)
        return q

    return jax.jit(jax.vmap(one))


def time_zmpjax(controller, batches, n_steps):
    rows = []
    for n in batches:
        _, q0, v0 = initial_states(n)
        f = zmpjax_rollout(controller, n_steps)
        t = time.perf_counter()
        c = f.lower(q0, v0).compile()
        t_compile = time.perf_counter() - t
        c(q0, v0).block_until_ready()
        t = time.perf_counter()
        out = c(q0, v0).block_until_ready()
        t_run = time.perf_counter() - t
        assert np.all(np.isfinite(out))
        rows.append((f"zmpjax {controller}", n, n * n_steps / t_run, t_compile, np.asarray(out)))
    return rows


def time_mujoco_python_mfc(n_steps, n_robots=1):
    mujoco, model = mj_model(pd=False)
    data = mujoco.MjData(model)
    q_ref, q0, v0 = initial_states(n_robots)
    Mfull = np.zeros((4, 4))
    t = time.perf_counter()
    for r in range(n_robots):
        data.qpos[:], data.qvel[:] = q0[r], v0[r]
        mujoco.mj_forward(model, data)
        for _ in range(n_steps):
            try:
                mujoco.mj_fullM(model, data, Mfull)
            except TypeError:
                mujoco.mj_fullM(model, Mfull, data.qM)
            a = 255.0 * (q_ref - data.qpos) - 18.0 * data.qvel
            data.ctrl[:] = Mfull @ a + data.qfrc_bias
            mujoco.mj_step(model, data)
    dt = time.perf_counter() - t
    return [("MuJoCo mj_step loop (Python MFC)", n_robots, n_robots * n_steps / dt, None, None)]


def time_mujoco_rollout_pd(batches, n_steps):
    from mujoco import rollout

    mujoco, model = mj_model(pd=True)
    nthread = os.cpu_count() or 1
    datas = [mujoco.MjData(model) for _ in range(nthread)]
    q_ref, _, _ = initial_states(1)
    rows = []
    for n in batches:
        _, q0, v0 = initial_states(n)
        size = mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        state0 = np.zeros((n, size))
        for i in range(n):
            datas[0].qpos[:], datas[0].qvel[:] = q0[i], v0[i]
            mujoco.mj_getState(model, datas[0], state0[i], mujoco.mjtState.mjSTATE_FULLPHYSICS)
        ctrl = np.broadcast_to(q_ref, (n, n_steps, 4)).copy()
        rollout.rollout(model, datas, state0[:1], ctrl[:1, :10])  # warm up the pool
        t = time.perf_counter()
        state, _ = rollout.rollout(model, datas, state0, ctrl)
        dt = time.perf_counter() - t
        assert np.all(np.isfinite(state))
        q_end = state[:, -1, 1:5]  # FULLPHYSICS: time, qpos, qvel, …
        rows.append(
            (f"mujoco.rollout PD+gravcomp ({nthread} threads)", n, n * n_steps / dt, None, q_end)
        )
    return rows


def mjx_rollout(mx, n_steps: int):
    """jit(vmap) of n_steps ``mjx.step`` under τ = Kp (q* − q) − Kd q̇ (+ gravcomp in MJX)."""
    from mujoco import mjx

    q_ref = jnp.asarray(reference_pose(0.7, params=fl.DEFAULT))

    def one(d):
        def body(d, _):
            ctrl = KP_PD * (q_ref - d.qpos) - KD_PD * d.qvel
            return mjx.step(mx, d.replace(ctrl=ctrl)), None

        d, _ = jax.lax.scan(body, d, None, length=n_steps)
        return d.qpos

    return jax.jit(jax.vmap(one))


def time_mjx_pd(batches, n_steps):
    from mujoco import mjx

    _, model = mj_model(pd=False, gravcomp=True)
    mx = mjx.put_model(model)
    f = mjx_rollout(mx, n_steps)
    rows = []
    for n in batches:
        _, q0, v0 = initial_states(n)
        d0 = jax.vmap(lambda q, v: mjx.make_data(mx).replace(qpos=q, qvel=v))(
            jnp.asarray(q0), jnp.asarray(v0)
        )
        assert d0.qpos.dtype == jnp.float64
        t = time.perf_counter()
        c = f.lower(d0).compile()
        t_compile = time.perf_counter() - t
        if n * n_steps <= 1e6:  # warm-up only where it is cheap (the executable is compiled)
            c(d0).block_until_ready()
        t = time.perf_counter()
        out = np.asarray(c(d0).block_until_ready())
        t_run = time.perf_counter() - t
        assert np.all(np.isfinite(out))
        rows.append(("MJX PD+gravcomp", n, n * n_steps / t_run, t_compile, out))
    return rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--batches", type=int, nargs="+", default=[1, 16, 256, 4096])
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--no-mjx", action="store_true", help="leave out the MJX row")
    ap.add_argument("--smoke", action="store_true", help="batch 1; 50 steps; no MJX (tests)")
    args = ap.parse_args()
    if args.smoke:
        args.batches, args.steps, args.no_mjx = [1], 50, True
    print(f"load average at start: {os.getloadavg()}", flush=True)
    rows = []
    rows += time_zmpjax("mfc", args.batches, args.steps)
    rows += time_zmpjax("pd", args.batches, args.steps)
    rows += time_mujoco_python_mfc(args.steps)
    rows += time_mujoco_rollout_pd(args.batches, args.steps)
    if not args.no_mjx:
        try:
            rows += time_mjx_pd(args.batches, args.steps)
        except ImportError:
            rows.append(("MJX", 0, float("nan"), None, None))
    print(f"load average at end: {os.getloadavg()}")
    pd_end = {n: out for name, n, _, _, out in rows if name == "zmpjax pd"}
    print("| implementation | batch | robot-steps/s | compile [s] | max abs dq_end vs zmpjax PD |")
    print("|---|---:|---:|---:|---:|")
    for name, n, rate, comp, out in rows:
        if n == 0:
            print(f"| {name} | – | not installed | – | – |")
            continue
        c = "–" if comp is None else f"{comp:.1f}"
        dq = "–"
        if "PD" in name and out is not None and n in pd_end:
            dq = f"{np.max(np.abs(out - pd_end[n])):.1e}"
        print(f"| {name} | {n} | {rate:.3g} | {c} | {dq} |")
    rate = {(name, n): r for name, n, r, _, _ in rows}
    rollout = {n: r for (name, n), r in rate.items() if name.startswith("mujoco.rollout")}
    for n in args.batches:
        z = rate[("zmpjax pd", n)]
        parts = [f"batch {n}: zmpjax PD / mujoco.rollout = {z / rollout[n]:.2f}"]
        if ("MJX PD+gravcomp", n) in rate:
            mjx_rate = rate[("MJX PD+gravcomp", n)]
            parts.append(f"zmpjax PD / MJX = {z / mjx_rate:.1f}")
            parts.append(f"zmpjax MFC / MJX PD = {rate[('zmpjax mfc', n)] / mjx_rate:.1f}")
        print(", ".join(parts))


if __name__ == "__main__":
    main()
