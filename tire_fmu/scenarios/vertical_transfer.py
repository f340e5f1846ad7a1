"""Vertical transfer function F_z / z of the rolling tire (issue 12): axle-height excitation at 60 km/h.

The tire rolls on a flat road at the axle height that carries the load; the axle height is then excited
by a small signal u(t) (down positive: u is the extra compression of the tire) and the vertical force on
the axle is recorded.  The transfer function is the tire's dynamic vertical stiffness seen from a
prescribed axle,

    H(f) = dF_z / u   [N/mm],    u = -(axle_z - axle_z0),

so that H(0) is the static tangent stiffness (:func:`.rig.tangent_stiffness`, reported beside it) and
|H| peaks at the belt's vertical mode with the rim held (the belt mass m_b on the sidewall k_bz and the
contact stiffness in parallel, ~75 Hz for the thesis's tire).  Excitations:

- ``impulse`` (default): a raised-cosine bump of ``amplitude_mm`` and ``pulse_s`` width; H = FFT(dF_z) / FFT(u)
  of the whole record (``record_s``), zero-padded to a resolution ``df_Hz``.  The simulation is deterministic
  and the response decays within the record, so the ratio is the linear transfer function itself;
- ``chirp``: a linear swept sine from ``f_start_Hz`` to ``f_end_Hz`` over ``duration_s`` with
  ``amplitude_mm``, faded in and out over ``taper_s``; H by the H1 estimator P_uF / P_uu (Welch, Hann windows
  of 1 / ``df_Hz`` seconds, half overlap), with the coherence.  The sweep must be slow against the resonance
  (half-power band 70-79 Hz, damping ratio ~0.06): at 40 Hz/s the estimate is 1 % off near the peak
  (measured against the impulse), at 100 Hz/s 9 %.

Both give H on the grid ``f_min_Hz`` .. ``f_max_Hz`` by ``df_Hz``; they agree where the chirp has energy
(see the test).  The amplitude is small (0.2 mm against ~20 mm of static deflection) so that the response is
linear.

Time step.  The model sees the axle on the line through the last two input samples, and its sidewall
dampers see that line's slope, the backward difference of the samples, which lags the position by about one
step (models/coupled.py); :func:`sampling_factor` removes the known offset of the sampled pairs, not this
lag.  The phase error grows with f dt, so the scenario steps at 0.05 ms (the model's default is 0.5 ms).
Measured with the impulse at 4 kN, 60 km/h (identified set), steps of 0.5 / 0.25 / 0.1 / 0.05 ms: peak
73.59 / 73.86 / 73.93 / 73.93 Hz, zero 31.98 / 31.96 / 31.94 / 31.93 Hz, |H| at 150 Hz 1514 / 1578 / 1586 /
1582 N/mm, phase at 50 Hz 161.5 / 169.1 / 173.6 / 175.2 deg and at 150 Hz -4.2 / 9.5 / 18.3 / 21.2 deg.  The
phase is the least converged quantity: linear in the step at 59 deg/ms at 150 Hz, so about 3 deg short at
0.05 ms (1.5 deg at 50 Hz); frequencies and magnitudes are converged to 0.1 % and 0.3 %.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy import signal as sps

from ..simulation.backends import make_runner
from . import keys
from . import schema as sc
from .output import files_written, fmt, pyplot, save_png, table_lines, write_table
from .rig import free_rolling, tangent_stiffness
from .schema import ScenarioError
from .signals import refined_peak

SCHEMA = sc.scenario("vertical transfer function Fz / z of the rolling tire", {
    "parameter_set": keys.parameter_set(),
    "rig": sc.table("the rolling tire on a flat road", {
        "load_N": keys.load(4000.0),
        "speed_kmh": sc.number("rolling speed", "km/h", 60.0, ge=0.0, le=360.0),
    }),
    "excitation": sc.table("the axle-height excitation", {
        "type": sc.string("excitation signal", "impulse", choices=("impulse", "chirp")),
        "amplitude_mm": sc.number("amplitude of the extra compression", "mm", 0.2, gt=0.0, le=5.0),
        "f_start_Hz": sc.number("chirp start frequency", "Hz", 1.0, gt=0.0, le=1000.0),
        "f_end_Hz": sc.number("chirp end frequency", "Hz", 160.0, gt=0.0, le=1000.0),
        "duration_s": sc.number("chirp duration", "s", 10.0, gt=0.0, le=100.0),
        "taper_s": sc.number("fade-in and fade-out of the chirp", "s", 0.05, ge=0.0, le=10.0),
        "pulse_s": sc.number("width of the impulse (raised cosine)", "s", 0.002, gt=0.0, le=0.1),
        "settle_s": sc.number("free rolling before the excitation (and after the impulse)", "s", 0.05,
                              ge=0.0, le=10.0),
        "record_s": sc.number("length of the impulse record after its start", "s", 1.0, gt=0.0, le=100.0),
    }),
    "analysis": sc.table("the frequency grid", {
        "f_min_Hz": sc.number("lowest frequency reported", "Hz", 2.0, gt=0.0, le=1000.0),
        "f_max_Hz": sc.number("highest frequency reported", "Hz", 150.0, gt=0.0, le=1000.0),
        "df_Hz": sc.number("frequency resolution of the grid", "Hz", 1.0, gt=0.0, le=100.0),
    }),
    "simulation": sc.table("time stepping and model settings", {
        "communication_step_s": sc.number("sampling step (<= 1 ms: the grid up to 500 Hz)", "s", 5e-5,
                                          gt=0.0, le=1e-3),
        "internal_step_s": keys.internal_step(5e-5),
        "contact_mode": keys.contact_mode(),
        **keys.MESH_KEYS,
    }),
})


def excitation_signal(exc: dict, dt: float) -> np.ndarray:
    """The extra compression u(t) [m] of an excitation table, sampled at ``dt`` [s] (zero during ``settle_s``).

    Args:
        exc: the validated ``[excitation]`` table.
        dt: sampling step [s].

    Returns:
        u, shape (n,): held over each communication step.
    """
    amp = exc["amplitude_mm"] * 1e-3
    n0 = round(exc["settle_s"] / dt)
    if exc["type"] == "impulse":
        n = round(exc["record_s"] / dt)
        t = np.arange(n) * dt
        w = exc["pulse_s"]
        bump = np.where(t < w, 0.5 * amp * (1.0 - np.cos(2.0 * np.pi * t / w)), 0.0)
        return np.concatenate([np.zeros(n0), bump])
    n = round(exc["duration_s"] / dt)
    t = np.arange(n) * dt
    u = amp * sps.chirp(t, exc["f_start_Hz"], exc["duration_s"], exc["f_end_Hz"], method="linear", phi=-90.0)
    nt = round(exc["taper_s"] / dt)
    if nt:
        ramp = 0.5 * (1.0 - np.cos(np.pi * np.arange(nt) / nt))      # raised-cosine fade in and out
        u[:nt] *= ramp
        u[n - nt:] *= ramp[::-1]
    return np.concatenate([np.zeros(n0), u])


def sampling_factor(freqs: np.ndarray, dt: float) -> np.ndarray:
    """The factor by which the sampled pairs (u[k], F_z[k + 1]) distort H(f): ratio = H(f) e^{i theta} c(theta).

    Within step k the model's axle follows the line through the last two input samples (models/coupled.py:
    z(t) = u_k + (u_k - u_{k-1}) (t - t_k) / dt, its slope also the sidewall dampers' axle velocity), and
    F_z[k + 1] is the output at t_{k+1}, one step after u_k.  For u_k = e^{i omega k dt} the path's component
    at omega is c(theta) e^{i omega t} with theta = omega dt and

        c = (1 / theta) [(1 - e^{-i theta}) / i + (1 - e^{-i theta}) / theta (i theta e^{-i theta} + e^{-i theta} - 1)]

    (the mean of the path times e^{-i omega t} over one step; c -> 1 as theta -> 0), and its response sampled one
    step later carries e^{i theta}.  Dividing by both leaves H(f) up to the aliases of the path's kinks (they
    change H by < 0.5 % up to 150 Hz at dt = 0.5 ms, see the test).

    Args:
        freqs: frequencies [Hz]; dt: communication step [s].
    """
    th = 2.0 * np.pi * np.asarray(freqs, dtype=float) * dt
    e = np.exp(-1j * th)
    c = ((1.0 - e) / 1j + (1.0 - e) / th * (1j * th * e + e - 1.0)) / th
    return np.exp(1j * th) * c


def transfer_function(u: np.ndarray, dF: np.ndarray, dt: float, exc_type: str, freqs: np.ndarray,
                      df: float) -> dict:
    """H(f) = dF_z / u on ``freqs`` [Hz] and the coherence (chirp) -- see the module docstring.

    Args:
        u: extra compression [m], shape (n,); dF: force change [N], shape (n,).
        dt: sampling step [s]; exc_type: ``"chirp"`` or ``"impulse"``; df: resolution [Hz].
    """
    fs = 1.0 / dt
    if exc_type == "impulse":
        nfft = max(round(fs / df), len(u))
        f = np.fft.rfftfreq(nfft, dt)
        with np.errstate(divide="ignore", invalid="ignore"):     # the pulse's spectral zeros lie above 1 kHz
            H = np.fft.rfft(dF, nfft) / np.fft.rfft(u, nfft)
        coh = np.ones_like(f)
    else:
        nper = round(fs / df)
        if nper > len(u):
            raise ScenarioError(f"[analysis] df_Hz = {df:g} Hz needs windows of {nper * dt:g} s, longer than the "
                                f"chirp ({len(u) * dt:g} s)")
        f, Puu = sps.welch(u, fs, window="hann", nperseg=nper)
        _, PuF = sps.csd(u, dF, fs, window="hann", nperseg=nper)
        _, coh = sps.coherence(u, dF, fs, window="hann", nperseg=nper)
        H = PuF / Puu
    return {"H": np.interp(freqs, f, H.real) + 1j * np.interp(freqs, f, H.imag),
            "coherence": np.interp(freqs, f, coh)}


#: the band [Hz] of the equivalent vertical damping (issue 24: the field quotes it at 2-10 Hz, below the belt's modes)
DAMPING_BAND_HZ = (2.0, 10.0)


def equivalent_damping(freqs: np.ndarray, H: np.ndarray) -> dict:
    """The equivalent viscous vertical damping c_eq(f) = Im H / (2 pi f) [N.s/m] and its median over 2-10 Hz.

    A tire seen from the axle as a spring k and a damper c has H = k + i omega c; the tire's c_eq is the field's
    "vertical damping" (MF 6.1's VERTICAL_DAMPING, 50 N.s/m in its example set; TNO's 205/60R15, 500).

    Args:
        freqs: frequencies [Hz], shape (n,); H: transfer function [N/m], shape (n,).

    Returns:
        ``equivalent_damping_Ns_per_m`` (median over the band, nan if the grid has no point there),
        ``equivalent_damping_band_Hz`` and ``equivalent_damping_by_frequency_Ns_per_m`` (on the grid).
    """
    c_eq = H.imag / (2.0 * np.pi * freqs)
    band = (freqs >= DAMPING_BAND_HZ[0]) & (freqs <= DAMPING_BAND_HZ[1])
    return {"equivalent_damping_Ns_per_m": float(np.median(c_eq[band])) if band.any() else float("nan"),
            "equivalent_damping_band_Hz": list(DAMPING_BAND_HZ),
            "equivalent_damping_by_frequency_Ns_per_m": c_eq.tolist()}


def run(spec: dict, out_dir: Path, name: str, backend: str = "fmu") -> dict:
    """Run the excitation and estimate H(f); writes ``<name>.csv`` (H on the grid), ``<name>_trace.csv``, ``.png``.

    Args:
        spec: the scenario (tables ``rig``, ``excitation``, ``analysis``, ``simulation``; see :data:`SCHEMA`).
        out_dir: output folder.
        name: file stem of the outputs.
        backend: ``"fmu"`` or ``"python"``.

    Returns:
        JSON-serialisable summary: ``frequency_Hz``, ``magnitude_N_per_mm``, ``phase_deg``, the real and
        imaginary parts, ``coherence``, ``peak_freq_Hz``, the static stiffness and the ``files`` written.
    """
    spec = sc.validate(spec, SCHEMA)
    rig, exc, ana, sim = spec["rig"], spec["excitation"], spec["analysis"], spec["simulation"]
    dt = sim["communication_step_s"]
    if not ana["f_min_Hz"] < ana["f_max_Hz"] <= 0.5 / dt:
        raise ScenarioError(f"[analysis] need f_min_Hz < f_max_Hz <= the Nyquist frequency {0.5 / dt:g} Hz")
    if exc["type"] == "chirp" and exc["f_end_Hz"] > 0.5 / dt:
        raise ScenarioError(f"[excitation] f_end_Hz = {exc['f_end_Hz']:g} Hz is above the Nyquist frequency "
                            f"{0.5 / dt:g} Hz")
    settings = {"parameter_set": spec["parameter_set"], "internal_step": sim["internal_step_s"],
                "contact_mode": sim["contact_mode"]}
    settings.update({k: int(sim[k]) for k in ("n_nodes", "n_modes") if k in sim})
    runner = make_runner(backend)
    speed = rig["speed_kmh"] / 3.6
    free = free_rolling(runner, settings, rig["load_N"], speed)
    k_static = tangent_stiffness(runner, settings, free.axle_z, speed)
    u = excitation_signal(exc, dt)
    res = runner.simulate(settings, {"road_height": 0.0, "axle_x": 0.0, "axle_z": free.axle_z - u, "speed": speed,
                                     "drive_torque": 0.0}, dt, progress=name)
    dF = res["Fz"][1:] - free.Fz
    n0 = round(exc["settle_s"] / dt)
    freqs = np.arange(ana["f_min_Hz"], ana["f_max_Hz"] + 0.5 * ana["df_Hz"], ana["df_Hz"])
    tf = transfer_function(u[n0:], dF[n0:], dt, exc["type"], freqs, ana["df_Hz"])
    H = tf["H"] / sampling_factor(freqs, dt) / 1e3                 # N/m -> N/mm
    mag = np.abs(H)
    i_pk = int(np.argmax(mag))
    csv_path, trace_path, png_path = out_dir / f"{name}.csv", out_dir / f"{name}_trace.csv", out_dir / f"{name}.png"
    write_table(csv_path, ["frequency_Hz", "magnitude_N_per_mm", "phase_deg", "real_N_per_mm", "imag_N_per_mm",
                           "coherence"],
                zip(freqs, mag, np.degrees(np.angle(H)), H.real, H.imag, tf["coherence"]))
    write_table(trace_path, ["time_s", "compression_m", "axle_z_m", "Fz_N"],
                zip(res["time"][1:], u, free.axle_z - u, res["Fz"][1:]))
    summary = {
        "backend": backend,
        "parameter_set": spec["parameter_set"],
        "load_N": rig["load_N"],
        "speed_kmh": rig["speed_kmh"],
        "excitation": exc["type"],
        "amplitude_mm": exc["amplitude_mm"],
        "contact_mode": sim["contact_mode"],
        "axle_height_m": free.axle_z,
        "frequency_Hz": freqs.tolist(),
        "magnitude_N_per_mm": mag.tolist(),
        "phase_deg": np.degrees(np.angle(H)).tolist(),
        "real_N_per_mm": H.real.tolist(),
        "imag_N_per_mm": H.imag.tolist(),
        "coherence": tf["coherence"].tolist(),
        "peak_freq_Hz": refined_peak(freqs, mag, i_pk),
        # the zero below the peak: the belt on the contact stiffness alone, sqrt(k_c / m_b) (see the test)
        "antiresonance_freq_Hz": refined_peak(freqs[:i_pk + 1], -mag[:i_pk + 1], int(np.argmin(mag[:i_pk + 1]))),
        "peak_magnitude_N_per_mm": float(mag[i_pk]),
        "static_stiffness_N_per_mm": k_static / 1e3,
        "low_frequency_magnitude_N_per_mm": float(mag[0]),
        **equivalent_damping(freqs, H * 1e3),
        "files": files_written(csv_path, png_path, trace_csv=trace_path),
    }
    _plot(png_path, summary)
    return summary


def summary_lines(s: dict) -> list[str]:
    """The human summary: conditions, the peak and the stiffness at low frequency against the static one."""
    head = (f"{s['scenario']} (vertical_transfer, {s['backend']} backend, parameter set {s['parameter_set']}): "
            f"{s['load_N']:g} N at {s['speed_kmh']:g} km/h, {s['excitation']} of {fmt(s['amplitude_mm'])} mm, "
            f"{s['contact_mode']} contact")
    f = s["frequency_Hz"]
    rows = [("peak of |Fz / z|", s["peak_freq_Hz"], "Hz"),
            ("|Fz / z| at the peak", s["peak_magnitude_N_per_mm"], "N/mm"),
            ("anti-resonance (minimum below the peak)", s["antiresonance_freq_Hz"], "Hz"),
            (f"|Fz / z| at {fmt(f[0])} Hz", s["low_frequency_magnitude_N_per_mm"], "N/mm"),
            ("static tangent stiffness", s["static_stiffness_N_per_mm"], "N/mm"),
            ("equivalent vertical damping, median over 2-10 Hz", s["equivalent_damping_Ns_per_m"], "N.s/m"),
            ("frequency grid", f"{fmt(f[0])} .. {fmt(f[-1])} Hz, {len(f)} points", "")]
    return [head] + table_lines(("quantity", "value", "unit"), [(a, fmt(b), c) for a, b, c in rows])


def _plot(path, s):
    plt = pyplot()
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8.5, 7), sharex=True)
    f = np.array(s["frequency_Hz"])
    a1.semilogy(f, s["magnitude_N_per_mm"], "k-", label="|Fz / z| (model)")
    a1.axhline(s["static_stiffness_N_per_mm"], color="b", ls=":", label="static tangent stiffness")
    a1.axvline(s["peak_freq_Hz"], color="r", ls="--", label=f"peak {s['peak_freq_Hz']:.1f} Hz")
    a1.axvline(s["antiresonance_freq_Hz"], color="g", ls=":", label=f"zero {s['antiresonance_freq_Hz']:.1f} Hz")
    a1.set_ylabel("dynamic stiffness |Fz / z| [N/mm]")
    a1.set_title(f"Vertical transfer function, {s['load_N']:g} N, {s['speed_kmh']:g} km/h "
                 f"({s['excitation']}, {s['amplitude_mm']:g} mm)")
    a1.legend()
    a2.plot(f, s["phase_deg"], "k-", label="phase")
    a2.set_ylabel("phase [deg]")
    a2.set_xlabel("frequency [Hz]")
    if s["excitation"] == "chirp":
        b = a2.twinx()
        b.plot(f, s["coherence"], color="0.6", lw=0.8)
        b.set_ylabel("coherence [-]", color="0.5")
        b.set_ylim(0, 1.05)
    for a in (a1, a2):
        a.grid(alpha=0.3)
    fig.tight_layout()
    save_png(fig, path)
