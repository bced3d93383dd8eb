"""Why sequences lift reversed queries less, on a finished `make demo` (its world and a quick run), and what the
query's scans turned half a revolution change: `rupr_evaluate --seq`'s report (single scans, sequences of scans
and in metres, each also with the turned scans for the paths driving the map backwards), per direction, and a
diagnosis of every query:

- oracle: the share of queries for which the best true places of the window's scans (each scan free to take any
  map place within the protocol's radius, chosen with ground truth: an upper bound on any alignment) beat the best
  wrong path of the metres matcher (every path, every map place beyond the radius). If even the oracle seldom
  wins, the descriptor's similarities are the limit, not the matcher's alignment;
- oracle (nearest): the same with each scan's nearest map place only (the ground-truth alignment itself);
- the single scan's true place rank (median), and the median heading difference between a query and its
  wrong single-scan matches (near 0: the descriptor matches places seen facing the query's way);
- the slope of the true alignment over the windows (map metres per query metre by the query's own odometry:
  -1 driving backwards), and whether a window ever runs off the map at its true place;
- all of it again with the turned scans.

    python bench/bench_sequences.py [--demo runs/demo] [--model vTR2] [--seq 10] [--out nbs/results/sequences.json]

It embeds the query's scans once more (turned), in a temporary folder, and writes the report and the diagnosis
as JSON (the localise chapter shows them).
"""
import argparse, json, os, tempfile, time
from pathlib import Path
import numpy as np
import torch
from scipy.spatial import cKDTree
from radar_unsup_pr.embed import load_embeddings, embed_foray, EmbedRun
from radar_unsup_pr.forays import Foray
from radar_unsup_pr.metrics import embedding_distances, jsonable, PAPER_PROTOCOL
from radar_unsup_pr.localise import (sequence_report, sequence_matrices, travel_directions, travelled, Travel,
                                     metre_rows, half_turned)

def oracle(D, q_xy, m_xy, q_dist, seq_len, gap, wrong_best, radius):
    "Per query: the oracle's mean over the window of the best true distance, and of the nearest place's; wins of each."
    dist = np.hypot(*(q_xy[:, None] - m_xy[None]).transpose(2, 0, 1))
    best_true = np.where(dist <= radius, D, np.inf).min(1)
    nearest = cKDTree(m_xy).query(q_xy)[1]
    free, near = np.empty(len(D)), np.empty(len(D))
    for i in range(len(D)):
        r = metre_rows(q_dist, i, seq_len, gap)
        free[i], near[i] = best_true[r].mean(), D[r, nearest[r]].mean()
    return free < wrong_best, near < wrong_best

def diagnose(q, db, D, S_metres, travel, same, q_yaw, m_yaw, seq_len, protocol):
    "The diagnosis per direction (see the module's docstring), percentages and medians."
    dist = np.hypot(*(q.xy[:, None] - db.xy[None]).transpose(2, 0, 1))
    wrong = dist > protocol.radius
    I = np.arange(len(D))
    free, near = oracle(D, q.xy, db.xy, travel.query, seq_len, travel.window_gap,
                        np.where(wrong, S_metres, np.inf).min(1), protocol.radius)
    j = D.argmin(1)
    true_d = np.where(~wrong, D, np.inf).min(1)
    rank = (D < true_d[:, None]).sum(1)
    dh = np.degrees(np.abs(np.angle(np.exp(1j * (q_yaw - m_yaw[j])))))
    nearest = cKDTree(db.xy).query(q.xy)[1]
    slope = np.full(len(D), np.nan)
    for i in range(len(D)):
        r = metre_rows(travel.query, i, seq_len, travel.window_gap)
        dq = travel.query[r[0]] - travel.query[r[-1]]
        if dq > 0: slope[i] = (travel.map[nearest[r[0]]] - travel.map[nearest[r[-1]]]) / dq
    off = ~np.isfinite(S_metres[I, nearest])
    out = {}
    for part, m in (('same', same), ('reversed', ~same)):
        w = m & wrong[I, j]
        out[part] = dict(queries=int(m.sum()), single_recall_at_1=100 * float((~wrong[I, j])[m].mean()),
                         oracle=100 * float(free[m].mean()), oracle_nearest=100 * float(near[m].mean()),
                         true_rank_median=float(np.median(rank[m])),
                         wrong_heading_median_deg=float(np.median(dh[w])) if w.any() else float('nan'),
                         slope_median=float(np.nanmedian(slope[m])), off_map_at_truth=100 * float(off[m].mean()))
    return out

def diagnosis_markdown(diag):
    "The diagnosis as a Markdown table: one row per direction and descriptor."
    cols = [('single_recall_at_1', 'single R@1 (%)'), ('oracle', 'oracle (%)'), ('oracle_nearest', 'oracle, nearest (%)'),
            ('true_rank_median', 'true place rank'), ('wrong_heading_median_deg', 'wrong matches: heading diff (deg)'),
            ('slope_median', 'true slope'), ('off_map_at_truth', 'off the map at truth (%)'), ('queries', 'queries')]
    lines = ['| scans | direction | ' + ' | '.join(c for _, c in cols) + ' |', '|---|---|' + '---|' * len(cols)]
    for kind, d in diag.items():
        for part, v in d.items():
            lines.append(f'| {kind} | {part} | ' + ' | '.join(f'{v[k]:.1f}' if isinstance(v[k], float) else str(v[k])
                                                               for k, _ in cols) + ' |')
    return '\n'.join(lines) + '\n'

def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--demo', default='runs/demo', help="a finished make demo: world/, runs/, embeddings/")
    ap.add_argument('--model', default='vTR2')
    ap.add_argument('--seq', type=int, default=10)
    ap.add_argument('--out', default='nbs/results/sequences.json')
    ap.add_argument('--cache_dir', default=None)
    a = ap.parse_args()
    torch.set_num_threads(1)
    demo, t0 = Path(a.demo), time.time()
    qf, mf = Foray(demo/'world'/'query'), Foray(demo/'world'/'map')
    q, db = (load_embeddings(demo/'embeddings'/a.model/f'{n}.npz') for n in ('query', 'map'))
    run = demo/'runs'/a.model
    with tempfile.TemporaryDirectory() as tmp:
        turned = embed_foray(half_turned(run, 'cpu'), qf, Path(tmp)/'turned.npz',
                             EmbedRun(device='cpu', cache_dir=a.cache_dir, progress=False), name=f'{run} (turned)',
                             strict=True)
    turned = type(q)(turned.emb[np.searchsorted(turned.index, q.index)], q.timestamps, q.xy, q.foray, turned.checkpoint,
                     q.index)
    q_yaw, m_yaw = qf.headings[q.index], mf.headings[db.index]
    travel = Travel(travelled(qf)[q.index], travelled(mf)[db.index])
    protocol = PAPER_PROTOCOL
    rep = sequence_report(q, db, a.seq, (q_yaw, m_yaw), protocol, travel=travel, turned=turned)
    same = travel_directions(q.xy, q_yaw, db.xy, m_yaw)
    Ss = sequence_matrices(q, db, a.seq, travel=travel, turned=turned)
    D, Dt = embedding_distances(q.emb, db.emb), embedding_distances(turned.emb, db.emb)
    diag = {'as recorded': diagnose(q, db, D, Ss['metres'], travel, same, q_yaw, m_yaw, a.seq, protocol),
            'turned': diagnose(q, db, Dt, Ss['metres_turned'], travel, same, q_yaw, m_yaw, a.seq, protocol)}
    what = (f"{a.model} of {demo} (query {qf.name} against map {mf.name}), K = {a.seq}, paper protocol; "
            f"bench/bench_sequences.py, {time.strftime('%Y-%m-%d')}")
    res = dict(what=what, model=a.model, report=jsonable(rep), diagnosis=diag, diagnosis_markdown=diagnosis_markdown(diag))
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(json.dumps(res, indent=1))
    from radar_unsup_pr.localise import sequence_markdown
    print(what)
    print(sequence_markdown(rep, f'{a.model}: single scans and sequences of {a.seq}'))
    print(res['diagnosis_markdown'])
    print(f"{time.time() - t0:.0f} s; written {a.out}")

if __name__ == '__main__': main()
