"""What else helps the learned embedding (the scaling chapter, "Options of the long profile"): on every ordered
pair of a finished experiment's evaluation forays (12 for the default world), the experiment's vTR2 against

- the same weights read otherwise: the trunk's pooled features instead of the head's output, PCA whitening fitted
  on each pair's map (unsupervised), the eval-mode embedding pooled over a half turn (`turns=2`);
- vTR2 trained again with one setting changed (`--train NAME:key=value,...`: translation augmentation `shift`,
  a wider temporal positive `positive_offset`, a MoCo-style `queue`, a VICReg-style `variance_weight`), on the
  experiment's own training forays with its own settings and seed, resumed or skipped when finished;

each scored by the package's own pair scoring (`reproduce.score_model_pair`), the median over pairs of Recall@1
(all queries, each direction, each direction in the same and the other lane) with its 95 % interval, the paired
difference to vTR2 (resampling pairs, then queries), and the effective rank of the named map's embeddings.
The experiment's baselines are read from its saved hits. One JSON result file is written atomically (--result).

    python bench/bench_options.py --experiment runs/research/long-w0 --train shift4:shift=4 \\
        --result nbs/results/options/world0.json --work runs/research/options-w0
"""
import argparse, json, sys, time
from pathlib import Path
import numpy as np
import torch
from radar_unsup_pr.forays import Foray
from radar_unsup_pr.reproduce import read_split, score_model_pair, load_hits, pair_hits, HITS
from radar_unsup_pr.evaluate import foray_embeddings, ForayPair
from radar_unsup_pr.embed import EmbedRun, encoder_features, whiten_to_map
from radar_unsup_pr.model import load_encoder
from radar_unsup_pr.train import train_variant, parse_setting
from radar_unsup_pr.metrics import PAPER_PROTOCOL
from radar_unsup_pr.loss import effective_rank
from radar_unsup_pr.uncertainty import Bootstrap, bootstrap_pairs, bootstrap_pair_difference, verdict
from radar_unsup_pr.scaling import save_record

PARTS = {'all': lambda c: np.ones(len(c['direction']), bool),
         'same': lambda c: c['direction'] == 'same', 'reversed': lambda c: c['direction'] == 'reversed',
         'same, other lane': lambda c: (c['direction'] == 'same') & (c['lane'] == 'other lane'),
         'reversed, other lane': lambda c: (c['direction'] == 'reversed') & (c['lane'] == 'other lane'),
         'reversed, same lane': lambda c: (c['direction'] == 'reversed') & (c['lane'] == 'same lane')}

def experiment_world(exp):
    "(world folder, Split, config of its vTR2 run) of a finished experiment."
    e = json.loads((exp/'experiment.json').read_text())
    world = Path(e['data'])
    return world, read_split(world/'split.json', world), json.loads((exp/'runs'/'vTR2'/'config.json').read_text())['config']

def train_option(name, sets, exp, world, split, cfg, work, threads):
    "vTR2 trained as the experiment's was (its profile, seed, forays, cache), with `sets` changed: the run folder."
    out = work/'runs'/name
    t0 = time.time()
    r = train_variant([str(world/t) for t in split.train], 'vTR2', cfg['profile'], out, resume=True, progress=False,
                      cache_dir=str(exp/'cache'), threads=threads, seed=cfg['seed'], **sets)
    if not r.get('skipped'): print(f"trained {name} ({sets}) in {time.time() - t0:.0f} s", flush=True)
    return out

def embedder(spec):
    "foray_embeddings arguments of a model spec: RUN, RUN@turns=T or RUN@trunk."
    run, _, how = str(spec).partition('@')
    if how.startswith('turns='):
        enc, g = load_encoder(run, 'cpu')
        enc.turns = int(how[6:])
        return dict(checkpoint=enc, geometry=g)
    if how == 'trunk': return dict(checkpoint=encoder_features(run, 'trunk', 'cpu'))
    return dict(checkpoint=run)

def score_model(spec, whiten, forays, pairs, folder, cache):
    "[{map, query, hits, conds}] of every pair, and the named map's embeddings (after whitening)."
    kw = embedder(spec)
    run = EmbedRun(cache_dir=cache, progress=False)
    embs = {f: foray_embeddings(forays[f], folder=folder, run=run, **kw) for f in dict.fromkeys(f for p in pairs for f in p)}
    out, named = [], None
    for m, q in pairs:
        qe, de = whiten_to_map(embs[q], embs[m], whiten) if whiten else (embs[q], embs[m])
        s = score_model_pair(ForayPair(qe, de, forays[q], forays[m]), PAPER_PROTOCOL, None)
        out.append(dict(map=m, query=q, hits=s['hits'], conds=s['conds']))
        named = de if named is None else named
    return out, named

def summary(pairs, ref, boot):
    "Recall@1 by part (median over pairs with its interval) and the paired difference to `ref` by part."
    rec, diff = {}, {}
    for part, sel in PARTS.items():
        h = [np.where(sel(p['conds']), p['hits'], np.nan) for p in pairs]
        r = [np.where(sel(p['conds']), p['hits'], np.nan) for p in ref]
        keep = [k for k in range(len(h)) if np.isfinite(h[k]).any() and np.isfinite(r[k]).any()]
        if not keep: rec[part] = diff[part] = None; continue
        rec[part] = bootstrap_pairs([h[k] for k in keep], boot).as_dict()
        d = bootstrap_pair_difference([h[k] for k in keep], [r[k] for k in keep], boot)
        diff[part] = dict(d.as_dict(), verdict=verdict(d))
    return rec, diff

if __name__ == '__main__':
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--experiment', required=True, help="a finished rupr_reproduce experiment folder")
    ap.add_argument('--train', action='append', default=[], metavar='NAME:KEY=VALUE[,KEY=VALUE]')
    ap.add_argument('--whiten', default='32', help="dimensions of the PCA whitening (comma-separated)")
    ap.add_argument('--result', required=True); ap.add_argument('--work', required=True)
    ap.add_argument('--threads', type=int, default=1)
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    exp, work, boot = Path(a.experiment), Path(a.work), Bootstrap()
    world, split, cfg = experiment_world(exp)
    forays = {n: Foray(world/n) for n in dict.fromkeys(f for p in split.pairs for f in p)}
    vtr2 = exp/'runs'/'vTR2'
    models = {'vTR2': (vtr2, None, {}), 'vTR2, trunk': (f'{vtr2}@trunk', None, dict(features='trunk')),
              'vTR2, turns 2': (f'{vtr2}@turns=2', None, dict(turns=2))}
    for d in (int(v) for v in a.whiten.split(',') if v):
        models[f'vTR2 whitened {d}'] = (vtr2, d, dict(whiten=d))
        models[f'vTR2, trunk whitened {d}'] = (f'{vtr2}@trunk', d, dict(features='trunk', whiten=d))
    for t in a.train:
        name, sets = t.split(':', 1)
        sets = {k: parse_setting(k, v) for k, v in (kv.split('=', 1) for kv in sets.split(','))}
        models[name] = (train_option(name, sets, exp, world, split, cfg, work, a.threads), None, sets)
    scored = {}
    for name, (spec, whiten, sets) in models.items():
        t0 = time.time()
        folder = (exp/'embeddings'/'vTR2' if str(spec) == str(vtr2) else     # the experiment's own, reused
                  work/'embeddings'/name.split(' whitened')[0].replace(', ', '-').replace(' ', '_'))
        scored[name] = score_model(spec, whiten, forays, split.pairs, folder, str(exp/'cache'))
        print(f"scored {name} in {time.time() - t0:.0f} s", flush=True)
    ref = scored['vTR2'][0]
    saved = load_hits(exp/'eval'/'vTR2'/HITS)              # the experiment's own vTR2 hits: the same scoring
    same_as_saved = all(np.array_equal(np.nan_to_num(p['hits'], nan=-1), np.nan_to_num(s['hits'], nan=-1))
                        for p, s in zip(ref, saved))
    rec = dict(kind='options', experiment=str(exp), world_seed=json.loads((world/'world.json').read_text())['seed'],
               training_forays=len(split.train), pairs=len(split.pairs), reference='vTR2',
               reference_equals_experiment=same_as_saved, command=' '.join(sys.argv), models={})
    for name, (pairs, named) in scored.items():
        r, d = summary(pairs, ref, boot)
        rec['models'][name] = dict(settings=models[name][2], kind='learned', dim=int(named.emb.shape[1]),
                                   effective_rank=float(effective_rank(named.emb)), recall=r, difference=d)
    for b in sorted(p.parent.name for p in (exp/'eval').glob(f'*/{HITS}')):
        if b in ('vR', 'vT', 'vTR', 'vTR2'): continue
        pairs = load_hits(exp/'eval'/b/HITS)
        r, d = summary(pairs, ref, boot)
        rec['models'][b] = dict(settings={}, kind='baseline', recall=r, difference=d)
    save_record(Path(a.result).parent, Path(a.result).stem, rec)
    print(f"wrote {a.result}; vTR2 as the experiment scored it: {same_as_saved}")
