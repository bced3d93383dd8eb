"""The scaling study (the scaling chapter, nbs/13b_scaling): for each point of `scaling.scaling_grid` (training
forays, image size, variant, world seed, training seed) train with the quick profile's other settings on the first
n training forays of the world, score it on every ordered pair of the world's evaluation forays (12 pairs of the
default world's 4) with the paired bootstrap over pairs and queries (Recall@1 of all queries, same direction and
reversed: the median over pairs with its 95 % interval, and each query's hit), and write one result
file per point atomically into --out; a point whose file exists is skipped, so an interrupted study resumes where it
stopped. The training-free baselines are scored the same way on the same pairs (flat lines of the figure).

A world is a folder with split.json (its map and query) and its training forays, in the split's order: a point of n
forays trains on the first n. --extend grows a default world to more training forays first (`simulate.extend_world`:
a larger world's drives, the same evaluation forays), as `rupr_reproduce --profile long` does.

    python bench/bench_scaling.py --world 0:runs/demo/world --out nbs/results/scaling --work /tmp/scaling
    python bench/bench_scaling.py --world 0:W --extend 0:40   # render W's forays train-NN up to 40 first
"""
import argparse, csv, json, os, time
from dataclasses import asdict
from pathlib import Path
import numpy as np
from radar_unsup_pr.forays import Foray
from radar_unsup_pr.scaling import ScalingPoint, scaling_grid, size_geometry, save_record, read_records
from radar_unsup_pr.train import train_variant
from radar_unsup_pr.evaluate import foray_embeddings, direction_masks
from radar_unsup_pr.embed import EmbedRun
from radar_unsup_pr.protocols import apply_protocol, scoring, embedding_hits
from radar_unsup_pr.metrics import PAPER_PROTOCOL
from radar_unsup_pr.uncertainty import Bootstrap, bootstrap_pairs
from radar_unsup_pr.baselines import baseline_metric
from radar_unsup_pr.reproduce import read_split
from radar_unsup_pr.simulate import default_configs, WorldShape, extend_world

BASELINES = ('raw', 'vgg19_random', 'fft_radvlad', 'scan_context', 'radvlad', 'ring_key')

def world_forays(world):
    "(training foray folders in order, [(map, query) folders]: every ordered pair of the split's evaluation forays)."
    world = Path(world)
    s = read_split(world/'split.json', world)
    return [world/t for t in s.train], [(world/m, world/q) for m, q in s.pairs]

def grow_world(world, n_train, workers=1):
    "The world's training forays grown to `n_train` (`simulate.extend_world`: the drives it has are checked, kept)."
    meta = json.loads((Path(world)/'world.json').read_text())
    shape = WorldShape(meta['forays'], meta['seed'], meta['train_length'], meta['tests'], n_train)
    for f in extend_world(world, shape, *default_configs(meta['world']['km']), workers=workers, progress=False):
        print(f"rendered {Path(f).name}", flush=True)

def pair_record(q, db, qp, mp, metric=None):
    "One pair scored by the paper's protocol: each query's hit (None: no true place) and direction."
    qs, dbs, _ = apply_protocol(q, db, PAPER_PROTOCOL)
    h = embedding_hits(qs, dbs, scoring(PAPER_PROTOCOL), metric)
    same, _ = direction_masks(qs, dbs, qp, mp)
    return dict(map=mp.name, query=qp.name, hits=[None if np.isnan(v) else int(v) for v in h],
                same=[bool(v) for v in same])

def summarise(pairs, boot):
    "Recall@1 of all, same-direction and reversed queries: the median over the pairs that have such queries."
    out = {}
    for part, pick in (('all', lambda s: np.ones_like(s)), ('same', lambda s: s), ('reversed', lambda s: ~s)):
        hs = [np.array([np.nan if v is None else v for v in p['hits']], float)[pick(np.array(p['same']))]
              for p in pairs]
        hs = [h for h in hs if np.isfinite(h).any()]          # a pair driven one way has no queries of the other
        out[part] = bootstrap_pairs(hs, boot).as_dict() if hs else None
    return out

def score(pairs, folder, **kw):
    "Pair records of a checkpoint or a baseline (`foray_embeddings` arguments) on the pairs, each foray embedded once."
    forays = {f: Foray(f) for f in dict.fromkeys(f for p in pairs for f in p)}
    named = forays[pairs[0][0]]       # VLAD: the first pair's map's codebook describes every foray, as rupr_reproduce's
    embs = {f: foray_embeddings(fo, map_foray=named, folder=folder, **kw) for f, fo in forays.items()}
    metric = baseline_metric(kw['baseline']) if kw.get('baseline') else None
    return [pair_record(embs[q], embs[m], forays[q], forays[m], metric) for m, q in pairs]

def training_log(run):
    "(seconds, images per second) of the run's optimiser steps as its metrics.csv's last row logged them."
    rows = list(csv.DictReader(open(Path(run)/'metrics.csv')))
    return float(rows[-1]['elapsed_s']), float(rows[-1]['images_per_s'])

def run_point(p, worlds, out, work, boot, threads):
    "Train, score and record one point (skipped when its file exists or its world is short of forays)."
    train, pairs = worlds[p.world]
    if len(train) < p.forays: return print(f"{p.name}: world {p.world} has {len(train)} training forays; skipped")
    g, run, t0 = size_geometry(p.size), work/'runs'/p.name, time.time()
    s = train_variant([str(f) for f in train[:p.forays]], p.variant, 'quick', run, resume=True, progress=False,
                      seed=p.seed, cache_dir=str(work/'cache'), threads=threads,
                      cart_width=g.cart_width, cart_resolution=g.cart_resolution)
    wall = time.time() - t0
    recs = score(pairs, work/'embeddings'/p.name, checkpoint=run, run=EmbedRun(cache_dir=str(work/'cache'), progress=False))
    rec = dict(kind='point', point=asdict(p), train_forays=[f.name for f in train[:p.forays]],
               training_s=training_log(run)[0], images_per_s=training_log(run)[1],
               wall_s=None if s.get('skipped') else wall, load_avg=list(os.getloadavg()) if not s.get('skipped') else None,
               steps=s['global_step'], recall=summarise(recs, boot), pairs=recs, protocol=PAPER_PROTOCOL.to_dict())
    save_record(out, p.name, rec)
    print(f"{p.name}: Recall@1 {100 * rec['recall']['all']['estimate']:.1f} "
          f"(training {rec['training_s']:.0f} s, {s['global_step']} steps)", flush=True)

def run_baseline(b, size, world, worlds, out, work, boot):
    "Score and record one baseline at one image size on a world's pairs."
    name = f"baseline-{b}-{size}px-w{world}"
    if (Path(out)/f"{name}.json").exists(): return
    recs = score(worlds[world][1], work/'embeddings'/f"baselines-{size}px-w{world}", baseline=b,
                 geometry=size_geometry(size), run=EmbedRun(cache_dir=str(work/'cache'), progress=False))
    save_record(out, name, dict(kind='baseline', baseline=b, size=size, world=world, recall=summarise(recs, boot),
                                pairs=recs, protocol=PAPER_PROTOCOL.to_dict()))
    print(f"{name}: Recall@1 {100 * summarise(recs, boot)['all']['estimate']:.1f}", flush=True)

def ints(s): return tuple(int(v) for v in s.split(','))

if __name__ == '__main__':
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--world', action='append', required=True, metavar='SEED:DIR', help="a world folder and its seed")
    ap.add_argument('--extend', action='append', default=[], metavar='SEED:N', help="render the world's forays to N")
    ap.add_argument('--out', default='nbs/results/scaling'); ap.add_argument('--work', default='/tmp/scaling')
    ap.add_argument('--forays', default='2,5,10,20,40'); ap.add_argument('--sizes', default='64,96,128')
    ap.add_argument('--variants', default='vTR2,vT'); ap.add_argument('--worlds', default='0,1')
    ap.add_argument('--seeds', default='0'); ap.add_argument('--baselines', default=','.join(BASELINES))
    ap.add_argument('--max-points', type=int, default=None, help="stop after this many new points")
    ap.add_argument('--threads', type=int, default=1)
    a = ap.parse_args()
    dirs = {int(s): Path(d) for s, d in (w.split(':', 1) for w in a.world)}
    for e in a.extend:
        s, n = (int(v) for v in e.split(':'))
        grow_world(dirs[s], n)
    worlds, work, boot = {s: world_forays(d) for s, d in dirs.items()}, Path(a.work), Bootstrap()
    for s in worlds:
        if s not in ints(a.worlds): continue
        for b in filter(None, a.baselines.split(',')): run_baseline(b, ints(a.sizes)[0], s, worlds, a.out, work, boot)
    done = {r['point'] and ScalingPoint(**r['point']) for r in read_records(a.out) if r['kind'] == 'point'}
    todo = [p for p in scaling_grid(ints(a.forays), ints(a.sizes), tuple(a.variants.split(',')), ints(a.worlds),
                                    ints(a.seeds)) if p not in done and p.world in worlds]
    for p in todo[:a.max_points]: run_point(p, worlds, a.out, work, boot, a.threads)
