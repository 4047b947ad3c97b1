"""The concurrent coupler against the staggered one over packing seeds (docs/coupling.md).

    tisim sweep revetment_concurrent --quick --seeds 8 --out runs/conc
    tisim sweep revetment --quick --seeds 8 --out runs/stag
    python benchmarks/concurrent_vs_staggered.py runs/conc runs/stag [--figure docs/figures/concurrent_vs_staggered_quick.png]
    python benchmarks/concurrent_vs_staggered.py SWEEP/'exchange=porous_*' SWEEP/'exchange=drag_*' --labels porous drag

Reads each member's result.h5: x_e/D after every wave applied to the stones (a concurrent
period; a staggered DEM wave, counted across stages), the final profile, the eroded and
deposited areas, the peak Morison force on stones near SWL per wave (where recorded), and
prints the medians and quartiles over the seeds with a rank test (Mann-Whitney) per quantity.
A folder may be a glob of member folders (a sweep's members of one value); ``--labels`` names
the two sets (default concurrent, staggered).  Where both sets' rows have them, the exchange's
figures too (per period, the median over the run).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import warnings

import h5py
import numpy as np

warnings.filterwarnings("ignore", message="All-NaN slice")  # profiles are NaN where no disc lies


def member(path: Path) -> dict:
    with h5py.File(path, "r") as f:
        D = float(f["section"].attrs["diameter"])
        x = f["section/x"][...]
        p0 = f["section/initial_profile"][...]
        rows = {k: [] for k in ("x_e", "eroded", "deposited", "peak_force_swl", "peak_drag_swl", "peak_inertia_swl",
                                "drag_of_peak_swl", "drag_on_stones_x", "resistance_on_water_x", "exchange_mismatch",
                                "volume_error")}
        last = None
        for k in sorted(f["stages"].keys(), key=int):
            w = f[f"stages/{k}/waves"]
            for name in rows:
                if name in w:
                    rows[name].extend(w[name][...].tolist())
            if f"stages/{k}/profile_after" in f:
                last = f[f"stages/{k}/profile_after"][...]
    out = {k: np.asarray(v, float) for k, v in rows.items()}
    out.update(x_e_D=out["x_e"] / D, x=x, initial=p0, final=last, D=D)
    return out


def members(folder) -> list[dict]:
    """The members under ``folder`` (its sub-folders' result.h5), or those of a glob of member folders."""
    folder = str(folder)
    if any(c in folder for c in "*?["):
        import glob

        return [member(Path(p) / "result.h5") for p in sorted(glob.glob(folder)) if (Path(p) / "result.h5").exists()]
    return [member(p) for p in sorted(Path(folder).glob("*/result.h5"))]


def spread(v) -> str:
    v = np.asarray(v, float)
    q = (np.median(v), np.percentile(v, 25), np.percentile(v, 75))
    f = "{:+.2f}" if np.abs(q).max() >= 0.05 else "{:.2e}"   # small figures (mismatch, volume) in e-format
    return f"{f.format(q[0])} ({f.format(q[1])} .. {f.format(q[2])})"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("concurrent")
    ap.add_argument("staggered")
    ap.add_argument("--figure", default=None)
    ap.add_argument("--labels", nargs=2, default=("concurrent", "staggered"))
    a = ap.parse_args(argv)
    from scipy.stats import mannwhitneyu

    la, lb = a.labels
    sets = {la: members(a.concurrent), lb: members(a.staggered)}
    for (name, ms), where in zip(sets.items(), (a.concurrent, a.staggered)):
        if not ms:
            print(f"no result.h5 under {where}", file=sys.stderr)
            return 2
    finals = {}
    print(f"| over the seeds, median (quartiles) | {la} | {lb} | Mann-Whitney p |")
    print("|---|---|---|---|")
    for label, get in (("x_e/D at the end", lambda m: m["x_e_D"][-1]), ("eroded, m^2/m", lambda m: m["eroded"][-1]),
                       ("deposited, m^2/m", lambda m: m["deposited"][-1]),
                       ("peak force on stones at SWL, largest of the run, kN/m",
                        lambda m: m["peak_force_swl"].max() / 1e3 if m["peak_force_swl"].size else np.nan),
                       ("its drag part (the stone of the largest force), kN/m",
                        lambda m: m["drag_of_peak_swl"][np.argmax(m["peak_force_swl"])] / 1e3
                        if m["drag_of_peak_swl"].size else np.nan),
                       ("largest drag alone, kN/m", lambda m: m["peak_drag_swl"].max() / 1e3 if m["peak_drag_swl"].size else np.nan),
                       ("largest inertia alone, kN/m",
                        lambda m: m["peak_inertia_swl"].max() / 1e3 if m["peak_inertia_swl"].size else np.nan),
                       ("drag on the stones (x), kN/m, median over periods",
                        lambda m: np.median(m["drag_on_stones_x"]) / 1e3 if m["drag_on_stones_x"].size else np.nan),
                       ("the water's side (x), kN/m, median over periods",
                        lambda m: np.median(m["resistance_on_water_x"]) / 1e3 if m["resistance_on_water_x"].size
                        else np.nan),
                       ("exchange mismatch, median over periods",
                        lambda m: np.median(m["exchange_mismatch"]) if m["exchange_mismatch"].size else np.nan),
                       ("largest |volume error| of a period",
                        lambda m: np.abs(m["volume_error"]).max() if m["volume_error"].size else np.nan)):
        c = [get(m) for m in sets[la]]
        s = [get(m) for m in sets[lb]]
        finals[label] = (c, s)
        ok = np.isfinite(c).all() and np.isfinite(s).all()
        p = f"{mannwhitneyu(c, s).pvalue:.2f}" if ok else "-"
        fc, fs = (spread(v) if np.isfinite(v).all() else "-" for v in (c, s))
        print(f"| {label} | {fc} | {fs} | {p} |")
    print(f"seeds: {la} {len(sets[la])}, {lb} {len(sets[lb])}")
    for name, ms in sets.items():
        print(name, "x_e/D per wave, median over seeds:",
              np.round(np.median([m["x_e_D"] for m in ms], axis=0), 2).tolist())
    if a.figure:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        fig = Figure(figsize=(11, 4.2), dpi=100)
        FigureCanvasAgg(fig)
        a1, a2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
        for (name, ms), c in zip(sets.items(), ("tab:red", "tab:blue")):
            xe = np.array([m["x_e_D"] for m in ms])
            n = np.arange(1, xe.shape[1] + 1)
            a1.fill_between(n, np.percentile(xe, 25, axis=0), np.percentile(xe, 75, axis=0), color=c, alpha=0.2, lw=0)
            a1.plot(n, np.median(xe, axis=0), "o-", color=c, label=f"{name} (median, quartiles; {len(ms)} seeds)")
            prof = np.array([m["final"] for m in ms])
            a2.plot(ms[0]["x"], np.nanmedian(prof, axis=0), color=c, lw=1.2, label=f"{name}: median final profile")
        init = np.array([m["initial"] for m in sets[la]])
        a2.plot(ms[0]["x"], np.nanmedian(init, axis=0), "k--", lw=0.8, label="initial: median profile")
        a2.axhline(0.0, color="0.5", lw=0.6, ls=":")
        a1.set_xlabel("waves on the stones (concurrent: periods; staggered: DEM waves)")
        a1.set_ylabel("x_e / D (> 0: recession)")
        a1.legend(fontsize=8)
        a2.set_xlim(0.0, 26.0)
        a2.set_ylim(-8.0, 5.0)
        a2.set_xlabel("x from the toe (m)")
        a2.set_ylabel("z (m)")
        a2.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(a.figure)
        print("figure:", a.figure)
    return 0


if __name__ == "__main__":
    sys.exit(main())
