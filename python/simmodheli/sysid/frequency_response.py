"""Frequency responses estimated from flight records: composite Welch estimates over several
windows, with coherence and random error; single-input (H1), conditioned multiple-input (MISO)
and instrumental-variable (closed-loop) estimates; and the analytic response of a linear model
to compare them with.

Method (the sources are cited where each step is made):

1. Spectral matrices. Every channel (inputs, outputs, instruments) of every record is cut into
   segments of each window length, with 80 % overlap (CIFER's choice: Tischler & Remple,
   *Aircraft and Rotorcraft System Identification*, 2nd ed., AIAA 2012, ch. 7), each
   segment's mean removed and a Hann window applied; the one-sided cross-spectral matrix
   G_ab = E[conj(A) B] of all channel pairs is averaged over the segments of all records
   together (Welch's method; Bendat & Piersol, *Random Data*, 4th ed., Wiley 2010, ch. 11).
   Summing over records is what lets sequential single-axis sweeps give a full-rank input
   spectral matrix. Each window's spectra are interpolated linearly (complex) from its FFT bins
   onto a common log-spaced frequency grid, and a window is used only from w = 20 / T_win up
   (about three cycles a window: Tischler & Remple's rule, ch. 8, whose shortest window
   20 / w_max serves only the top of the band), where its leakage bias is small.
2. Estimates per window and frequency, H (outputs x inputs):

   * one input: H1 = G_xy / G_xx with the ordinary coherence abs(G_xy)^2 / (G_xx G_yy);
   * several inputs: the conditioned estimate H^T = G_xx^-1 G_xy (Bendat & Piersol ch. 7
     and 9), with each input's partial coherence with the output conditioned on the other
     inputs (from the inverse of the augmented spectral matrix) and the multiple coherence
     1 - 1 / (G_yy [G^-1]_yy). An input matrix whose coherence-normalized condition number
     exceeds ``max_condition`` (correlated inputs without independent content) is not used
     at that frequency; frequencies where no window has a usable one are left out and listed
     (``excluded_hz``), and where none has one anywhere a ValueError names the inputs;
   * instruments r (the injected excitations): H^T = G_rx^-1 G_ry, the indirect estimate,
     unbiased in closed loop because the noise that feedback carries into x is uncorrelated
     with r (Tischler & Remple ch. 5; Soderstrom & Stoica, *System Identification*, 1989,
     ch. 8).

3. Random error: the normalized random error of abs(H) (Bendat & Piersol ch. 9), from the
   estimate's covariance Cov(h_k) = A G_rr A^H G_vv,k / n_d' with A = G_xx^-1 (r = x) for
   the conditioned estimate, A = G_rx^-1 for the instrumental one, G_vv,k the residual
   spectrum of output k and n_d' = n_d - q + 1 (the least-squares and instrumental-variable
   covariances in each frequency bin; Soderstrom & Stoica ch. 8):
   eps_ki = sqrt(G_vv,k [A G_rr A^H]_ii / (2 n_d')) / abs(H_ki). With one input this is
   Bendat & Piersol's sqrt(1 - g^2) / (abs(g) sqrt(2 n_d)); with several it is
   sqrt(1 - g_p^2) / (abs(g_p) sqrt(2 n_d')), g_p the partial coherence. n_d is the effective
   number of averages of Welch's method with overlap (Welch 1967: the variance ratio
   (1/K) [1 + 2 sum_j (1 - j/K) rho_j^2], rho_j the window's overlap correlation), summed
   over the records. The standard deviation of the phase is the same number in radians. For
   the instrumental estimate the coherence reported is the equivalent one,
   1 / (1 + 2 n_d' eps^2), which marks the pairs the instruments determine (a small
   cross-coupling of a well-predicted output gets a large relative error and a low one).
   The random error does not include the bias of finite resolution (Hann windows smear a
   sharp resonance or antiresonance over about 2 / T_win Hz).
4. Composite (CIFER's idea, Tischler & Remple ch. 8: long windows for low frequencies, short
   ones for high): at each frequency the windows' estimates are averaged in log-magnitude and
   phase with inverse mean-square-error weights 1 / (eps^2 + b^2): eps the random error, b an
   estimate of the resolution bias, the part of a window's difference from the next longer
   window that the two random errors do not explain (short windows smear a sharp
   antiresonance; without b, their small random error would let them dominate there);
   coherence likewise; the composite error is
   the weighted mean of the windows' errors, the bound for fully correlated estimates (they
   come from the same data), so it is never optimistic.
5. Zero-order hold. When each record's metadata has ``input_hold_s`` = h (the inputs are a
   staircase held over h, a sampled-data loop's output, and h is a whole number of sample
   intervals dt), the logged input samples hold over each dt, so the estimate from the samples
   is G(jw) (1 - exp(-j w dt)) / (j w dt); it is divided by that so that the result
   estimates the continuous-time G(jw). (The hold's length is h, but the samples resolve the
   staircase; a record logged at the loop rate has dt = h.)
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional, Sequence, Tuple

import numpy as np
import scipy.linalg
import scipy.fft

from .record import stack

__all__ = ["frequency_response", "FrequencyResponse", "model_response", "default_windows", "averages",
           "OVERLAP", "N_WINDOWS", "MIN_COHERENCE", "MAX_CONDITION", "MIN_AVERAGES"]

#: Segment overlap (CIFER's 80 %, Tischler & Remple 2012, ch. 7).
OVERLAP = 0.8
#: Number of windows of the default composite (CIFER's five).
N_WINDOWS = 5
#: The coherence below which a fit should not use a point (Tischler & Remple's 0.6); the
#: estimate is refused where no frequency reaches it.
MIN_COHERENCE = 0.6
#: The largest normalized random error of an input's cross-spectrum with the instruments at
#: which an instrumental estimate is trusted (beyond it the instrument is weak).
WEAK_INSTRUMENT = 0.3
#: The largest coherence-normalized condition number of an input spectral matrix used.
MAX_CONDITION = 100.0
#: The fewest effective averages a window may have with one input (one more per further input):
#: with fewer, the coherence estimate is biased towards one (Bendat & Piersol ch. 9: the bias
#: of g^2 is about (1 - g^2)^2 / n_d) and spurious peaks of it pass for a response.
MIN_AVERAGES = 5.0
#: Default number of log-spaced frequencies of the composite.
N_FREQUENCIES = 100
#: A window of T seconds is used from w = MIN_WINDOW_RADIANS / T up, and the shortest default
#: window is MIN_WINDOW_RADIANS / w_max (Tischler & Remple 2012, ch. 8).
MIN_WINDOW_RADIANS = 20.0
_DEG = 180.0 / math.pi


# --- the result ------------------------------------------------------------------------------
@dataclass
class FrequencyResponse:
    """Estimated frequency responses of ``output_names`` to ``input_names``.

    ``H`` is complex (n_out, n_in, n_f) at ``omega`` [rad/s]; ``coherence`` the ordinary (one
    input) or partial (several inputs) coherence function g^2 of each pair, or the equivalent
    coherence of an instrumental estimate (the composite's are the windows' weighted means, so
    the multiple coherence bounds the partial ones only about); ``multiple_coherence`` (n_out, n_f) that of each
    output on all the inputs (or instruments); ``random_error`` the normalized random error of
    abs(H) (the phase's standard deviation in radians is the same number). ``method`` is "H1",
    "MISO" or "instrumental"; ``windows`` the window lengths [s] of the composite; ``zoh`` the
    hold interval [s] the estimate was corrected for (None: not corrected)."""

    omega: np.ndarray
    H: np.ndarray
    coherence: np.ndarray
    random_error: np.ndarray
    input_names: Tuple[str, ...]
    output_names: Tuple[str, ...]
    multiple_coherence: Optional[np.ndarray] = None
    method: str = "H1"
    windows: Tuple[float, ...] = ()
    zoh: Optional[float] = None
    #: Frequencies [Hz] left out because no window had a usable input spectral matrix there
    #: (the inputs, or the instruments, without independent content, e.g. at a sweep's edge).
    excluded_hz: Tuple[float, ...] = ()
    instrument_names: Tuple[str, ...] = ()
    n_averages: Optional[np.ndarray] = field(default=None, repr=False)   # effective n_d per window

    @property
    def f_hz(self) -> np.ndarray:
        return self.omega / (2 * np.pi)

    @property
    def magnitude_db(self) -> np.ndarray:
        return 20 * np.log10(np.abs(self.H))

    @property
    def phase_deg(self) -> np.ndarray:
        """The phase [deg], unwrapped along frequency."""
        return np.degrees(np.unwrap(np.angle(self.H), axis=-1))

    @property
    def phase_error_deg(self) -> np.ndarray:
        """The standard deviation of the phase [deg] (the normalized random error in radians)."""
        return np.degrees(self.random_error)

    def _index(self, name, names, what) -> int:
        if isinstance(name, (int, np.integer)) and not isinstance(name, bool):
            if not 0 <= int(name) < len(names):
                raise IndexError(f"{what} index {name} out of range for {len(names)} {what}s")
            return int(name)
        try:
            return list(names).index(name)
        except ValueError:
            raise KeyError(f"no {what} named {name!r}; the {what}s are {list(names)}") from None

    def __getitem__(self, key) -> "FrequencyResponse":
        """``fr[output, input]``: the single-input single-output response (by name or index)."""
        if not isinstance(key, tuple) or len(key) != 2:
            raise KeyError("index a FrequencyResponse with (output, input)")
        k = self._index(key[0], self.output_names, "output")
        i = self._index(key[1], self.input_names, "input")
        mc = None if self.multiple_coherence is None else self.multiple_coherence[k:k + 1]
        return FrequencyResponse(self.omega, self.H[k:k + 1, i:i + 1], self.coherence[k:k + 1, i:i + 1],
                                 self.random_error[k:k + 1, i:i + 1], (self.input_names[i],),
                                 (self.output_names[k],), mc, self.method, self.windows, self.zoh,
                                 self.excluded_hz, self.instrument_names, self.n_averages)

    def to_control(self):
        """A ``control.FrequencyResponseData`` with the input and output names."""
        import control

        return control.FrequencyResponseData(self.H, self.omega, inputs=list(self.input_names),
                                             outputs=list(self.output_names))

    def plot(self, model=None, ax=None, output=None, input=None, min_coherence: float = MIN_COHERENCE):
        """Bode plot of one pair (``output``, ``input``; by default the first) with its coherence
        below: magnitude [dB], phase [deg], coherence against frequency [rad/s]. Points below
        ``min_coherence`` are drawn faint. ``model``: a ``simmodheli.linear.LinearModel`` or
        ``control.StateSpace`` whose analytic response is overlaid, or a dict of them by label
        (``{"initial": lin0, "fitted": lin1}``). ``ax``: three matplotlib
        axes to draw in (else a new figure). Returns the figure."""
        if ax is None:
            import matplotlib.pyplot as plt
            fig, ax = plt.subplots(3, 1, sharex=True, figsize=(7, 7),
                                   gridspec_kw={"height_ratios": [3, 3, 1.5]})
        else:
            ax = list(ax)
            if len(ax) != 3:
                raise ValueError(f"ax: expected 3 axes (magnitude, phase, coherence), got {len(ax)}")
            fig = ax[0].figure
        k = 0 if output is None else self._index(output, self.output_names, "output")
        i = 0 if input is None else self._index(input, self.input_names, "input")
        w = self.omega
        mag, ph, coh = self.magnitude_db[k, i], self.phase_deg[k, i], self.coherence[k, i]
        good = coh >= min_coherence
        label = f"{self.output_names[k]}/{self.input_names[i]} ({self.method})"
        for a, v in ((ax[0], mag), (ax[1], ph)):
            a.semilogx(w, np.where(good, v, np.nan), "C0-", label=label)
            a.semilogx(w, v, "C0-", alpha=0.25)
        ax[2].semilogx(w, coh, "C0-")
        ax[2].axhline(min_coherence, color="0.6", ls=":")
        models = {} if model is None else dict(model) if isinstance(model, dict) else {"model": model}
        _check_same_quantity(models, self.input_names[i])
        for n, (name, m) in enumerate(models.items()):
            Hm = model_response(m, w, [self.output_names[k]], [self.input_names[i]])[0, 0]
            style = f"C{3 + n}--"
            ax[0].semilogx(w, 20 * np.log10(np.abs(Hm)), style, label=str(name))
            pm = np.degrees(np.unwrap(np.angle(Hm)))
            # the model's unwrapped phase moved by whole turns onto the estimate's branch
            pm += 360.0 * np.round(np.nanmedian((ph - pm)[good] if good.any() else ph - pm) / 360.0)
            ax[1].semilogx(w, pm, style)
        ax[0].set_ylabel("magnitude [dB]")
        ax[1].set_ylabel("phase [deg]")
        ax[2].set_ylabel("coherence")
        ax[2].set_ylim(0, 1.05)
        ax[2].set_xlabel("frequency [rad/s]")
        ax[0].legend(loc="best", fontsize="small")
        for a in ax:
            a.grid(True, which="both", alpha=0.3)
        return fig

    def __repr__(self) -> str:
        return (f"FrequencyResponse({self.method}: {list(self.output_names)} / {list(self.input_names)}, "
                f"{self.omega.size} frequencies {self.omega[0]:.4g}-{self.omega[-1]:.4g} rad/s, "
                f"{len(self.windows)} windows, zoh={'off' if self.zoh is None else f'{self.zoh:g} s'}"
                + (f", {len(self.excluded_hz)} frequencies without independent excitation left out"
                   if self.excluded_hz else "") + ")")


# --- the analytic response of a linear model --------------------------------------------------
def _check_same_quantity(models: dict, input_name: str) -> None:
    """Models overlaid on one response must take one quantity at that input: a with-bar and a
    flybarless model both call their cyclic input theta1c, the swashplate's command and the
    blade's pitch (ValueError naming them, and the remedy)."""
    seen = {}
    for name, m in models.items():
        q = getattr(m, "input_quantities", None)
        names = list(getattr(m, "input_names", None) or getattr(m, "input_labels", []))
        if q is not None and input_name in names:
            seen[name] = q[names.index(input_name)]
    if len(set(seen.values())) > 1:
        shown = ", ".join(f"{n!r}: {q}" for n, q in seen.items())
        raise ValueError(f"the models' {input_name} are different quantities ({shown}): compare them at one, "
                         "e.g. a flybarless model through the mixer, LinearModel.as_swashplate_inputs()")


def model_response(linear_model, omega, outputs: Sequence[str], inputs: Sequence[str],
                   hold: Optional[float] = None) -> np.ndarray:
    """C (j w I - A)^-1 B + D at ``omega`` [rad/s]: complex (n_out, n_in, n_f).

    ``linear_model`` is a ``simmodheli.linear.LinearModel`` (the outputs are state names: C
    selects them, D = 0) or a ``control.StateSpace`` (outputs and inputs by its signal names).
    One batched linear solve over the frequencies.

    ``hold`` [s]: instead, what an estimate corrected for a zero-order hold of that interval
    (``FrequencyResponse.zoh``) measures on this model when its inputs are staircases held
    over each sample and its outputs are sampled at the same interval: the exact sampled-data
    response C (e^(j w h) I - Phi)^-1 Gamma + D (Phi = e^(A h), Gamma = int_0^h e^(A s) ds B:
    the zero-order-hold discretization) divided by the hold's (1 - e^(-j w h)) / (j w h). It
    differs from the continuous response by the aliasing of the staircase's images (at
    2 pi / h - w and beyond), which a fit against the continuous response would read as a
    parameter error."""
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    if omega.ndim != 1 or not np.all(np.isfinite(omega)):
        raise ValueError("omega must be a 1-D array of finite frequencies [rad/s]")
    outputs, inputs = list(outputs), list(inputs)
    if hasattr(linear_model, "state_names") and hasattr(linear_model, "A"):
        A = np.asarray(linear_model.A, dtype=float)
        B = np.asarray(linear_model.B, dtype=float)
        out_names, in_names = list(linear_model.state_names), list(linear_model.input_names)
        C = np.eye(A.shape[0])
        D = np.zeros((A.shape[0], B.shape[1]))
        kind = "state"
    elif hasattr(linear_model, "output_labels") and hasattr(linear_model, "A"):
        A, B = np.asarray(linear_model.A, float), np.asarray(linear_model.B, float)
        C, D = np.asarray(linear_model.C, float), np.asarray(linear_model.D, float)
        out_names, in_names = list(linear_model.output_labels), list(linear_model.input_labels)
        kind = "output"
    else:
        raise ValueError(f"model_response: {type(linear_model).__name__} is neither a LinearModel "
                         "nor a control.StateSpace")
    missing = [o for o in outputs if o not in out_names]
    if missing:
        raise ValueError(f"model_response: no {kind} named {', '.join(map(repr, missing))}; "
                         f"the model's {kind}s are {out_names}")
    missing = [i for i in inputs if i not in in_names]
    if missing:
        raise ValueError(f"model_response: no input named {', '.join(map(repr, missing))}; "
                         f"the model's inputs are {in_names}")
    if not outputs or not inputs:
        raise ValueError("model_response: give at least one output and one input")
    ko = [out_names.index(o) for o in outputs]
    ki = [in_names.index(i) for i in inputs]
    n = A.shape[0]
    if hold is None:
        M = 1j * omega[:, None, None] * np.eye(n) - A               # (n_f, n, n)
        X = np.linalg.solve(M, np.broadcast_to(B[:, ki].astype(complex), (omega.size, n, len(ki))))
        return np.einsum("on,fni->oif", C[ko], X) + D[np.ix_(ko, ki)][:, :, None]
    h = float(hold)
    if not (math.isfinite(h) and h > 0):
        raise ValueError(f"model_response: hold = {hold} must be a positive interval [s]")
    m = len(ki)
    aug = np.zeros((n + m, n + m))
    aug[:n, :n], aug[:n, n:] = A * h, B[:, ki] * h
    E = scipy.linalg.expm(aug)
    Phi, Gam = E[:n, :n], E[:n, n:]
    z = np.exp(1j * omega * h)
    X = np.linalg.solve(z[:, None, None] * np.eye(n) - Phi, np.broadcast_to(Gam.astype(complex), (omega.size, n, m)))
    wh = omega * h
    zoh = (1 - np.exp(-1j * wh)) / (1j * wh)
    return (np.einsum("on,fni->oif", C[ko], X) + D[np.ix_(ko, ki)][:, :, None]) / zoh


# --- spectra -------------------------------------------------------------------------------------
def averages(T_win: float, dt: float, n_samples: Sequence[int], overlap: float = OVERLAP) -> float:
    """The effective number of averages of windows of ``T_win`` seconds over records of
    ``n_samples`` samples each (Welch's, summed over the records that hold a window)."""
    L = int(round(T_win / dt))
    step = max(1, int(round(L * (1 - overlap))))
    win = np.hanning(L + 2)[1:-1]
    return sum(_effective_averages(1 + (n - L) // step, L, step, win) for n in n_samples if n >= L)


def default_windows(dt: float, n_samples: Sequence[int], f_max_hz: float, n: int = N_WINDOWS,
                    overlap: float = OVERLAP, min_averages: float = MIN_AVERAGES) -> np.ndarray:
    """CIFER-like window lengths [s], longest first: ``n`` log-spaced from half the shortest
    record (shortened until the windows give ``min_averages`` effective averages over the
    records) down to 20 / w_max (Tischler & Remple 2012, ch. 8)."""
    t_max = 0.5 * (min(n_samples) - 1) * dt
    for _ in range(100):     # bounded: 0.95^100 is 0.6 %
        if averages(_window_samples(t_max, dt, min(n_samples)) * dt, dt, n_samples, overlap) >= min_averages:
            break
        t_max *= 0.95
    t_min = MIN_WINDOW_RADIANS / (2 * np.pi * f_max_hz)
    if t_min >= t_max:
        return np.array([t_max])
    return np.geomspace(t_max, t_min, n)


def _effective_averages(K: int, L: int, step: int, win: np.ndarray) -> float:
    """Welch's (1967) effective number of independent averages of K segments of L samples
    ``step`` apart: 1 / ((1/K) [1 + 2 sum_j (1 - j/K) rho_j^2])."""
    s2 = float(np.sum(win ** 2))
    var = 1.0
    for j in range(1, K):
        lag = j * step
        if lag >= L:
            break
        rho = float(np.dot(win[:L - lag], win[lag:])) / s2
        var += 2 * (1 - j / K) * rho ** 2
    return K / var


def _window_samples(T_win: float, dt: float, n_max: Optional[int] = None) -> int:
    """A window's length in samples: T_win / dt rounded up to a fast FFT length (a few
    percent at most) where that still fits in ``n_max`` samples."""
    L = int(round(T_win / dt))
    fast = int(scipy.fft.next_fast_len(L, real=True))
    return fast if n_max is None or fast <= n_max else L


def _window_spectra(data: Sequence[np.ndarray], dt: float, T_win: float, f: np.ndarray, overlap: float):
    """The averaged one-sided spectral matrix (n_f, c, c) of the channels in ``data`` (one
    (c, n) array per record) for windows of ``T_win`` seconds, interpolated onto ``f``; and the
    effective number of averages. None if no record is as long as the window."""
    L = int(round(T_win / dt))          # already a fast length (frequency_response rounds it)
    step = max(1, int(round(L * (1 - overlap))))
    win = np.hanning(L + 2)[1:-1]          # Hann without its zero end points
    scale = 2.0 * dt / float(np.sum(win ** 2))
    bins = f * L * dt                     # fractional FFT bin of each frequency
    i0 = np.clip(np.floor(bins).astype(int), 0, L // 2 - 1)
    frac = (bins - i0)[:, None, None]
    used, where = np.unique(np.concatenate([i0, i0 + 1]), return_inverse=True)
    win_spectrum = scipy.fft.rfft(win)
    S, K_total, n_d = None, 0, 0.0
    for x in data:
        if x.shape[1] < L:
            continue
        seg = np.lib.stride_tricks.sliding_window_view(x, L, axis=1)[:, ::step]   # (c, K, L)
        K = seg.shape[1]
        # the segment means removed after the transform: rfft(seg w) - mean(seg) rfft(w)
        X = scipy.fft.rfft(seg * win, axis=-1)[:, :, used]                         # (c, K, bins used)
        X -= seg.mean(axis=-1)[:, :, None] * win_spectrum[used]
        Xs = np.ascontiguousarray(X.transpose(2, 0, 1))                            # (bins used, c, K)
        Sr = np.matmul(Xs.conj(), np.ascontiguousarray(Xs.transpose(0, 2, 1)))
        S = Sr if S is None else S + Sr
        K_total += K
        n_d += _effective_averages(K, L, step, win)
    if S is None:
        return None, 0.0
    S *= scale / K_total
    m = f.size
    G = (1 - frac) * S[where[:m]] + frac * S[where[m:]]
    return G, n_d


# --- estimates -----------------------------------------------------------------------------------
def _normalized(G: np.ndarray, rows: Sequence[int], cols: Sequence[int]) -> np.ndarray:
    """The block G[rows, cols] of (n_f, c, c) spectral matrices scaled by the square roots of
    the rows' and columns' auto-spectra (a coherency matrix: unit diagonal where rows = cols)."""
    d = np.sqrt(np.abs(np.einsum("fii->fi", G)))
    with np.errstate(divide="ignore", invalid="ignore"):
        N = G[:, rows][:, :, cols] / (d[:, rows][:, :, None] * d[:, cols][:, None, :])
    return np.nan_to_num(N, nan=0.0, posinf=0.0, neginf=0.0)


def _normalized_condition(G: np.ndarray, rows: Sequence[int], cols: Sequence[int]) -> np.ndarray:
    """Condition number of the normalized block (inf where singular)."""
    s = np.linalg.svd(_normalized(G, rows, cols), compute_uv=False)
    with np.errstate(divide="ignore"):
        return np.where(s[:, -1] > 0, s[:, 0] / s[:, -1], np.inf)


def _error(G, H, A, ref, q, n_out, n_d):
    """The normalized random error of each abs(H_ki) from the estimate's covariance
    Cov(h_k) = A G_rr A^H G_vv,k / n_d (A = G_xx^-1 and r = x for the conditioned estimate,
    A = G_rx^-1 for the instrumental one; G_vv,k the residual spectrum of output k):
    eps = sqrt(G_vv [A G_rr A^H]_ii / (2 (n_d - q + 1))) / abs(H_ki). With one input this is
    Bendat & Piersol's sqrt(1 - g^2) / (abs(g) sqrt(2 n_d))."""
    Grr = G[:, ref][:, :, ref]
    M = np.einsum("fij,fjk,flk->fil", A, Grr, A.conj())
    Mii = np.einsum("fii->fi", M).real                             # (n_f, q)
    Gxx = G[:, :q, :q]
    dof = n_d - q + 1
    eps = np.empty(H.shape)
    for k in range(n_out):
        h = H[k].T                                                  # (n_f, q)
        gyy = G[:, q + k, q + k].real
        gxy = G[:, :q, q + k]                                       # E[conj(x_i) y]
        gvv = gyy - 2 * np.real(np.sum(h.conj() * gxy, axis=1)) + np.real(
            np.einsum("fi,fij,fj->f", h.conj(), Gxx, h))
        with np.errstate(divide="ignore", invalid="ignore"):
            eps[k] = (np.sqrt(np.clip(gvv, 0, None)[:, None] * Mii / (2 * max(dof, 1e-300))) / np.abs(h)).T
    if dof <= 0:
        eps[:] = np.inf
    return np.where(np.isfinite(eps), eps, np.inf)


def _direct(G, q, n_out, n_d):
    """Conditioned estimate, partial and multiple coherences from the spectral matrix of
    [inputs (q), outputs]."""
    Gxx, Gxy = G[:, :q, :q], G[:, :q, q:q + n_out]
    Ht = np.linalg.solve(Gxx, Gxy)                                  # (n_f, q, n_out)
    H = np.transpose(Ht, (2, 1, 0))                                 # (n_out, q, n_f)
    coh = np.empty((n_out, q, G.shape[0]))
    mult = np.empty((n_out, G.shape[0]))
    for k in range(n_out):
        idx = list(range(q)) + [q + k]
        P = np.linalg.inv(G[:, idx][:, :, idx])                    # precision of [x, y_k]
        Pyy = P[:, q, q].real
        gyy = G[:, q + k, q + k].real
        with np.errstate(divide="ignore", invalid="ignore"):
            mult[k] = np.clip(1 - 1 / (gyy * Pyy), 0, 1)
            if q == 1:
                coh[k, 0] = mult[k]
            else:
                coh[k] = np.clip(np.abs(P[:, :q, q]) ** 2 / (np.einsum("fii->fi", P)[:, :q].real * Pyy[:, None]),
                                 0, 1).T
    eps = _error(G, H, np.linalg.inv(Gxx), list(range(q)), q, n_out, n_d)
    return H, coh, mult, eps


def _multiple_coherence_on(G, ref: Sequence[int], target: int) -> np.ndarray:
    idx = list(ref) + [target]
    P = np.linalg.inv(G[:, idx][:, :, idx])
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.clip(1 - 1 / (G[:, target, target].real * P[:, -1, -1].real), 0, 1)


def _instrumental(G, q, n_out, n_r, n_d):
    """H^T = G_rx^-1 G_ry from the spectral matrix of [inputs (q), outputs, instruments], with
    the instrumental-variable estimate's own error (:func:`_error` with A = G_rx^-1: the
    instruments are uncorrelated with the residual, so the error is that of G_rx^-1 G_rv;
    Soderstrom & Stoica 1989, ch. 8, in the frequency domain), not the root sum of the two
    closed-loop responses' errors, which counts the same noise twice; the coherence reported
    is the one that gives this error in the single-input formula, and the multiple coherence
    that of each output on the instruments."""
    r = list(range(q + n_out, q + n_out + n_r))
    Grx = G[:, r, :q]
    Gry = G[:, r, q:q + n_out]
    H = np.transpose(np.linalg.solve(Grx, Gry), (2, 1, 0))
    cy = np.array([_multiple_coherence_on(G, r, q + k) for k in range(n_out)])      # (n_out, n_f)
    eps = _error(G, H, np.linalg.inv(Grx), r, q, n_out, n_d)
    # the coherence that gives this error in the single-input formula
    with np.errstate(over="ignore", invalid="ignore"):
        coh = np.where(np.isfinite(eps), 1 / (1 + 2 * (n_d - q + 1) * eps ** 2), 0.0)
    # That error is first order in the error of G_rx: it holds where the instruments determine
    # the inputs' cross-spectra well, not for a weak instrument (an input moved by the noise
    # through the feedback far more than by the injection), where the ratio G_ry / G_rx of two
    # noisy small numbers can look precise. There (G_rx's own normalized random error,
    # sqrt((1 - g^2_x:r) / (2 n_d g^2_x:r)), above WEAK_INSTRUMENT) the point is not trusted.
    cx = np.array([_multiple_coherence_on(G, r, i) for i in range(q)])              # (q, n_f)
    with np.errstate(divide="ignore", invalid="ignore"):
        e_rx = np.sqrt(np.clip(1 - cx, 0, None) / (2 * max(n_d - q + 1, 1e-300) * cx))
    weak = ~(e_rx <= WEAK_INSTRUMENT)
    coh = np.where(weak[None, :, :], 0.0, coh)
    eps = np.where(weak[None, :, :], np.inf, eps)
    return H, coh, cy, eps


def _resolution_bias2(H, eps, valid):
    """The squared bias of each window's estimate (windows longest first on the last axis)
    that its difference from the next longer window shows beyond both random errors: the
    excess abs(ln(H_k / H_k-1))^2 - eps_k^2 - eps_k-1^2 where positive (Hann windows smear sharp
    features over about 2 / T_win Hz, so the shorter of two disagreeing windows is the biased
    one)."""
    b2 = np.zeros(H.shape)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        d2 = np.abs(np.log(H[..., 1:] / H[..., :-1])) ** 2 - eps[..., 1:] ** 2 - eps[..., :-1] ** 2
    both = valid[..., 1:] & valid[..., :-1] & np.isfinite(d2)
    b2[..., 1:] = np.where(both, np.maximum(d2, 0.0), 0.0)
    return b2


def _composite(H, coh, mult, eps, valid):
    """Weighted mean over the windows (last axis, longest first) in log-magnitude and phase,
    relative to each point's best window; the weights are the inverse mean-square errors
    1 / (eps^2 + b^2), b the resolution bias that the next longer window shows
    (:func:`_resolution_bias2`)."""
    mse = eps ** 2 + _resolution_bias2(H, eps, valid)
    w = np.where(valid & np.isfinite(eps), 1.0 / np.maximum(mse, 1e-24), 0.0)
    total = w.sum(axis=-1, keepdims=True)
    # points where every usable window has an infinite error: equal weights, infinite error
    fallback = (total == 0) & valid.any(axis=-1, keepdims=True)
    w = np.where(fallback, valid.astype(float), w)
    total = w.sum(axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        wn = w / total
    best = np.argmax(w, axis=-1)[..., None]
    ref = np.take_along_axis(H, best, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        logr = np.log(np.where(wn > 0, H / ref, 1.0))
    Hc = ref[..., 0] * np.exp(np.sum(wn * logr, axis=-1))
    cohc = np.sum(np.where(wn > 0, wn * coh, 0.0), axis=-1)
    epsc = np.sum(np.where(wn > 0, wn * np.where(np.isfinite(eps), eps, 0.0), 0.0), axis=-1)
    epsc = np.where(fallback[..., 0], np.inf, epsc)
    # each output's multiple coherence with the weights averaged over its inputs
    wo = np.where(wn > 0, wn, 0.0).mean(axis=1)                    # (n_out, n_f, n_win)
    with np.errstate(invalid="ignore", divide="ignore"):
        multc = np.sum(wo * mult, axis=-1) / np.sum(wo, axis=-1)
    return Hc, cohc, multc, epsc


def _zoh_interval(records, dt, zoh) -> Optional[float]:
    """The sample interval to correct for, or None (see the module docstring, item 5)."""
    if zoh is False:
        return None
    if zoh not in (None, True):
        raise ValueError(f"zoh = {zoh!r} must be None (from the records' metadata), True or False")
    holds = [r.metadata.get("input_hold_s") for r in records]
    if zoh is None and any(h is None for h in holds):
        if any(h is not None for h in holds):
            raise ValueError(f"zoh: some records have input_hold_s and others not ({holds}); "
                             "give zoh=True or zoh=False")
        return None
    if any(h is None for h in holds):
        raise ValueError(f"zoh=True but records {[i for i, h in enumerate(holds) if h is None]} have no "
                         "input_hold_s in their metadata")
    for i, h in enumerate(holds):
        try:
            h = float(h)
        except (TypeError, ValueError):
            raise ValueError(f"records[{i}].metadata['input_hold_s'] = {h!r} is not a number") from None
        ratio = h / dt
        if not (math.isfinite(h) and h > 0) or ratio < 1 - 1e-6 or abs(ratio - round(ratio)) > 1e-6 * ratio:
            raise ValueError(f"records[{i}]: input_hold_s = {h} s is not a whole number of sample intervals "
                             f"({dt:.6g} s): the samples do not resolve the staircase, so no hold correction "
                             "applies (give zoh=False to estimate from the samples as they are)")
    return dt


def _check_channels(records, names):
    for i, r in enumerate(records):
        missing = [n for n in names if n not in r]
        if missing:
            raise ValueError(f"records[{i}] has no channel {', '.join(map(repr, missing))}; its channels are "
                             f"{list(r.names)}")
        for n in names:
            bad = np.flatnonzero(~np.isfinite(r[n]))
            if bad.size:
                raise ValueError(f"records[{i}], channel {n!r}: sample {bad[0]} (t = {r.t[bad[0]]:.6g} s) is "
                                 f"{r[n][bad[0]]}, and {bad.size} samples in all are not finite")


def _names(arg, what) -> list:
    if isinstance(arg, str):
        arg = [arg]
    names = list(arg)
    if not names or not all(isinstance(n, str) for n in names):
        raise ValueError(f"{what}: give one or more channel names, got {arg!r}")
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ValueError(f"{what}: {dup} given twice")
    return names


def frequency_response(records, inputs, outputs, *, f_min_hz: Optional[float] = None,
                       f_max_hz: Optional[float] = None, windows: Optional[Sequence[float]] = None,
                       n_frequencies: Optional[int] = None, instruments: Optional[Sequence[str]] = None,
                       zoh: Optional[bool] = None, min_coherence: float = MIN_COHERENCE,
                       max_condition: float = MAX_CONDITION, overlap: float = OVERLAP) -> FrequencyResponse:
    """The composite frequency responses of ``outputs`` to ``inputs`` from one or several
    flight records (the module docstring gives the method and its sources).

    ``records``: a FlightRecord or a list of them with the same sample time; their spectral
    matrices are summed. ``f_min_hz``, ``f_max_hz``: the band (by default from what the
    longest window resolves, w = 20 / T_win, to a tenth of the sample rate, and below
    0.4 / input_hold_s where the inputs are held). ``windows``: the window lengths [s]
    (default :func:`default_windows`: five from half the shortest record, shortened until it
    has enough averages, to 20 / w_max). Each window must give at least MIN_AVERAGES (5)
    effective averages, one more per further input. ``n_frequencies``: log-spaced points of
    the result (100). ``instruments``: channels (as
    many as the inputs, e.g. the injected excitations) for the instrumental-variable estimate,
    unbiased in closed loop. ``zoh``: the zero-order-hold correction (None: when the metadata
    has ``input_hold_s``). ``min_coherence``: a ValueError where no frequency of an output
    reaches it (the multiple coherence with several inputs), or where an input reaches it with
    no output. ``max_condition``: the largest coherence-normalized condition number of an input
    spectral matrix used.

    ValueError for missing channels (listing the record's), an input without excitation in the
    band, non-uniform sampling (FlightRecord.check_uniform's), different sample times, and the
    cases above."""
    records = stack(records)
    inputs, outputs = _names(inputs, "inputs"), _names(outputs, "outputs")
    instr = [] if instruments is None else _names(instruments, "instruments")
    both = sorted(set(inputs) & set(outputs))
    if both:
        raise ValueError(f"{both} given as both inputs and outputs")
    if instr and len(instr) != len(inputs):
        raise ValueError(f"instruments: {len(instr)} given for {len(inputs)} inputs; the instrumental estimate "
                         "needs one instrument per input")
    overlap = _number("overlap", overlap)
    if not 0 <= overlap < 1:
        raise ValueError(f"overlap = {overlap} must be in [0, 1)")
    min_coherence = _number("min_coherence", min_coherence)
    if not 0 <= min_coherence <= 1:
        raise ValueError(f"min_coherence = {min_coherence} must be in [0, 1]")
    max_condition = _number("max_condition", max_condition)
    if not max_condition >= 1:
        raise ValueError(f"max_condition = {max_condition} must be >= 1")
    if f_min_hz is not None:
        f_min_hz = _number("f_min_hz", f_min_hz)
    if f_max_hz is not None:
        f_max_hz = _number("f_max_hz", f_max_hz)
    _check_channels(records, inputs + outputs + instr)
    dts = [r.check_uniform() for r in records]
    dt = dts[0]
    for i, h in enumerate(dts[1:], start=1):
        if abs(h - dt) > 1e-6 * dt:
            raise ValueError(f"records[{i}] is sampled every {h:.6g} s, records[0] every {dt:.6g} s: resample to one rate")
    fs = 1.0 / dt
    hold = _zoh_interval(records, dt, zoh)
    duration = min(r.duration for r in records)
    if f_max_hz is None:
        f_max_hz = fs / 10
        hs = [r.metadata.get("input_hold_s") for r in records]
        if all(isinstance(h, (int, float)) and h > 0 for h in hs):
            f_max_hz = min(f_max_hz, 0.4 / max(hs))
    f_max_hz = float(f_max_hz)
    if not (math.isfinite(f_max_hz) and 0 < f_max_hz < fs / 2):
        raise ValueError(f"f_max_hz = {f_max_hz} must be in (0, {fs / 2:g}) Hz, below the Nyquist frequency")
    if windows is None:
        windows = default_windows(dt, [r.t.size for r in records], f_max_hz, overlap=overlap,
                                  min_averages=MIN_AVERAGES + len(inputs) - 1)
    windows = np.atleast_1d(np.asarray(windows, dtype=float))
    if windows.ndim == 1 and windows.size and np.all(np.isfinite(windows)) and np.all(windows > 0):
        n_max = min(r.t.size for r in records)
        windows = np.array(sorted({_window_samples(T, dt, n_max) * dt for T in windows}, reverse=True))
    if windows.ndim != 1 or windows.size == 0 or not np.all(np.isfinite(windows)):
        raise ValueError(f"windows = {windows.tolist()} must be one or more window lengths [s]")
    too_short = windows[windows < 8 * dt]
    if too_short.size:
        raise ValueError(f"windows {too_short.tolist()} s are shorter than 8 samples ({8 * dt:.6g} s)")
    too_long = windows[windows > duration + 1.5 * dt]
    if too_long.size:
        raise ValueError(f"windows {too_long.tolist()} s are longer than the shortest record ({duration:.6g} s)")
    need = MIN_AVERAGES + len(inputs) - 1
    few = [(float(T), averages(T, dt, [r.t.size for r in records], overlap)) for T in windows]
    few = [(T, a) for T, a in few if a < need]
    if few:
        raise ValueError(f"windows {[round(T, 4) for T, _ in few]} s give only {[round(a, 2) for _, a in few]} "
                         f"effective averages over the records, fewer than the {need:g} an estimate with "
                         f"{len(inputs)} input(s) needs (coherence is biased towards 1 with few averages): "
                         "shorten them, or add records")
    f_lowest = MIN_WINDOW_RADIANS / (2 * np.pi * float(windows.max()))
    if f_min_hz is None:
        f_min_hz = f_lowest
    f_min_hz = float(f_min_hz)
    if not (math.isfinite(f_min_hz) and 0 < f_min_hz < f_max_hz):
        raise ValueError(f"f_min_hz = {f_min_hz} must be in (0, f_max_hz = {f_max_hz:g}) Hz")
    if f_min_hz < f_lowest * (1 - 1e-9):
        raise ValueError(f"f_min_hz = {f_min_hz:g} Hz is below what the longest window of {windows.max():g} s "
                         f"resolves ({f_lowest:.4g} Hz, w = {MIN_WINDOW_RADIANS:g} / T_win): lengthen the "
                         "windows (up to half the record) or raise f_min_hz")
    n_f = N_FREQUENCIES if n_frequencies is None else n_frequencies
    if isinstance(n_f, bool) or not isinstance(n_f, (int, np.integer)) or n_f < 2:
        raise ValueError(f"n_frequencies = {n_frequencies!r} must be an integer >= 2")
    f = np.geomspace(f_min_hz, f_max_hz, int(n_f))
    names = inputs + outputs + instr
    data = [np.vstack([r[n] for n in names]) for r in records]
    _check_excitation(data, names, inputs + instr, dt, f_min_hz, f_max_hz)

    q, n_out = len(inputs), len(outputs)
    per = []
    for T in windows:
        G, n_d = _window_spectra(data, dt, float(T), f, overlap)
        if G is None:
            continue
        resolved = 2 * np.pi * f >= MIN_WINDOW_RADIANS / T * (1 - 1e-9)
        if instr:
            r = list(range(q + n_out, q + n_out + len(instr)))
            cond = _normalized_condition(G, r, list(range(q)))
            ok = resolved & (cond <= max_condition)
            Gs = np.where(ok[:, None, None], G, _placeholder(G.shape[1], q, n_out, len(instr)))
            H, coh, mult, eps = _instrumental(Gs, q, n_out, len(instr), n_d)
        else:
            if q > 1:
                cond = _normalized_condition(G, list(range(q)), list(range(q)))
            else:   # a single input: usable wherever it has power
                gxx = G[:, 0, 0].real
                cond = np.where(gxx > 1e-14 * gxx.max(), 1.0, np.inf)
            ok = resolved & (cond <= max_condition)
            Gs = np.where(ok[:, None, None], G, _placeholder(G.shape[1], q, n_out, 0))
            H, coh, mult, eps = _direct(Gs, q, n_out, n_d)
        per.append((T, n_d, H, coh, mult, eps, ok, resolved, cond, G))
    if not per:
        raise ValueError("no window fits in any record")
    ok_any = np.any([p[6] for p in per], axis=0)
    if not np.any(ok_any):
        _raise_ill_conditioned(f, ok_any, per, inputs, instr, q, n_out, max_condition)
    # Frequencies where no window has a usable input matrix (a sweep's edges, a gap between
    # multisine harmonics) are left out and listed, not estimated from a singular matrix.
    excluded = tuple(float(v) for v in f[~ok_any])
    if excluded:
        per = [(T, n_d, H[..., ok_any], coh[..., ok_any], mult[..., ok_any], eps[..., ok_any], ok[ok_any],
                res[ok_any], cond[ok_any], G[ok_any]) for (T, n_d, H, coh, mult, eps, ok, res, cond, G) in per]
        f = f[ok_any]
    stackw = lambda j: np.stack([p[j] for p in per], axis=-1)
    valid = np.broadcast_to(stackw(6)[None, None], (n_out, q, f.size, len(per)))
    Hc, cohc, multc, epsc = _composite(stackw(2), stackw(3), stackw(4), stackw(5), valid)
    if hold is not None:
        wh = 2 * np.pi * f * hold
        Hc = Hc / ((1 - np.exp(-1j * wh)) / (1j * wh))
    _check_coherence(cohc, multc, inputs, outputs, min_coherence, q)
    method = "instrumental" if instr else ("H1" if q == 1 else "MISO")
    return FrequencyResponse(2 * np.pi * f, Hc, cohc, epsc, tuple(inputs), tuple(outputs), multc, method,
                             tuple(float(p[0]) for p in per), hold, excluded, tuple(instr),
                             np.array([p[1] for p in per]))


def _number(name: str, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r} is not a number") from None
    if math.isnan(v):
        raise ValueError(f"{name} is nan")
    return v


def _placeholder(c: int, q: int, n_out: int, n_r: int) -> np.ndarray:
    """A well-conditioned spectral matrix put in at frequencies where a window is not used
    (their results are discarded), so that the batched solves stay regular: the identity, with
    0.5 coupling each instrument to its input (positive definite, G_rx invertible)."""
    S = np.eye(c, dtype=complex)
    for i in range(n_r):
        S[q + n_out + i, i] = S[i, q + n_out + i] = 0.5
    return S


def _check_excitation(data, names, excited, dt, f_min_hz, f_max_hz):
    """An input (or instrument) with no variance in the band in any record: ValueError."""
    for name in excited:
        j = names.index(name)
        power, total = 0.0, 0.0
        for x in data:
            v = x[j] - x[j].mean()
            spec = np.abs(np.fft.rfft(v)) ** 2
            fr = np.fft.rfftfreq(v.size, dt)
            power += float(spec[(fr >= f_min_hz) & (fr <= f_max_hz)].sum())
            total += float(spec.sum())
        scale = max(float(np.max(np.abs(x[j]))) for x in data)
        if total <= (1e-12 * max(scale, 1e-300)) ** 2 * sum(x.shape[1] for x in data) or power <= 1e-10 * total:
            raise ValueError(f"input {name!r} has no excitation in {f_min_hz:.4g}-{f_max_hz:.4g} Hz in any record "
                             f"(in-band power {power:.3g} of a total {total:.3g})")


def _check_coherence(coh, mult, inputs, outputs, min_coherence, q):
    for k, out in enumerate(outputs):
        series = coh[k, 0] if q == 1 else mult[k]
        if not np.any(series >= min_coherence):
            what = f"between {inputs[0]!r} and {out!r}" if q == 1 else \
                f"(multiple coherence) between the inputs {inputs} and {out!r}"
            raise ValueError(f"no frequency with coherence >= {min_coherence:g} {what}: the record does not "
                             f"determine this response (highest {np.nanmax(series):.3g})")
    if q > 1:
        for i, name in enumerate(inputs):
            if not np.any(coh[:, i] >= min_coherence):
                raise ValueError(f"no frequency with coherence >= {min_coherence:g} between {name!r} and any of the "
                                 f"outputs {outputs} (highest partial coherence {np.nanmax(coh[:, i]):.3g})")


def _raise_ill_conditioned(f, ok_any, per, inputs, instr, q, n_out, max_condition):
    bad = np.flatnonzero(~ok_any)
    resolved_any = np.any([p[7] for p in per], axis=0)
    if not np.all(resolved_any[bad]):
        lo = f[bad][~resolved_any[bad]]
        raise ValueError(f"no window resolves {lo.min():.4g}-{lo.max():.4g} Hz (w >= {MIN_WINDOW_RADIANS:g} / T_win): "
                         "lengthen the windows")
    j = int(bad[0])
    p = min((p for p in per if p[7][j]), key=lambda p: p[8][j])
    rows = list(range(q + n_out, q + n_out + len(instr))) if instr else list(range(q))
    what = f"the instruments {instr} and inputs" if instr else "inputs"
    _, _, vh = np.linalg.svd(_normalized(p[9][j:j + 1], rows, list(range(q)))[0])
    v = np.abs(vh[-1])
    involved = [inputs[i] for i in np.argsort(-v) if v[i] > 0.3]
    raise ValueError(f"the input spectral matrix is singular or ill-conditioned (condition number "
                     f"{p[8][j]:.3g} > {max_condition:g} in the best window there, {p[0]:.4g} s with "
                     f"{p[1]:.3g} effective averages) at {bad.size} of {f.size} frequencies, "
                     f"{f[bad].min():.4g}-{f[bad].max():.4g} Hz: {what} {involved} move together there, without "
                     "independent excitation, or too few averages for the number of inputs (excite each axis: "
                     "sequential sweeps or orthogonal multisines, estimated from all the records together; "
                     "or raise f_min_hz)")
