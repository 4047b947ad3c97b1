"""The irregular calibration flume (issue 15, part 4): Hm0 at 1, 2 and 3 peak wavelengths
against the target sea, spectra, wall time per wave.

Runs the packaged ``irregular_calibration`` case (``--quick``: its coarse 40-period variant)
through ``tisim run``'s Simulation into a folder, then analyses the gauge records of result.h5
over the window after the ramp and the travel of the slowest components
(tisim.diagnostics.spectral.sea_state): Hm0 over the generated band and over all f, Tp, Tm01,
Tm-1,0, H1/3, T1/3, Hmax, the long-wave Hm0 below the band, the target sea's Hm0 (the maker's
sea, its bound terms included at order 2) at the same gauge over the same window, and K_r from the three gauges at 3Lp (Mansard-Funke).
Writes benchmarks/results/irregular_calibration_{full,quick}.json, a figure of the measured
against the target spectra (docs/figures/irregular_calibration_{full,quick}.png) and the
section of docs/waves.md between its markers.

    python benchmarks/irregular_calibration.py [--quick] [--out DIR]
    python benchmarks/irregular_calibration.py --overrides '{"flume": {"advection_blend": 0.1}}' --label a01
        (a variant: its own JSON, results/irregular_calibration_{full,quick}_LABEL.json, not the doc)
    python benchmarks/irregular_calibration.py --report          # the doc again from the JSON
    python benchmarks/irregular_calibration.py --derive-gain results/irregular_calibration_full.json
        (the maker's drive correction that run calls for: flume.waves.drive_f, drive_gain)
"""
from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
GAUGES = ("1Lp", "2Lp", "3Lp")
SEPARATION = ("3Lp", "3Lp+0.125Lp", "3Lp+0.25Lp")
# analysis windows [s]: after the 2 Tp ramp and the travel of the slowest component to 3Lp
# (full: f <= 0.275 Hz, c_g = 2.8 m/s, 77 s; quick: f <= 0.195 Hz, c_g = 4 m/s, 55 s)
WINDOW = {False: 100.0, True: 80.0}
TOLERANCE = 0.05  # the issue's: Hm0 at 1L, 2L, 3L within 5 % of the target
GAIN_BIN = 0.025  # [Hz] the drive correction's bins (9-12 harmonics of the 600 s sea, 3 of the Welch spectrum each)
MARK = ("<!-- irregular_calibration:start -->", "<!-- irregular_calibration:end -->")


def result_path(quick: bool, label: str = "") -> Path:
    return HERE / "results" / f"irregular_calibration_{'quick' if quick else 'full'}{'_' + label if label else ''}.json"


def run_case(quick: bool, out: Path, overrides=None) -> dict:
    """The case through the Simulation (as `tisim run`); wall time and steps."""
    import tisim
    from tisim.case import load_case
    from tisim.scene import Scene
    from tisim.simulation import Simulation

    info = tisim.init()
    case = load_case("irregular_calibration", quick=quick, overrides=overrides)
    sim = Simulation(Scene(case).build(), out, overwrite=True, log=lambda m: None)
    t0 = time.perf_counter()
    summary = sim.run()
    wall = time.perf_counter() - t0
    return dict(wall_s=wall, steps=int(getattr(summary, "steps", 0) or 0), device=info.device,
                precision=info.precision, end_time=case.options.run.end_time)


def analyse(result_file: Path, quick: bool, overrides=None) -> dict:
    """Sea state at the gauges from result.h5 (see the module docstring)."""
    from tisim.case import load_case
    from tisim.diagnostics.spectral import sea_state, separate_irregular
    from tisim.io.results import open_results

    case = load_case("irregular_calibration", quick=quick, overrides=overrides)
    w = case.options.flume.waves
    depth = case.options.flume.wave_depth()
    sea = w.make(depth, case.options.flume.gravity)
    band = tuple(w.f_range)
    t0 = WINDOW[quick]
    # a periodic sea (waves.repeat) is analysed over one repeat period exactly (its last sample
    # excluded): the record then holds the generated m0, Hs, and no sampling error
    t1 = t0 + w.repeat - 0.5 * case.options.flume.probe_every if w.repeat > 0.0 else np.inf
    rows = {}
    with open_results(result_file) as r:
        recs = {}
        for g in GAUGES + SEPARATION:
            d = r.series(f"flume/probes/{g}")
            recs[g] = (np.asarray(d["time"]), np.asarray(d["eta"]), float(r.attrs(f"flume/probes/{g}")["x"]))
    for g in GAUGES:
        t, eta, x = recs[g]
        s = sea_state(t, eta, t0, t1, band=band, segments=4 if quick else 8)
        all_f = sea_state(t, eta, t0, t1, segments=4 if quick else 8)   # Hm0 over all f, the same estimator
        target = sea.eta(x, t)
        st = sea_state(t, target, t0, t1, band=band, segments=4 if quick else 8)
        rows[g] = dict(x=x, Hm0=s["Hm0"], Hm0_all=all_f["Hm0"], Hm0_target=st["Hm0"], Tp=s["Tp"], Tp_w=s["Tp_w"],
                       Tm01=s["Tm01"], Tm_10=s["Tm_10"], H13=s["H13"], T13=s["T13"], Hmax=s["Hmax"], waves=s["n"],
                       Hm0_long=s["Hm0_long"], Tp_target=st["Tp_w"], f=s["f"].tolist(), S=s["S"].tolist(),
                       S_target=st["S"].tolist())
    ts = [recs[g][0] for g in SEPARATION]
    tt = ts[0][(ts[0] >= t0) & (ts[0] <= t1)]
    sep = separate_irregular(tt, [np.interp(tt, recs[g][0], recs[g][1]) for g in SEPARATION],
                             [recs[g][2] for g in SEPARATION], depth, f_range=band)
    return dict(gauges=rows, window=[t0, float(min(t1, recs[GAUGES[0]][0][-1]))], repeat=w.repeat, band=list(band), hs=w.height, tp=w.period,
                Kr=sep["Kr"], Hm0_incident=sep["Hm0_incident"], spectrum_analytic=dict(
                    f=np.linspace(band[0] * 0.5, band[1] * 1.2, 200).tolist(),
                    S=sea.spectrum(np.linspace(band[0] * 0.5, band[1] * 1.2, 200)).tolist()))


def figure(d: dict, path: Path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(GAUGES), figsize=(12, 3.6), sharey=True)
    for ax, g in zip(axes, GAUGES):
        row = d["gauges"][g]
        ax.plot(row["f"], row["S_target"], color="0.6", lw=2, label="target sea at the gauge (the maker's, order 2)")
        ax.plot(row["f"], row["S"], color="C0", label="flume")
        ax.plot(d["spectrum_analytic"]["f"], d["spectrum_analytic"]["S"], "k--", lw=0.8, label="JONSWAP (Goda), Hs 3 m, untruncated")
        for b in d["band"]:
            ax.axvline(b, color="0.8", lw=0.8)
        ax.set_xlim(0.0, 0.35)
        ax.set_title(f"{g} (x = {row['x']:.1f} m): Hm0 {row['Hm0']:.2f} m")
        ax.set_xlabel("f (Hz)")
    axes[0].set_ylabel("S (m²/Hz)")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def section(d: dict, quick: bool) -> str:
    r = d["run"]
    per_wave = r["wall_s"] / (r["end_time"] / d["tp"])
    lines = [f"#### {'quick (`--quick`)' if quick else 'full'}: {r['end_time']:.0f} s ({r['end_time'] / d['tp']:.0f} Tp), "
             f"{d['date']}", "",
             f"Machine: {r['device']}, float{r['precision']}; wall {r['wall_s']:.0f} s, {per_wave:.2f} s per peak "
             f"period; window {d['window'][0]:.0f}-{d['window'][1]:.0f} s; generated band {d['band'][0]:g}-"
             f"{d['band'][1]:g} Hz.  Figure: `docs/figures/irregular_calibration_{'quick' if quick else 'full'}.png`.", "",
             "| gauge | Hm0 (band) | the linear sea's Hm0 there | flume / linear sea - 1 | Hm0 / Hs - 1 | Hm0 all f | "
             "Tp (weighted) | Tm01 | Tm-1,0 | H1/3 | T1/3 | Hmax | waves | long-wave Hm0 |", "|" + "---|" * 14]
    for g in GAUGES:
        x = d["gauges"][g]
        lines.append(f"| {g} | {x['Hm0']:.3f} m | {x['Hm0_target']:.3f} m | {100 * (x['Hm0'] / x['Hm0_target'] - 1):+.1f} % | "
                     f"{100 * (x['Hm0'] / d['hs'] - 1):+.1f} % | "
                     f"{x['Hm0_all']:.3f} m | {x['Tp_w']:.2f} s | {x['Tm01']:.2f} s | {x['Tm_10']:.2f} s | "
                     f"{x['H13']:.3f} m | {x['T13']:.2f} s | {x['Hmax']:.2f} m | {x['waves']} | {x['Hm0_long']:.3f} m |")
    worst = max(abs(d["gauges"][g]["Hm0"] / d["hs"] - 1) for g in GAUGES)
    worst_sea = max(abs(d["gauges"][g]["Hm0"] / d["gauges"][g]["Hm0_target"] - 1) for g in GAUGES)
    sampling = ("the sea repeats over the window (waves.repeat), so that record holds Hs exactly" if d.get("repeat")
                else "what this record of the sea holds there, which differs from Hs by the record's sampling")
    lines += ["", f"Target Hs = {d['hs']:g} m, Tp = {d['tp']:g} s: the worst gauge is {100 * worst:.1f} % off Hs "
                  f"({'within' if worst <= TOLERANCE else 'outside'} the issue's 5 %) and {100 * worst_sea:.1f} % off "
                  f"the target sea (the maker's, its bound terms included at order 2) at the same gauge over the same window (the same phases; {sampling}).  "
                  f"Hm0 is the band's variance in the record (the periodogram's moments).  Hm0 over all f "
                  f"adds the harmonics above the band and the long waves below it.  Reflection at 3Lp "
                  f"(Mansard-Funke over 3Lp, +0.125, +0.25 Lp): K_r = {d['Kr']:.3f}."]
    return "\n".join(lines) + "\n"


def write_doc(doc: Path):
    parts = []
    for quick in (False, True):
        p = result_path(quick)
        if p.exists():
            parts.append(section(json.loads(p.read_text()), quick))
    body = ("### Irregular calibration flume (`irregular_calibration`)\n\nGenerated by "
            "`python benchmarks/irregular_calibration.py [--quick]` from benchmarks/results/"
            "irregular_calibration_*.json (the case file gives the sea and why).\n\n" + "\n".join(parts))
    text = doc.read_text() if doc.exists() else ""
    if MARK[0] in text:
        a, rest = text.split(MARK[0], 1)
        b = rest.split(MARK[1], 1)[1]
        text = a + MARK[0] + "\n" + body + MARK[1] + b
    else:
        text = text.rstrip() + "\n\n" + MARK[0] + "\n" + body + MARK[1] + "\n"
    doc.write_text(text)
    print(f"wrote {doc}")


def derived_gain(d: dict, width: float = GAIN_BIN):
    """The drive correction (tisim.diagnostics.spectral.drive_gain) from a run's JSON: the three
    gauges pooled, bins of about ``width`` [Hz] across the generated band, times the gain that
    run was driven with (``flume.waves.drive_gain`` among its overrides, or none)."""
    from tisim.diagnostics.spectral import drive_gain

    lo, hi = d["band"]
    edges = np.linspace(lo, hi, max(2, round((hi - lo) / width)) + 1)
    rows = [d["gauges"][g] for g in GAUGES]
    w = ((d.get("overrides") or {}).get("flume") or {}).get("waves") or {}
    previous = (w["drive_f"], w["drive_gain"]) if w.get("drive_gain") else None
    return drive_gain(np.asarray(rows[0]["f"]), [r["S"] for r in rows], [r["S_target"] for r in rows], edges, previous)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default=None, help="run folder (default: a temporary one)")
    ap.add_argument("--report", action="store_true", help="only the doc and figures from the stored JSON")
    ap.add_argument("--doc", default=str(ROOT / "docs" / "waves.md"))
    ap.add_argument("--overrides", default="", help="case overrides (JSON) of a variant; needs --label")
    ap.add_argument("--label", default="", help="a variant's name: its JSON beside the shipped case's, no doc")
    ap.add_argument("--derive-gain", metavar="JSON", default="",
                    help="print the drive correction (flume.waves.drive_f, drive_gain) a run's JSON calls for, and stop")
    a = ap.parse_args(argv)
    if a.derive_gain:
        sys.path.insert(0, str(ROOT))
        f, gain = derived_gain(json.loads(Path(a.derive_gain).read_text()))
        print("drive_f = [" + ", ".join(f"{v:.4f}" for v in f) + "]")
        print("drive_gain = [" + ", ".join(f"{v:.3f}" for v in gain) + "]")
        return
    if bool(a.overrides) != bool(a.label):
        ap.error("--overrides and --label go together (a variant is not the shipped case)")
    over = json.loads(a.overrides) if a.overrides else None
    sys.path.insert(0, str(ROOT))
    if not a.report:
        import tempfile

        out = Path(a.out) if a.out else Path(tempfile.mkdtemp(prefix="irregular_calibration_"))
        run = run_case(a.quick, out, over)
        d = analyse(out / "result.h5", a.quick, over)
        d.update(run=run, date=time.strftime("%Y-%m-%d"), machine=platform.processor() or platform.machine(),
                 overrides=over)
        result_path(a.quick, a.label).write_text(json.dumps(d, indent=1))
        for g in GAUGES:
            x = d["gauges"][g]
            print(f"{g}: Hm0 {x['Hm0']:.3f} m (target sea {x['Hm0_target']:.3f}, Hs {d['hs']}), Tp_w {x['Tp_w']:.2f} s, "
                  f"H1/3 {x['H13']:.3f} m, {x['waves']} waves, long-wave Hm0 {x['Hm0_long']:.3f} m")
        print(f"K_r {d['Kr']:.3f}; wall {run['wall_s']:.0f} s")
        if a.label:
            return
    for quick in (False, True):
        p = result_path(quick)
        if p.exists():
            figure(json.loads(p.read_text()), ROOT / "docs" / "figures" / f"irregular_calibration_{'quick' if quick else 'full'}.png")
    write_doc(Path(a.doc))


if __name__ == "__main__":
    main()
