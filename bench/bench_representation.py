"""Representations of one trained encoder on one map and query: the head's output, the trunk's pooled features,
each PCA-whitened on the map's own embeddings; their Recall@1 (all, same direction, reversed), the effective rank
of the map's embeddings, and (where `radar_unsup_pr.uncertainty` exists) the paired-bootstrap interval of each
against the head's output as it is. Embeddings are reused from the folder `rupr_evaluate --embeddings` keeps."""
import argparse, importlib.util
from pathlib import Path
import numpy as np
from radar_unsup_pr.forays import Foray
from radar_unsup_pr.embed import encoder_features, whiten_to_map
from radar_unsup_pr.evaluate import foray_embeddings
from radar_unsup_pr.embed import EmbedRun
from radar_unsup_pr.metrics import check_pairs, nearest_true_rank, PAPER_PROTOCOL
from radar_unsup_pr.localise import travel_directions
from radar_unsup_pr.loss import effective_rank

def hits(q, db, protocol=PAPER_PROTOCOL):
    "(n_q,) 1 where the nearest map scan is a true place, 0 where not, NaN where the query has none."
    rank = nearest_true_rank(check_pairs(q.emb, db.emb, q.xy, db.xy, protocol=protocol), protocol)
    return np.where(rank < 0, np.nan, (rank < 1).astype(float))

def recall(h, mask=None):
    "Recall@1 in percent over the queries of `mask` that have a true place."
    h = h if mask is None else h[mask]
    return 100 * np.nanmean(h)

def representations(mp, qp, checkpoint, folder, dims, device='cpu', cache_dir=None):
    "{name: (query, map) embeddings} for the head and the trunk, as they are and whitened to each of `dims`."
    out = {}
    for features in ('head', 'trunk'):
        kw = dict(checkpoint=encoder_features(checkpoint, features, device),
                  run=EmbedRun(device=device, cache_dir=cache_dir, progress=False),
                  folder=Path(folder) / ('' if features == 'head' else features))
        db, q = foray_embeddings(mp, **kw), foray_embeddings(qp, **kw)
        out[features] = (q, db)
        for d in dims:
            if d <= min(len(db) - 1, db.emb.shape[1]): out[f'{features}, whitened to {d}'] = whiten_to_map(q, db, d)
    return out

if __name__ == '__main__':
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument('--map', required=True); ap.add_argument('--query', required=True)
    ap.add_argument('--checkpoint', required=True); ap.add_argument('--embeddings', required=True)
    ap.add_argument('--other', action='append', default=[], metavar='CHECKPOINT:EMBEDDINGS',
                    help="another checkpoint (with its embeddings folder) compared on the same queries, head and trunk")
    ap.add_argument('--dims', default='16,32,64'); ap.add_argument('--cache-dir', default=None); ap.add_argument('--radius', type=float, default=PAPER_PROTOCOL.radius)
    a = ap.parse_args()
    mp, qp = Foray(a.map), Foray(a.query)
    reps = representations(mp, qp, a.checkpoint, a.embeddings, [int(d) for d in a.dims.split(',')],
                           cache_dir=a.cache_dir)
    for o in a.other:
        ck, folder = o.split(':')
        for k, v in representations(mp, qp, ck, folder, [], cache_dir=a.cache_dir).items(): reps[f"{Path(ck).name}: {k}"] = v
    q0, db0 = reps['head']
    same = travel_directions(q0.xy, qp.headings[q0.index], db0.xy, mp.headings[db0.index])
    H = {k: hits(q, db, PAPER_PROTOCOL.but(radius=a.radius)) for k, (q, db) in reps.items()}
    unc = importlib.util.find_spec('radar_unsup_pr.uncertainty')
    if unc: from radar_unsup_pr.uncertainty import paired_difference, verdict
    print(f"{'representation':34s} {'dim':>4s} {'eff. rank':>9s} {'R@1 all':>8s} {'same':>6s} {'rev.':>6s}  "
          f"{'all - head [95 %]           reversed - head [95 %]' if unc else '(no uncertainty chapter: no intervals)'}")
    for k, (q, db) in reps.items():
        ivs = [paired_difference(H[k][m], H['head'][m]) for m in (slice(None), ~same)] if unc else []
        d = '   '.join(f"{100 * iv.estimate:+5.1f} [{100 * iv.lo:+5.1f}, {100 * iv.hi:+5.1f}] {verdict(iv)}" for iv in ivs)
        print(f"{k:34s} {db.emb.shape[1]:4d} {effective_rank(db.emb):9.1f} {recall(H[k]):8.1f} "
              f"{recall(H[k], same):6.1f} {recall(H[k], ~same):6.1f}  {d}")
    print(f"queries: {len(q0)} ({same.sum()} same direction, {(~same).sum()} reversed); map {len(db0)} scans")
