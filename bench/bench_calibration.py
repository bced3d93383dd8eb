"""Calibration of the world's difficulty: Recall@1 of the training-free baselines, query against map.

For a list of cumulative configurations (the old physics, then each world-v2 change added in turn, through the
switches and parameters of `WorldConfig`, `SensorConfig` and `DriveConfig`), build the world of each seed, render its map and
query forays only (`plan_world`, then `render_forays` on the last two plans), describe them with the package's
baselines and score Recall@1 at 25 m over all queries, same-direction ones and reversed ones
(`evaluate.recall_by_direction`). One row per configuration and seed goes to nbs/results/calibration.csv.

usage: OMP_NUM_THREADS=1 python bench/bench_calibration.py [--km 0.6] [--seeds 0 1] [--only LABEL ...] [--out CSV]
       [--vary FIELD=VALUE ...]   (a tuple field as FIELD=V1,V2,...)
"""
import argparse, csv, os, shutil, sys, tempfile, time, warnings
from dataclasses import replace
from pathlib import Path
from radar_unsup_pr.world import WorldConfig, make_world
from radar_unsup_pr.fmcw import SensorConfig
from radar_unsup_pr.drive import DriveConfig
from radar_unsup_pr.simulate import WorldShape, plan_world, render_forays
from radar_unsup_pr.forays import Foray
from radar_unsup_pr.baselines import foray_descriptors, baseline_metric
from radar_unsup_pr.embed import EmbedRun
from radar_unsup_pr.metrics import recall_at_n, PAPER_PROTOCOL
from radar_unsup_pr.evaluate import recall_by_direction

BASES = ('fft_radvlad', 'radvlad', 'scan_context', 'raw')
# world v1: the parameters as they were before world v2 (the previous release's defaults)
V1_WORLD = dict(styles=4, random_start=False, gap=(0., 2.5), p_back=0., facade_points=0.,
                widths=(8., 10., 12., 16., 20.), setback=(0., 7.), furniture=6., p_street_trees=0.6)
V1_DRIVE = dict(lane_wander=0.)
V1_SENSOR = dict(multipath_range_loss=False, heights=False, footprint=False, clutter_falloff=False, incidence_power=4., incidence_floor=0.03,
                 noise_level=2.6, noise_near=2.0, noise_ramp=0., noise_shape=2.0, noise_blur=(0.5, 3.))
# cumulative changes: (label, what changed, world, sensor and drive overrides), each on top of the ones before;
# the last is world v2, the defaults
STEPS = [
    ('v1', 'world v1 (the previous defaults)', {}, {}, {}),
    ('styles', '24 facade styles, each street side starting at a random lot', dict(styles=24, random_start=True), {}, {}),
    ('gaps', 'gaps of 0.5-6 m between lots', dict(gap=(0.5, 6.)), {}, {}),
    ('heights', 'building heights, buildings behind lots, elevation shadows from a 2 m antenna',
     dict(p_back=0.45), dict(heights=True), {}),
    ('facade_points', 'point scatterers on facades, 3.5 m apart', dict(facade_points=3.5), {}, {}),
    ('footprint', 'facades at grazing incidence fill the beam over a stretch of range', {}, dict(footprint=True), {}),
    ('ground', 'clutter falloff with grazing angle; rough facades (|cos|^2 above 0.12)', {},
     dict(clutter_falloff=True, incidence_power=2., incidence_floor=0.12), {}),
    ('receiver', "the receiver's noise: lighter tails, the sensitivity-time ramp", {},
     dict(noise_level=2.1, noise_near=4.5, noise_ramp=8., noise_shape=1.5, noise_blur=(0.25, 2.)), {}),
    ('streets', 'narrower streets (8-14 m), setbacks of 0-3 m, denser street furniture and trees, '
     'noise amplitude 2.3',
     dict(widths=(8., 9., 10., 12., 14.), setback=(0., 3.), furniture=3., p_street_trees=0.8), dict(noise_level=2.3),
     {}),
    ('drive', "the vehicle wanders 0.35 m about its lane over 10 m, as the real drive's yaw rates", {}, {},
     dict(lane_wander=0.35, wander_length=10.)),
    ('ghosts', "multipath ghosts carry the range loss of their path, twice the direct one's (world v2)", {},
     dict(multipath_range_loss=True), {}),
]

def configs(steps=STEPS):
    "The cumulative (label, change, WorldConfig, SensorConfig and DriveConfig overrides) of each step."
    w, s, v, out = dict(V1_WORLD), dict(V1_SENSOR), dict(V1_DRIVE), []
    for label, change, dw, ds, dv in steps:
        w.update(dw)
        s.update(ds)
        v.update(dv)
        out.append((label, change, dict(w), dict(s), dict(v)))
    return out

def sensitivity(settings:list, last:tuple) -> tuple:
    "The step of world v2 (`last`) with `FIELD=VALUE` settings changed, each routed to the config that has the field."
    w, s, v = dict(last[2]), dict(last[3]), dict(last[4])
    fields = [(w, WorldConfig(km=1)), (s, SensorConfig()), (v, DriveConfig())]
    for kv in settings:
        k, _, val = kv.partition('=')
        home = next(((d, c) for d, c in fields if hasattr(c, k)), None)
        if home is None or not val:
            sys.exit(f"--vary {kv}: expected FIELD=VALUE with a field of WorldConfig, SensorConfig or DriveConfig")
        d, c = home
        kind = type(getattr(c, k))                      # the field's own type: a tuple as VALUE,VALUE,...
        try: d[k] = tuple(float(x) for x in val.split(',')) if kind is tuple else kind(float(val))
        except ValueError: sys.exit(f"--vary {kv}: {val!r} is not {'numbers' if kind is tuple else 'a number'}")
    label = ' '.join(settings)
    return (label, f'world v2 but {label} (a sensitivity, not a default)', w, s, v)

def render_map_query(out, wcfg, scfg, dcfg, seed):
    "Build the world of `seed` and render its map and query forays into `out`."
    world = make_world(wcfg, seed)
    plans = plan_world(world, WorldShape(3, seed), scfg, dcfg)[-2:]
    render_forays(out, world, plans, scfg, dcfg, workers=1, progress=False)
    return Foray(out / 'map'), Foray(out / 'query'), world.route.length

def score(m, q, name, cache_dir):
    "Recall@1 at 25 m of baseline `name`: all, same direction, reversed, and the same-direction count."
    kw = dict(run=EmbedRun(cache_dir=cache_dir, progress=False), map_foray=m)
    db, qq = foray_descriptors(name, m, **kw), foray_descriptors(name, q, **kw)
    metric = baseline_metric(name)
    with warnings.catch_warnings():
        warnings.simplefilter('ignore')
        a = recall_at_n(qq.emb, db.emb, qq.xy, db.xy, ns=(1,), protocol=PAPER_PROTOCOL, metric=metric)
    d = recall_by_direction(qq, db, q, m, metric=metric)
    return float(a[1]), d['same'], d['reversed'], d['n_same'], d['n_reversed']

def run_one(label, change, w, s, v, seed, km, keep=None):
    "One row of the table."
    t = time.perf_counter()
    wcfg, scfg = replace(WorldConfig(km=km), **w).check(), replace(SensorConfig(), **s).check()
    dcfg = replace(DriveConfig(), **v).check()
    d = Path(keep) if keep else Path(tempfile.mkdtemp(prefix='rupr-calib-'))
    if d.exists(): shutil.rmtree(d)
    d.mkdir(parents=True)
    try:
        m, q, route = render_map_query(d, wcfg, scfg, dcfg, seed)
        t_render = time.perf_counter() - t
        row = dict(step=label, change=change, seed=seed, km=km, route_m=round(route), n_map=len(m), n_query=len(q))
        for b in BASES:
            tb = time.perf_counter()
            r = score(m, q, b, d / 'cache')
            row.update({f'{b}_all': r[0], f'{b}_same': r[1], f'{b}_reversed': r[2]})
            row.update({'n_same': r[3], 'n_reversed': r[4], f'{b}_s': round(time.perf_counter() - tb, 1)})
        row.update(render_s=round(t_render, 1), seconds=round(time.perf_counter() - t, 1))
        return row
    finally:
        if not keep: shutil.rmtree(d, ignore_errors=True)

def fmt(row):
    f = lambda b: '/'.join(f"{100 * row[f'{b}_{p}']:.1f}" for p in ('all', 'same', 'reversed'))
    return (f"{row['step']:16s} seed {row['seed']}: FFT-RadVLAD {f('fft_radvlad')}  RadVLAD {f('radvlad')}  "
            f"SC {f('scan_context')}  raw {f('raw')}  (same {row['n_same']}, rev {row['n_reversed']}, {row['seconds']} s)")

if __name__ == '__main__':
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--km', type=float, default=0.6, help="route length of each world")
    ap.add_argument('--seeds', type=int, nargs='+', default=[0, 1])
    ap.add_argument('--only', nargs='*', help="steps to run (default: all); the others' changes still accumulate")
    ap.add_argument('--out', default=str(Path(__file__).parent.parent / 'nbs' / 'results' / 'calibration.csv'))
    ap.add_argument('--keep', help="render into this folder and keep it (one step and seed)")
    ap.add_argument('--vary', nargs='+', metavar='FIELD=VALUE',
                    help="instead: world v2 with these fields of WorldConfig, SensorConfig or DriveConfig changed "
                         "(a sensitivity, not a default), e.g. lane_wander=0.5 wander_length=10 or widths=10,12,14")
    a = ap.parse_args()
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    old = list(csv.DictReader(out.open())) if out.is_file() else []
    steps = configs()
    if a.vary: steps = [sensitivity(a.vary, steps[-1])]
    for label, change, w, s, v in steps:
        if a.only and label not in a.only: continue
        for seed in a.seeds:
            row = run_one(label, change, w, s, v, seed, a.km, a.keep)
            print(fmt(row), flush=True)
            old = [r for r in old if not (r['step'] == label and int(r['seed']) == seed)] + [row]
            order = {c[0]: i for i, c in enumerate(STEPS)}
            old.sort(key=lambda r: (order.get(r['step'], len(STEPS)), r['step'], int(r['seed'])))
            with open(out, 'w', newline='') as fh:
                wr = csv.DictWriter(fh, fieldnames=list(row))
                wr.writeheader()
                wr.writerows([{k: r.get(k, '') for k in row} for r in old])
