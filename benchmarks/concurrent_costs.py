"""Where the concurrent coupler's flume time goes (docs/coupling.md, the full case's time).

    python benchmarks/concurrent_costs.py static       # the static revetment flume, paper grid, t = 28-42 s
    python benchmarks/concurrent_costs.py every K      # the quick concurrent case, 2 periods, porosity_every = K
    python benchmarks/concurrent_costs.py overlap [--quick] [--periods N]   # the stones in a second process or not

``static``: the staggered case's first-stage flume (the section's zone under the packed
profile, hot-started) run to 28 s, then 2 periods: CG iterations a step, steps a period and
ms a step, to set beside the concurrent run's 12 iterations and 79 ms.  ``every K``: the quick
concurrent case after its spin-up, 2 periods together with the porosity handed over every K
flume steps: wall time, steps, CG iterations a step, x_e/D after each period (one seed).
``overlap``: the full (or quick) concurrent case after its spin-up, N periods (default 4)
alternating the stones in a second process (``coupling.concurrent.overlap``, on) and in the
flume's process (off) on the same run: wall time a period, median per mode, and where it goes.
"""
import sys
import time


def static():
    from tisim.case import load_case
    from tisim.coupling.coupler import StaggeredCoupler
    from tisim.flume.model import FlumeModel

    c = StaggeredCoupler(load_case("revetment"), log=lambda m: None)
    c.prepare()
    f = FlumeModel(c.flume_options())
    f.hot_start()
    while f.time < 28.0:
        f.step()
    it0, s0, t = f.total_iterations, f.step_count, time.perf_counter()
    while f.time < 42.0:
        f.step()
    n = f.step_count - s0
    print(f"static revetment flume (paper grid), t 28-42 s: {(f.total_iterations - it0) / n:.2f} CG iterations a step, "
          f"{n / 2:.0f} steps a period, {(time.perf_counter() - t) / n * 1000:.1f} ms a step")


def every(k: int):
    from tisim.case import load_case
    from tisim.coupling.concurrent import ConcurrentCoupler

    case = load_case("revetment_concurrent", quick=True, overrides={"coupling": {"concurrent": {"porosity_every": k}}})
    c = ConcurrentCoupler(case, log=lambda m: None)
    c.prepare()
    c.spin_up()
    it0, s0, t = c.flume.total_iterations, c.flume.step_count, time.perf_counter()
    for _ in range(2):
        c.wave_period()
    n = c.flume.step_count - s0
    print(f"porosity_every {k}: 2 periods {time.perf_counter() - t:.1f} s, {n} steps, "
          f"CG {(c.flume.total_iterations - it0) / n:.2f} a step, x_e/D {[round(h['x_e'] / c.D, 2) for h in c.history]}")


def overlap(quick: bool, periods: int):
    import statistics

    from tisim.case import load_case
    from tisim.coupling.concurrent import ConcurrentCoupler

    case = load_case("revetment_concurrent", quick=quick, overrides={"coupling": {"concurrent": {"overlap": "on"}}})
    c = ConcurrentCoupler(case, log=lambda m: None)
    c.prepare()
    c.spin_up()
    c.advance(duration=0.5)   # start the second process (its set-up is not a period's cost)
    times = {True: [], False: []}
    for k in range(periods):
        on = k % 2 == 0
        c.loop.overlap = on
        w0, t = dict(c.loop.wall), time.perf_counter()
        c.advance(duration=c.period)
        dt = time.perf_counter() - t
        times[on].append(dt)
        parts = ", ".join(f"{q} {c.loop.wall[q] - w0.get(q, 0.0):.1f}" for q in c.loop.wall)
        print(f"period {k + 1}, overlap {'on' if on else 'off'}: {dt:.1f} s ({parts})", flush=True)
    for on in (True, False):
        if times[on]:
            print(f"overlap {'on' if on else 'off'}: median {statistics.median(times[on]):.1f} s a period over "
                  f"{len(times[on])}")
    c.release()


if __name__ == "__main__":
    import tisim

    tisim.init()
    if sys.argv[1:2] == ["static"]:
        static()
    elif sys.argv[1:2] == ["every"] and len(sys.argv) == 3:
        every(int(sys.argv[2]))
    elif sys.argv[1:2] == ["overlap"]:
        n = int(sys.argv[sys.argv.index("--periods") + 1]) if "--periods" in sys.argv else 4
        overlap("--quick" in sys.argv, n)
    else:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
