"""ZMP preview control pattern generator (Kajita 2003, Katayama 1985).

Thesis §1.3, eq. 1.14–1.20; SPEC §2.1 (which fixes the thesis's eq. 1.16 typo:
the output row is C = [1, 0, −z_c/g]).

Cart-table model sampled at T, state x_k = [x, ẋ, ẍ], input jerk u_k:

    A = [[1, T, T²/2], [0, 1, T], [0, 0, 1]]   B = [T³/6, T²/2, T]ᵀ
    p_k = C x_k,  C = [1, 0, −z_c/g]

Augmented (incremental) system with state [Σe; Δx]:

    Ã = [[1, CA], [0, A]],  B̃ = [CB; B],  Ĩ = [1; 0; 0; 0],  Q̃ = diag(Qe, Qx I)
    P̃ = DARE(Ã, B̃, Q̃, R),  K̃ = (R + B̃ᵀP̃B̃)⁻¹ B̃ᵀP̃Ã = [G_i, G_x]
    Ã_c = Ã − B̃K̃,  X̃_1 = −Ã_cᵀ P̃ Ĩ,  X̃_j = Ã_cᵀ X̃_{j−1}
    G_p(1) = −G_i,  G_p(j) = (R + B̃ᵀP̃B̃)⁻¹ B̃ᵀ X̃_{j−1}  (j ≥ 2)

Control law (eq. 1.20):  u_k = −G_i Σ_{i≤k} e_i − G_x x_k − Σ_{j=1}^{N_L} G_p(j) p_ref,k+j,
with e_i = p_i − p_ref,i and the reference held at its last value past the end.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import jax
import jax.numpy as jnp
from jax import Array

from zmpjax.config import cart_defaults
from zmpjax.control.dare import dare_residual, solve_dare
from zmpjax.models.cart_table import cart_table_matrices
from zmpjax.params import check_arg, check_count, param, traced

_D = cart_defaults()
DARE_RESIDUAL = 1e-6  # float64, relative: a concrete call whose Riccati solution misses it raises


# the preview generator's own weights act only when it generates the reference (T is
# every generator's grid)
_PREVIEW = dict(acts_with={"generator": "preview"})


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class PreviewTuning:
    """The preview generator's tuning (SPEC §2.1, §2.4a); sweep columns ``preview_<field>``
    (``group(PreviewTuning, prefix="preview_")``). T [s] is also the generator grid."""

    T: Array = param(_D["preview_T"], "s", "generator sampling time T", low=0.0005, high=0.1)
    horizon: Array = param(
        _D["preview_horizon"], "s", "preview horizon", low=0.0, high=10.0, low_open=True, **_PREVIEW
    )
    Qe: Array = param(_D["preview_Qe"], "", "ZMP error weight", low=0.0, low_open=True, **_PREVIEW)
    Qx: Array = param(_D["preview_Qx"], "", "state increment weight", low=0.0, **_PREVIEW)
    R: Array = param(
        _D["preview_R"], "", "jerk increment weight", low=0.0, low_open=True, **_PREVIEW
    )


@jax.tree_util.register_dataclass
@dataclass(frozen=True)
class PreviewGains:
    """Preview-control gains of eq. 1.20.

    Gi: () integral gain on the ZMP error.  Gx: (3,) state gain.
    Gp: (n_preview,) preview gains G_p(1..N_L) (Gp[0] = −Gi).
    """

    Gi: Array
    Gx: Array
    Gp: Array


def preview_gains(
    com_height: Array,
    T: Array,
    Qe: Array,
    Qx: Array,
    R: Array,
    n_preview: int,
    gravity: Array,
) -> PreviewGains:
    """Katayama/Kajita preview gains (SPEC §2.1).

    Args:
      com_height: z_c [m].  T: sampling time [s].  Qe, Qx, R: cost weights of
        eq. 1.19 (Qx weighs every state increment equally).
      n_preview: static preview length N_L (samples).

    Returns:
      PreviewGains with Gi (), Gx (3,), Gp (n_preview,). Jittable,
      vmappable over com_height, T and the weights, differentiable.

    Called with concrete values (not under jit/vmap), the arguments are checked first
    (numbers; com_height, T, Qe, R, gravity > 0, Qx >= 0, finite; n_preview an integer
    >= 1) and the Riccati solution after (finite, relative residual <= 1e-6): one
    ValueError or TypeError naming the argument otherwise.
    """
    where = "preview_gains"
    pos = dict(low=0.0, low_open=True, scalar=True)
    check_arg(where, "com_height", com_height, unit="m", **pos)
    check_arg(where, "T", T, unit="s", **pos)
    check_arg(where, "Qe", Qe, **pos)
    check_arg(where, "Qx", Qx, low=0.0, scalar=True)
    check_arg(where, "R", R, **pos)
    check_count(where, "n_preview", n_preview)
    check_arg(where, "gravity", gravity, unit="m/s²", **pos)
    A, B, C = cart_table_matrices(com_height, T, gravity)
    CA = C @ A
    At = jnp.block([[jnp.ones((1, 1)), CA[None, :]], [jnp.zeros((3, 1)), A]])
    Bt = jnp.concatenate([jnp.atleast_1d(C @ B), B])[:, None]
    Qt = jnp.diag(
        jnp.concatenate([jnp.atleast_1d(jnp.asarray(Qe, float)), jnp.full(3, Qx, dtype=float)])
    )
    Rm = jnp.asarray(R, dtype=float).reshape(1, 1)
    P = solve_dare(At, Bt, Qt, Rm)  # its residual is checked below, naming the weights
    S = (Rm + Bt.T @ P @ Bt)[0, 0]
    K = (Bt.T @ P @ At)[0] / S
    Gi, Gx = K[0], K[1:]
    Ac = At - Bt @ K[None, :]
    It = jnp.array([1.0, 0.0, 0.0, 0.0])
    X1 = -Ac.T @ P @ It

    def next_gain(X, _):
        return Ac.T @ X, (Bt[:, 0] @ X) / S

    _, Gp_tail = jax.lax.scan(next_gain, X1, None, length=n_preview - 1)
    Gp = jnp.concatenate([jnp.atleast_1d(-Gi), Gp_tail])
    if not traced(P, Gp):  # concrete: the solution is checked (docstring)
        residual = float(dare_residual(P, At, Bt, Qt, Rm))
        tol = DARE_RESIDUAL if P.dtype == jnp.float64 else jnp.inf
        if not (residual <= tol and bool(jnp.all(jnp.isfinite(Gp)))):
            raise ValueError(
                f"{where}: no accurate preview gains for com_height={float(com_height):g} m, "
                f"T={float(T):g} s, Qe={float(Qe):g}, Qx={float(Qx):g}, R={float(R):g}: the "
                f"Riccati solution's relative residual is {residual:.2g} (allowed "
                f"{DARE_RESIDUAL:g}), the problem is too ill-conditioned for float64"
            )
    return PreviewGains(Gi=Gi, Gx=Gx, Gp=Gp)


def preview_feedforward(Gp: Array, p_ref: Array) -> Array:
    """f_k = Σ_{j=1}^{N_L} G_p(j) p_ref[k+j] for every k, the reference held past its end.

    Gp: (N_L,) preview gains.  p_ref: (n,) desired ZMP [m].  Returns (n,).
    """
    n, NL = p_ref.shape[0], Gp.shape[0]
    future = jnp.concatenate([p_ref[1:], jnp.full(NL, p_ref[-1])])  # p_ref[k+1], held past the end
    # correlation f_k = Σ_j Gp[j] future[k+j] by FFT: batched direct convolutions are slow
    # in XLA on the CPU (grouped convolution), an FFT is O(n log n) and vmaps well.
    size = 1 << math.ceil(math.log2(future.shape[0] + NL))
    spectrum = jnp.fft.rfft(future, size) * jnp.conj(jnp.fft.rfft(Gp, size))
    return jnp.fft.irfft(spectrum, size)[:n]


def preview_reference(
    gains: PreviewGains, p_ref: Array, com_height: Array, T: Array, gravity: Array
) -> tuple[Array, Array]:
    """Run the preview controller over a desired ZMP sequence.

    Args:
      gains: from :func:`preview_gains` (same com_height and T).
      p_ref: (n,) desired ZMP [m] at t_k = kT.
      com_height: z_c [m].  T: sampling time [s].

    Returns:
      states: (n, 3) reference CoM [x, ẋ, ẍ] at t_k, starting at rest at p_ref[0].
      jerk: (n,) input u_k [m/s³] applied on [t_k, t_{k+1}).
    The planned ZMP is ``states @ C`` (thesis Fig. 2.6a: it overshoots p_ref).
    Concrete arguments are checked as in :func:`preview_gains` (p_ref: a non-empty
    finite (n,) array; the gains finite, of their shapes) and the reference after (finite).
    """
    where = "preview_reference"
    if not isinstance(gains, PreviewGains):
        raise TypeError(
            f"{where}: gains must be the PreviewGains of preview_gains(...), "
            f"got {type(gains).__name__}"
        )
    gi, gx, gp = (check_arg(where, f"gains.{k}", getattr(gains, k)) for k in ("Gi", "Gx", "Gp"))
    shapes = [None if v is None else v.shape for v in (gi, gx, gp)]
    if None not in shapes and (shapes[:2] != [(), (3,)] or len(shapes[2]) != 1 or not gp.size):
        raise ValueError(
            f"{where}: gains must hold Gi (), Gx (3,) and Gp (n_preview,), got shapes "
            f"{', '.join(map(str, shapes))}"
        )
    pos = dict(low=0.0, low_open=True, scalar=True)
    check_arg(where, "com_height", com_height, unit="m", **pos)
    check_arg(where, "T", T, unit="s", **pos)
    check_arg(where, "gravity", gravity, unit="m/s²", **pos)
    ref = check_arg(where, "p_ref", p_ref, unit="m")
    if ref is not None and (ref.ndim != 1 or ref.size == 0):
        raise ValueError(
            f"{where}: p_ref must be a non-empty (n,) array [m], got shape {ref.shape}"
        )
    A, B, C = cart_table_matrices(com_height, T, gravity)
    ff = preview_feedforward(gains.Gp, p_ref)
    x0 = jnp.array([p_ref[0], 0.0, 0.0])

    def step(carry, inputs):
        x, esum = carry
        pr, f = inputs
        esum = esum + (C @ x - pr)
        u = -gains.Gi * esum - gains.Gx @ x - f
        return (A @ x + B * u, esum), (x, u)

    _, (states, jerk) = jax.lax.scan(step, (x0, jnp.zeros(())), (p_ref, ff))
    if not traced(states, jerk) and not bool(jnp.all(jnp.isfinite(states))):
        raise ValueError(f"{where}: the reference overflows float: p_ref or the gains too large")
    return states, jerk
