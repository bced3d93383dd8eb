"""Speed of the evaluation: all metrics of a 10,000 x 10,000 query x database evaluation on the CPU,
and queries per second against a 250,000-embedding FAISS database (128-D, random data)."""
import os, time, warnings
import numpy as np
import faiss
from radar_unsup_pr.metrics import place_metrics, recall_at_n
from radar_unsup_pr.database import PlaceDatabase

def route(n, rng):   # a smooth drive, 1 m per scan, slowly turning (so it crosses itself now and then)
    h = np.cumsum(rng.normal(0, 0.05, n))
    return np.cumsum(np.stack([np.cos(h), np.sin(h)], 1), 0)

def timed(f, *args, **kw):
    "f's result, its wall time and its CPU time."
    t0, c0 = time.perf_counter(), time.process_time()
    r = f(*args, **kw)
    return r, time.perf_counter() - t0, time.process_time() - c0

def main():
    rng = np.random.default_rng(0)
    n, d = 10_000, 128
    db_xy = route(n, rng); q_xy = db_xy + rng.normal(0, 3, (n, 2))
    db = rng.normal(size=(n, d)).astype(np.float32)
    q = (db + rng.normal(0, 1, (n, d))).astype(np.float32)
    rows = []
    (res, curve), t, c = timed(place_metrics, q, db, q_xy, db_xy, ns=(1, 2, 3))
    rows.append(('place_metrics (Recall@1-3, Recall@P, F) 10k x 10k', f'{t:.2f} s',
                 f'{c:.2f} CPU-s; {curve.n_pos} positive, {curve.n_neg} negative pairs'))
    _, t, c = timed(recall_at_n, q, db, q_xy, db_xy)
    rows.append(('recall_at_n 10k x 10k', f'{t:.2f} s', f'{c:.2f} CPU-s'))
    m = 250_000
    big = rng.normal(size=(m, d)).astype(np.float32)
    t0 = time.perf_counter()
    pdb = PlaceDatabase(big, np.arange(m, dtype=np.int64), rng.uniform(0, 1e4, (m, 2)), backend='faiss')
    t_build = time.perf_counter() - t0
    qs = rng.normal(size=(2000, d)).astype(np.float32)
    pdb.query(qs[:10], k=5)
    _, t, _ = timed(pdb.query, qs, k=5)
    rows.append((f'FAISS IndexFlatL2 {m} x {d}: batch of 2000 queries, k=5', f'{len(qs) / t:.0f} queries/s',
                 f'build {t_build:.2f} s, {faiss.omp_get_max_threads()} threads'))
    t0 = time.perf_counter()
    for x in qs[:100]: pdb.query(x[None], k=5)
    t = time.perf_counter() - t0
    rows.append((f'FAISS IndexFlatL2 {m} x {d}: one query at a time, k=5', f'{100 / t:.0f} queries/s', ''))
    w = max(len(r[0]) for r in rows)
    print(f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at the start (wall times suffer when it exceeds the cores)")
    print(f"{'what':<{w}}  {'result':>16}  notes")
    print('-' * (w + 30))
    for a, b, c in rows: print(f'{a:<{w}}  {b:>16}  {c}')

if __name__ == '__main__': main()
