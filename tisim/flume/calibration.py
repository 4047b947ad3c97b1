"""The wave maker's drive calibrated in the empty flume (``tisim calibrate``), as a laboratory
calibrates its paddle: run the case's flume with no structure, compare each gauge's spectrum
with the target sea's at the same place over the same window, and give the per-frequency
amplitude gain (``flume.waves.drive_f``, ``drive_gain``) that makes the target there
(tisim.diagnostics.spectral.drive_gain; docs/waves.md, "A drive calibrated in the empty flume").

The window starts after the maker's ramp and the travel of the slowest generated component (the
shortest, at the band's upper frequency, by its group velocity) to the farthest gauge; for a
periodic sea (``waves.repeat``) it is one repeat period exactly, so that the target holds the
spectrum's m0 and the comparison has no sampling error.  Spectra are whole-record periodograms
summed over the bins.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import InputError
from .waves import group_velocity

BIN_WIDTH = 0.025  # [Hz] default width of the correction's bins (9-12 harmonics of a 600 s sea)


def case_label(case) -> str:
    """The case's run.name, or its file's stem."""
    return case.options.run.name or Path(str(case.name)).stem


def plan(case, gauges=None, start=None, bin_width: float = BIN_WIDTH) -> dict:
    """Check a case for a drive calibration and choose its gauges, window and bins, before
    anything runs (InputError naming the key or the argument).  Returns the plan as a dict."""
    o = case.options
    name = case_label(case)
    f = o.flume
    if f is None or o.stones is not None or o.coupling is not None:
        raise InputError(f"calibrate: {name} is not a flume-only case; a drive is calibrated in the empty flume "
                         "(a case with [flume] alone)")
    w = f.waves
    if w is None or w.theory != "irregular":
        theory = None if w is None else w.theory
        raise InputError(f"calibrate: flume.waves.theory is {theory!r} in {name}; a drive calibration is for "
                         "irregular seas (theory = \"irregular\")")
    if f.porous or f.obstacles:
        raise InputError(f"calibrate: {name}'s flume holds {len(f.porous)} porous zone(s) and {len(f.obstacles)} "
                         "obstacle(s); a drive is calibrated in the empty flume: remove them in a copy of the case "
                         "(keep the grid, the step, the sea and the gauges)")
    if w.steps:
        raise InputError(f"calibrate: flume.waves.steps = {list(w.steps)}; calibrate one height at a time (leave the "
                         "steps out; the loss grows with the height)")
    names = [p.name for p in f.probes]
    chosen = list(gauges) if gauges else names
    if not chosen:
        raise InputError(f"calibrate: {name} has no flume.probes; add surface gauges where the sea must be right")
    unknown = [g for g in chosen if g not in names]
    if unknown:
        raise InputError(f"calibrate: --gauges {','.join(unknown)}: not among the case's probes ({', '.join(names)})")
    if not bin_width > 0.0:
        raise InputError(f"calibrate: --bin {bin_width!r}: must be a positive width in Hz")
    if f.probe_every <= 0.0:
        raise InputError(f"calibrate: flume.probe_every = {f.probe_every:g} in {name} (a sample every step); the "
                         "spectra need uniform gauge records: give a sampling interval, e.g. 0.1 s")
    if w.repeat > 0.0 and abs(w.repeat / f.probe_every - round(w.repeat / f.probe_every)) > 1e-6:
        raise InputError(f"calibrate: flume.probe_every = {f.probe_every:g} s does not divide flume.waves.repeat = "
                         f"{w.repeat:g} s; the window must hold one repeat period of whole samples")
    depth = f.wave_depth()
    sea = w.make(depth, f.gravity)
    lo, hi = sea.f_range
    xs = {p.name: p.x for p in f.probes}
    x_far = max(xs[g] for g in chosen) - f.x[0]
    t0 = (w.ramp_periods * w.period + x_far / group_velocity(hi, depth, f.gravity)) if start is None else float(start)
    t0 = math.ceil(t0 / f.probe_every - 1e-9) * f.probe_every   # on the gauges' samples: a repeat period is then whole
    end = o.run.end_time
    t1 = t0 + w.repeat - 0.5 * f.probe_every if w.repeat > 0.0 else end
    if t1 > end + 1e-9 or t1 - t0 < 10.0 * w.period:
        raise InputError(f"calibrate: the window {t0:.0f}-{t1:.0f} s does not fit in run.end_time = {end:g} s with 10 "
                         f"peak periods at least (the ramp and the travel to the farthest gauge take {t0:.0f} s); "
                         "lengthen run.end_time")
    nbins = max(2, round((hi - lo) / bin_width))
    previous = w.drive_row(w.height)   # the run's own drive gain, if any: the result is the product (an iteration)
    # x from the maker (the wave's own coordinate: the maker is at the flume's left end)
    return dict(gauges=chosen, window=(t0, t1), edges=np.linspace(lo, hi, nbins + 1), previous=previous,
                x={g: xs[g] - f.x[0] for g in chosen})


def analyse(result_file, case, p: dict) -> dict:
    """The gain from a finished run's gauge records (``plan``'s window and bins), and Hm0 of each
    gauge over the band against the target sea's there."""
    from ..diagnostics.spectral import band_moments, drive_gain, periodogram
    from ..io.results import open_results

    f = case.options.flume
    sea = f.waves.make(f.wave_depth(), f.gravity)  # the target: no drive gain
    band = sea.f_range
    t0, t1 = p["window"]
    spectra, targets, rows = [], [], {}
    fr = None
    with open_results(result_file) as r:
        for g in p["gauges"]:
            d = r.series(f"flume/probes/{g}")
            t, eta = np.asarray(d["time"]), np.asarray(d["eta"])
            sel = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
            fr, S = periodogram(t[sel], eta[sel])
            _, St = periodogram(t[sel], sea.eta(p["x"][g], t[sel]))
            spectra.append(S)
            targets.append(St)
            h, ht = (4.0 * math.sqrt(band_moments(fr, s, band)[0]) for s in (S, St))
            rows[g] = dict(x=p["x"][g] + f.x[0], Hm0=h, Hm0_target=ht)
    centres, gain = drive_gain(fr, spectra, targets, p["edges"], p["previous"])
    return dict(gauges=rows, drive_f=centres.tolist(), drive_gain=gain.tolist(), window=list(p["window"]),
                band=list(band), previous=None if p["previous"] is None else [list(v) for v in p["previous"]])


def case_lines(result: dict, heights=None, rows=None) -> str:
    """The lines for the case file's [flume.waves] (or its inline waves table): drive_f and
    drive_gain of one calibration, or with ``heights`` and ``rows`` (one result per height)
    drive_heights and drive_gains."""
    f = "drive_f = [" + ", ".join(f"{v:.4f}" for v in result["drive_f"]) + "]"
    if heights is None:
        return f + "\ndrive_gain = [" + ", ".join(f"{v:.3f}" for v in result["drive_gain"]) + "]"
    table = ", ".join("[" + ", ".join(f"{v:.3f}" for v in r["drive_gain"]) + "]" for r in rows)
    return f + "\ndrive_heights = [" + ", ".join(f"{h:g}" for h in heights) + "]\ndrive_gains = [" + table + "]"


def write(result: dict, out: Path):
    import json

    (Path(out) / "calibration.json").write_text(json.dumps(result, indent=1))
