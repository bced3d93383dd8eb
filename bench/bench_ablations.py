"""Ablations of the learned encoder: which change to today's quick profile makes the
embedding learn places. Each configuration trains vTR2 (or the variant it names) with the package's own
`train.train_variant` on the world's training forays, embeds map and query with `embed.embed_foray`,
and scores them as `rupr_reproduce` does (`metrics.recall_at_n` at 25 m overall, and
`evaluate.recall_by_direction` for the queries driving the map's way and reversed), beside the
effective rank and mean cosine of the map embeddings (`loss.effective_rank`, `loss.mean_cosine`), the
health of the trainer's 64 fixed training scans at the end, and the training seconds.

    OMP_NUM_THREADS=1 nice -n 5 .venv/bin/python bench/bench_ablations.py [--world DIR] [--label NAME]
        [--only NAME ...] [--baselines raw fft_radvlad] [--threads 1] [--work /tmp/L-abl]

The world is `make demo`'s (runs/demo/world) unless --world names another; --label names it in the tables.

Rows are appended to nbs/results/ablations.csv as each configuration finishes (a configuration already
there for the same world is skipped, so the script can be run in pieces); the runs' metrics.csv rows go
to nbs/results/ablations_metrics.csv. The training chapter reads both.
"""
import argparse, csv, hashlib, json, os, sys, time, warnings
from pathlib import Path
import numpy as np
from radar_unsup_pr.forays import Foray
from radar_unsup_pr.train import train_variant, make_config, build_caches, PROFILES
from radar_unsup_pr.embed import embed_foray, EmbedRun
from radar_unsup_pr.metrics import recall_at_n, PAPER_PROTOCOL
from radar_unsup_pr.loss import effective_rank, mean_cosine
from radar_unsup_pr.reproduce import read_split, evaluate_one
from radar_unsup_pr.evaluate import recall_by_direction

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT/'nbs'/'results'
# the quick profile as it was when the ablations began, whatever `quick` becomes
OLD = dict(profile='quick', bn=False, input_norm='none', head_bn=True, lr=3e-4, warmup=0, schedule='constant',
           channel_div=4, temperature=0.1, cart_width=64, cart_resolution=2.0, batch_size=12, turns=1)
OLD_EPOCHS = 3
BEST = dict(bn=True, input_norm='data')

# name -> (what changes, in words; settings on top of today's quick profile; variant; training forays (None: all))
CONFIGS = {
    'quick (before)': ("today's quick profile: plain VGG-19/4, head BN, 64 px at 2 m, 3 epochs", {}, 'vTR2', None),
    'input data': ("input standardised by the training images' mean and std", dict(input_norm='data'), 'vTR2', None),
    'bn': ("batch norm after every convolution (vgg19_bn)", dict(bn=True), 'vTR2', None),
    'bn + input data': ("both", BEST, 'vTR2', None),
    'bn + input image': ("bn, each image standardised by its own statistics", dict(bn=True, input_norm='image'),
                         'vTR2', None),
    'bn + data, no head bn': ("bn + data, plain head (no BatchNorm1d before the projection)",
                              BEST | dict(head_bn=False), 'vTR2', None),
    'bn + data, lr 1e-3 cosine': ("bn + data, Adam 1e-3 with 50 steps of warm-up and a cosine decay",
                                  BEST | dict(lr=1e-3, warmup=50, schedule='cosine'), 'vTR2', None),
    'bn, lr 1e-3 cosine': ("bn, Adam 1e-3 with 50 steps of warm-up and a cosine decay",
                           dict(bn=True, lr=1e-3, warmup=50, schedule='cosine'), 'vTR2', None),
    'bn + data, 6 epochs': ("bn + data, twice the steps", BEST | dict(epochs=6), 'vTR2', None),
    'bn + data, 12 epochs': ("bn + data, four times the steps", BEST | dict(epochs=12), 'vTR2', None),
    'bn + data, batch 24': ("bn + data, 24 places a batch (half the steps, as many images)", BEST | dict(batch_size=24),
                            'vTR2', None),
    'bn + data, batch 48': ("bn + data, 48 places a batch (a quarter of the steps, as many images)",
                            BEST | dict(batch_size=48), 'vTR2', None),
    'bn + data, t 0.2': ("bn + data, temperature 0.2", BEST | dict(temperature=0.2), 'vTR2', None),
    'bn + data, t 0.05': ("bn + data, temperature 0.05", BEST | dict(temperature=0.05), 'vTR2', None),
    'bn + data, 1 foray': ("bn + data, one training foray instead of all", BEST, 'vTR2', 1),
    'bn + data, 6 forays': ("bn + data, the first six training forays", BEST, 'vTR2', 6),
    'bn + data, 2 epochs': ("bn + data, two epochs instead of three", BEST | dict(epochs=2), 'vTR2', None),
    'bn + data, channel_div 2': ("bn + data, VGG-19 at half width", BEST | dict(channel_div=2), 'vTR2', None),
    'bn + data, 96 px at 1.33 m': ("bn + data, 96 px images of the same 128 m square",
                                   BEST | dict(cart_width=96, cart_resolution=128 / 96), 'vTR2', None),
    'bn + data, 96 px, 2 epochs': ("bn + data, 96 px images of the same 128 m square, two epochs instead of three",
                                   BEST | dict(cart_width=96, cart_resolution=128 / 96, epochs=2), 'vTR2', None),
    'bn + data, 96 px, channel_div 8': ("bn + data, 96 px images of the same 128 m square, VGG-19 at an eighth width",
                                        BEST | dict(cart_width=96, cart_resolution=128 / 96, channel_div=8), 'vTR2', None),
    'bn + data, 128 px at 1 m, channel_div 8': ("bn + data, 128 px images of the same 128 m square, VGG-19 at an "
                                                "eighth width", BEST | dict(cart_width=128, cart_resolution=1.0,
                                                                            channel_div=8), 'vTR2', None),
    'bn + data, 96 px, 1 epoch': ("bn + data, 96 px images of the same 128 m square, one epoch instead of three",
                                  BEST | dict(cart_width=96, cart_resolution=128 / 96, epochs=1), 'vTR2', None),
    'bn + data, 96 px, 1 epoch, 2 turns': ("bn + data, 96 px, one epoch, the embedding pooled over the image and its "
                                           "half turn", BEST | dict(cart_width=96, cart_resolution=128 / 96, epochs=1,
                                                                    turns=2), 'vTR2', None),
    'bn + data, vT': ("bn + data, variant vT", BEST, 'vT', None),
    'bn + data, vR': ("bn + data, variant vR", BEST, 'vR', None),
    'bn + data, vTR': ("bn + data, variant vTR", BEST, 'vTR', None),
    'before, vT': ("today's quick profile, variant vT", {}, 'vT', None),
}
COLS = ['world', 'world_label', 'name', 'variant', 'change', 'settings', 'train_forays', 'steps', 'threads', 'train_s', 'final_loss',
        'recall_at_1', 'recall_at_1_same', 'recall_at_1_reversed', 'n_same', 'n_reversed', 'map_effective_rank',
        'map_mean_cosine', 'health_effective_rank', 'health_mean_cosine', 'health_alignment', 'health_uniformity']


def done_names(path:Path, world:str) -> set:
    "The configurations already in the CSV for `world`."
    if not path.exists(): return set()
    with open(path) as f: return {r['name'] for r in csv.DictReader(f) if r['world'] == world}


def append_rows(path:Path, cols:list, rows:list):
    "Append rows (dicts) to a CSV, writing its header first when it is new."
    new = not path.exists()
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, 'a', newline='') as f:
        w = csv.DictWriter(f, cols)
        if new: w.writeheader()
        w.writerows(rows)


def scores(q, db, qf:Foray, mf:Foray) -> dict:
    "Recall@1 overall and by direction, as `rupr_reproduce` computes them, and the map embeddings' health."
    with warnings.catch_warnings():
        warnings.simplefilter('ignore')
        r = recall_at_n(q.emb, db.emb, q.xy, db.xy, ns=(1,), protocol=PAPER_PROTOCOL)
    d = recall_by_direction(q, db, qf, mf)
    return dict(recall_at_1=float(r[1]), recall_at_1_same=d['same'], recall_at_1_reversed=d['reversed'],
                n_same=d['n_same'], n_reversed=d['n_reversed'], map_effective_rank=effective_rank(db.emb),
                map_mean_cosine=mean_cosine(db.emb))


def run_config(name:str, world:Path, label:str, split, work:Path, threads:int, steps=None) -> tuple[dict, list]:
    "Train, embed and score one configuration: its row and its metrics.csv rows."
    change, over, variant, n_forays = CONFIGS[name]
    over = dict(over)
    epochs = over.pop('epochs', OLD_EPOCHS)
    train = [str(world/n) for n in split.train[:n_forays]]
    run = work/'runs'/name.replace(' ', '_').replace(',', '')
    kw = dict(cache_dir=str(work/'cache'), threads=threads, progress=False) | OLD | over
    build_caches(make_config(train, variant, **{k: v for k, v in kw.items() if k != 'progress'}), progress=False)
    t = time.perf_counter()
    r = train_variant(train, variant, out=run, epochs=epochs, steps=steps, resume=True, **kw)
    wall = time.perf_counter() - t
    m = list(csv.DictReader(open(run/'metrics.csv')))
    mf, qf = Foray(world/split.map), Foray(world/split.query)
    quiet = EmbedRun(cache_dir=kw['cache_dir'], progress=False)
    emb = lambda f: embed_foray(run, f, out=run/'emb'/f'{f.name}.npz', run=quiet, strict=True)
    last = m[-1]
    row = dict(world=str(world), world_label=label, name=name, variant=variant, change=change, settings=json.dumps(over | (
        {'epochs': epochs} if epochs != OLD_EPOCHS else {})), train_forays=len(train), steps=r['global_step'], threads=threads,
        train_s=round(float(last['elapsed_s']) if last['elapsed_s'] else wall, 1),
        final_loss=float(np.nanmean([float(x['loss']) for x in m[-5:]])),
        **scores(emb(qf), emb(mf), qf, mf), **{f'health_{k}': float(last[k]) for k in
                                               ('effective_rank', 'mean_cosine', 'alignment', 'uniformity')})
    return row, [dict(world=str(world), world_label=label, name=name) | x for x in m]


def baseline_rows(names:list, world:Path, label:str, split, work:Path) -> list:
    "The baselines' Recall@1 on the same map and query (the quick profile's images), as rows of the table."
    mf, qf = Foray(world/split.map), Foray(world/split.query)
    rows = []
    for b in names:
        t = time.perf_counter()
        res = evaluate_one(b, {split.map: mf, split.query: qf}, [(split.map, split.query)], work/'baselines',
                           baseline=b, geometry=PROFILES['quick'].geometry,
                           run=EmbedRun(cache_dir=str(work/'cache'), progress=False))
        d = res['recall_at_1_by_direction']
        rows.append(dict(world=str(world), world_label=label, name=f'baseline {b}', variant='', change=f'baseline {b}', settings='{}',
                         train_forays=0, steps=0, threads=0, train_s=round(time.perf_counter() - t, 1),
                         recall_at_1=res['recall_at_n'][1], recall_at_1_same=d['same'],
                         recall_at_1_reversed=d['reversed'], n_same=d['n_same'], n_reversed=d['n_reversed']))
    return rows


def default_world() -> Path:
    "The world of `make demo` (runs/demo/world)."
    return ROOT/'runs'/'demo'/'world'


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--world', default=None, help="a world folder with split.json (default: make demo's)")
    ap.add_argument('--label', default=None, help="the world's name in the tables (default: its path)")
    ap.add_argument('--only', nargs='*', default=list(CONFIGS),
                    help=f'configurations (none: only the --baselines), of: {", ".join(CONFIGS)}')
    ap.add_argument('--baselines', nargs='*', default=[], help='baselines to score too (e.g. raw fft_radvlad)')
    ap.add_argument('--threads', type=int, default=1)
    ap.add_argument('--work', default='/tmp/L-abl', help='runs, caches and embeddings')
    ap.add_argument('--out', default=str(RESULTS/'ablations.csv'))
    ap.add_argument('--steps', type=int, default=None, help='cap the optimiser steps (smoke runs; use another --out)')
    a = ap.parse_args(argv)
    world = Path(a.world) if a.world else default_world()
    split, out, work = read_split(world/'split.json', world), Path(a.out), Path(a.work)
    work = work/f"{world.name}-{hashlib.sha256(str(world.resolve()).encode()).hexdigest()[:8]}"
    done = done_names(out, str(world))
    todo = [b for b in a.baselines if f'baseline {b}' not in done]
    label = a.label or str(world)
    if todo: append_rows(out, COLS, baseline_rows(todo, world, label, split, work))
    for name in a.only:
        if name in done: continue
        t = time.time()
        row, mrows = run_config(name, world, label, split, work, a.threads, a.steps)
        append_rows(out, COLS, [row])
        append_rows(out.with_name('ablations_metrics.csv'), list(mrows[0]), mrows)
        print(f"{name:<32} R@1 {100 * row['recall_at_1']:5.1f} same {100 * row['recall_at_1_same']:5.1f} "
              f"rev {100 * row['recall_at_1_reversed']:5.1f} rank {row['map_effective_rank']:5.1f} "
              f"cos {row['map_mean_cosine']:.3f} train {row['train_s']:.0f} s (total {time.time() - t:.0f} s)",
              flush=True)
    return 0


if __name__ == '__main__': sys.exit(main())
