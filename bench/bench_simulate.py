"""Simulator speed: full-resolution scans per second on one core (rendering + PNG writing), and the time of a world.
With --image: the time per scan and per foray rendered at only what the quick and paper images need
(`fmcw.image_sensor`), and the realism chapter's measures of such scans against real Oxford scans averaged down alike."""
import argparse, glob, os, sys, tempfile, time
from pathlib import Path
import numpy as np
import cv2
from radar_unsup_pr.core import shared_data
from radar_unsup_pr.radar import save_scan, load_scan, RadarScan
from radar_unsup_pr.world import WorldConfig, make_world
from radar_unsup_pr.fmcw import SensorConfig, image_sensor
from radar_unsup_pr.drive import DriveConfig
from radar_unsup_pr.simulate import WorldShape, plan_world, render_foray_scan, simulate_world, DEFAULT_KM
from radar_unsup_pr.cache import ImageGeometry, cut_bins
from radar_unsup_pr.realism import realism_table

def scans_per_s(n=60, sensor=None, clock=time.perf_counter):
    "(with PNG writing, rendering only) scans per second of `clock` (wall time, or process time on a shared machine)."
    w = make_world(WorldConfig(), seed=0); s = sensor or SensorConfig()
    plan = plan_world(w, WorldShape(3), s, DriveConfig())[1]
    render_foray_scan(w, plan, s, 0)              # the world's packed grids, made once
    with tempfile.TemporaryDirectory() as d:
        t = clock(); tr = 0.
        for i in range(n):
            t1 = clock(); scan = render_foray_scan(w, plan, s, 50 + i); tr += clock() - t1
            save_scan(Path(d) / f"{i}.png", scan)
        tot = clock() - t
    return n / tot, n / tr

IMAGES = {'quick': ImageGeometry(64, 2.0), 'paper': ImageGeometry(256, 0.5)}   # the profiles' geometries (13_train)

def cache_s(files, resolution, geo, clock=time.process_time):
    "Seconds per scan of `clock` to decode a scan file and cut it as the cache does (`geo.resample`)."
    t = clock()
    for f in files: geo.resample(load_scan(f, resolution))
    return (clock() - t) / len(files)

def image_timing(n=30, world=None):
    "Rows (what, bins, render+PNG s/scan, render s/scan, decode+cut s/scan) for full, cut and coarse sensors, CPU time."
    rows, full = [], SensorConfig()
    for name, geo in IMAGES.items():
        for what, s in [('full', full), (f'{name}: cut to {geo.max_range:.1f} m', image_sensor(full, geo.max_range)),
                        (f'{name}: {geo.bin_size:g} m bins', image_sensor(full, geo.max_range, geo.bin_size))]:
            if what == 'full' and rows: continue
            w = world or make_world(WorldConfig(), seed=0)
            plan = plan_world(w, WorldShape(3), s, DriveConfig())[1]
            render_foray_scan(w, plan, s, 0)
            with tempfile.TemporaryDirectory() as d:
                t, tr = time.process_time(), 0.
                for i in range(n):
                    t1 = time.process_time(); scan = render_foray_scan(w, plan, s, 50 + i); tr += time.process_time() - t1
                    save_scan(Path(d) / f"{i}.png", scan)
                tot = (time.process_time() - t) / n
                c = cache_s(sorted(Path(d).glob('*.png')), s.resolution, IMAGES['quick' if what == 'full' else name])
            rows.append((what, s.bins, tot, tr / n, c))
    return rows

def map_scans(seed, sensor, n=20):
    "`n` scans spread over the map foray of the default world of `seed` (as the realism chapter takes them)."
    w = make_world(WorldConfig(km=DEFAULT_KM), seed)
    plan = plan_world(w, WorldShape(3, seed), sensor, DriveConfig())[-2]
    return [render_foray_scan(w, plan, sensor, i) for i in np.linspace(20, len(plan.scan_us) - 20, n).astype(int)]

def down(scans, geo):
    "Scans as the cache cuts them for `geo` (averaged down to its bins, out to its range; first 399 azimuths)."
    return np.stack([cut_bins(s, geo.n_bins, geo.bin_size)[:399] for s in scans])

def image_realism(n=20):
    "Per profile, the realism tables of full-resolution, cut-range and coarse-rendered scans against real scans cut alike."
    files = sorted(glob.glob(str(shared_data() / 'oxford-sample' / '*' / 'radar' / '*.png'))) if shared_data() else []
    if not files: return print("realism skipped: no ../shared/data/oxford-sample")
    real = [load_scan(f) for f in files]
    full = [s for seed in (0, 1) for s in map_scans(seed, SensorConfig(), n)]
    for name, geo in IMAGES.items():
        cut, coarse = [[s for seed in (0, 1) for s in map_scans(seed, image_sensor(SensorConfig(), geo.max_range, b), n)]
                       for b in (None, geo.bin_size)]
        r, tabs = down(real, geo), [realism_table(down(real, geo), down(x, geo), geo.bin_size) for x in (full, cut, coarse)]
        print(f"\n{name} image ({geo.bin_size:g} m bins to {geo.max_range:.1f} m): {len(real)} real, {len(full)} scans each")
        print(f"{'measure':50s} {'real':>7s} {'full':>7s} {'cut':>7s} {'coarse':>7s}  target: met full / cut / coarse")
        for a, b, c in zip(*tabs):
            print(f"{a[0]:50s} {a[1]:7.3f} {a[2]:7.3f} {b[2]:7.3f} {c[2]:7.3f}  {a[3]}: {a[4]} / {b[4]} / {c[4]}")

if __name__ == '__main__':
    ap = argparse.ArgumentParser(description=__doc__); ap.add_argument('--world', action='store_true', help="also time the default world (minutes)")
    ap.add_argument('--image', action='store_true', help="time and check scans rendered at what the images need (minutes)")
    a = ap.parse_args()
    if a.image:
        w = make_world(WorldConfig(), seed=0)
        print(f"{'sensor (CPU seconds per scan, one core)':40s} {'bins':>6s} {'render+PNG':>10s} {'render':>8s} {'decode+cut':>10s}")
        for what, bins, tot, tr, c in image_timing(world=w): print(f"{what:40s} {bins:6d} {tot:10.4f} {tr:8.4f} {c:10.4f}")
        image_realism()
        sys.exit(0)
    v1 = SensorConfig(heights=False, footprint=False, clutter_falloff=False)
    print(f"{'what':58s} {'wall':>8s} {'CPU':>8s}")
    for what, s in [('full-res scans/s, one core, with PNG writing', None), ('... without heights, footprints, clutter falloff', v1)]:
        (w_png, w_r), (c_png, c_r) = scans_per_s(sensor=s), scans_per_s(sensor=s, clock=time.process_time)
        print(f"{what:58s} {w_png:8.1f} {c_png:8.1f}")
        print(f"{'  rendering only':58s} {w_r:8.1f} {c_r:8.1f}")
    print(f"(CPU: per second of this process's CPU time, what one free core gives on a shared machine; load {os.getloadavg()[0]:.1f})")
    for what, kw in [('small world (km=0.5, 3 forays)', dict(shape=WorldShape(3), world_cfg=WorldConfig(km=0.5)))] + \
                    ([('default world', {})] if a.world else []):
        with tempfile.TemporaryDirectory() as d:
            t = time.perf_counter(); done = simulate_world(Path(d) / 'world', progress=False, **kw)
            n = sum(len((p / 'radar.timestamps').read_text().splitlines()) for p in done)
            print(f"{f'{what}: {n} scans on {os.cpu_count()} cores, s':58s} {time.perf_counter() - t:8.1f}")
