"Simulator speed: full-resolution scans per second on one core (rendering + PNG writing), and the time of a world."
import argparse, os, sys, tempfile, time
from pathlib import Path
import numpy as np
from radar_unsup_pr.radar import save_scan
from radar_unsup_pr.world import WorldConfig, make_world
from radar_unsup_pr.fmcw import SensorConfig
from radar_unsup_pr.drive import DriveConfig
from radar_unsup_pr.simulate import plan_world, render_foray_scan, simulate_world

def scans_per_s(n=60):
    w = make_world(WorldConfig(), seed=0); s = SensorConfig()
    plan = plan_world(w, 3, s, DriveConfig(), 0)[1]
    with tempfile.TemporaryDirectory() as d:
        t = time.perf_counter(); tr = 0.
        for i in range(n):
            t1 = time.perf_counter(); scan = render_foray_scan(w, plan, s, 50 + i); tr += time.perf_counter() - t1
            save_scan(Path(d) / f"{i}.png", scan)
        tot = time.perf_counter() - t
    return n / tot, n / tr

if __name__ == '__main__':
    ap = argparse.ArgumentParser(description=__doc__); ap.add_argument('--world', action='store_true', help="also time the default world (minutes)")
    a = ap.parse_args()
    with_png, render_only = scans_per_s()
    print(f"{'what':45s} {'value':>10s}")
    print(f"{'full-res scans/s, one core, with PNG writing':45s} {with_png:10.1f}")
    print(f"{'full-res scans/s, one core, rendering only':45s} {render_only:10.1f}")
    for what, kw in [('small world (km=0.5, 3 forays)', dict(forays=3, world_cfg=WorldConfig(km=0.5)))] + \
                    ([('default world', {})] if a.world else []):
        with tempfile.TemporaryDirectory() as d:
            t = time.perf_counter(); done = simulate_world(Path(d) / 'world', progress=False, **kw)
            n = sum(len((p / 'radar.timestamps').read_text().splitlines()) for p in done)
            print(f"{f'{what}: {n} scans on {os.cpu_count()} cores, s':45s} {time.perf_counter() - t:10.1f}")
