"Simulator speed: full-resolution scans per second on one core (rendering + PNG writing), and the time of a world."
import argparse, os, sys, tempfile, time
from pathlib import Path
import numpy as np
from radar_unsup_pr.radar import save_scan
from radar_unsup_pr.world import WorldConfig, make_world
from radar_unsup_pr.fmcw import SensorConfig
from radar_unsup_pr.drive import DriveConfig
from radar_unsup_pr.simulate import plan_world, render_foray_scan, simulate_world

def scans_per_s(n=60, sensor=None, clock=time.perf_counter):
    "(with PNG writing, rendering only) scans per second of `clock` (wall time, or process time on a shared machine)."
    w = make_world(WorldConfig(), seed=0); s = sensor or SensorConfig()
    plan = plan_world(w, 3, s, DriveConfig(), 0)[1]
    render_foray_scan(w, plan, s, 0)              # the world's packed grids, made once
    with tempfile.TemporaryDirectory() as d:
        t = clock(); tr = 0.
        for i in range(n):
            t1 = clock(); scan = render_foray_scan(w, plan, s, 50 + i); tr += clock() - t1
            save_scan(Path(d) / f"{i}.png", scan)
        tot = clock() - t
    return n / tot, n / tr

if __name__ == '__main__':
    ap = argparse.ArgumentParser(description=__doc__); ap.add_argument('--world', action='store_true', help="also time the default world (minutes)")
    a = ap.parse_args()
    v1 = SensorConfig(heights=False, footprint=False, clutter_falloff=False)
    print(f"{'what':58s} {'wall':>8s} {'CPU':>8s}")
    for what, s in [('full-res scans/s, one core, with PNG writing', None), ('... without heights, footprints, clutter falloff', v1)]:
        (w_png, w_r), (c_png, c_r) = scans_per_s(sensor=s), scans_per_s(sensor=s, clock=time.process_time)
        print(f"{what:58s} {w_png:8.1f} {c_png:8.1f}")
        print(f"{'  rendering only':58s} {w_r:8.1f} {c_r:8.1f}")
    print(f"(CPU: per second of this process's CPU time, what one free core gives on a shared machine; load {os.getloadavg()[0]:.1f})")
    for what, kw in [('small world (km=0.5, 3 forays)', dict(forays=3, world_cfg=WorldConfig(km=0.5)))] + \
                    ([('default world', {})] if a.world else []):
        with tempfile.TemporaryDirectory() as d:
            t = time.perf_counter(); done = simulate_world(Path(d) / 'world', progress=False, **kw)
            n = sum(len((p / 'radar.timestamps').read_text().splitlines()) for p in done)
            print(f"{f'{what}: {n} scans on {os.cpu_count()} cores, s':58s} {time.perf_counter() - t:8.1f}")
