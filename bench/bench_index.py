"""Approximate search at scale: PlaceIndex ('exact', 'ivf', 'hnsw', and what 'auto' picks) over 250,000 and
1,000,000 places of 128-d embeddings, on 2 threads with batched queries. Build time (training, adding and
calibration), memory per place (the serialised index), queries per second, and Recall@1 agreement with exact
search (the fraction of queries whose nearest place is the exact one, or as near). Queries per second are
given as wall time and as CPU time (`threads` x queries / CPU seconds: what idle cores would give on a busy
machine).

Data: `index.route_embeddings` (streets of 500 places, a random walk along each) and queries that are noisy
copies of random map places -- a second drive past them; add `--random` for i.i.d. Gaussian embeddings, the
worst case of any approximate index (no structure to exploit).

    python bench/bench_index.py [--sizes 250000 1000000] [--random] [--threads 2]

Measured on a shared 2-core Xeon (7 agents; load average 7.5-16, so wall times are several times an idle
machine's), streets data, 20,000 batched queries, 2 FAISS threads:

       places   kind auto?  build s  B/place  queries/s  q/s (CPU) R@1 agree  params
       250000  exact            1.2      512        357       2137    1.0000  {}                         load 7.5
       250000    ivf   yes     65.5      524       8196      41093    1.0000  {nlist 2048, breadth 4}    load 7.5
       250000   hnsw           94.5      784       3336          -    0.9955  {M 32, efC 64, breadth 128} load 16
      1000000  exact            5.9      512         80          -    1.0000  {}                         load 16
      1000000    ivf   yes    495.8      522       1773          -    1.0000  {nlist 4096, breadth 4}    load 16
      1000000   hnsw          303.0      784        408          -    0.9925  {M 32, efC 64, breadth 1024} load 9

Again later, IVF alone (`--sizes 250000 --kinds ivf`), load average 11.5-13.3:

       250000    ivf   yes    104.2      524       6694      55262    1.0000  {nlist 2048, breadth 4}

And with exact search beside it (`--sizes 250000 --kinds exact ivf`), load average 9.9 falling to 8.5 (still
four times the cores: no quiet moment came):

       250000  exact            0.6      512        198       1023    1.0000  {}
       250000    ivf   yes     60.5      524       8298      34750    1.0000  {nlist 2048, breadth 4}

('-': that run predates the CPU-time column.) At 250,000 places IVF meets the 0.99 agreement target
(1.0000) and the 10,000 q/s target by CPU time (41,000 q/s on 2 cores' worth of CPU), not by wall time on
this loaded machine (8,200 q/s).
"""
import argparse, os, time
import numpy as np
import faiss
from radar_unsup_pr.index import build_index, route_embeddings, index_kind, APPROX_MIN

def queries(emb, n, noise, seed=1):
    rng = np.random.default_rng(seed)
    q = emb[rng.integers(0, len(emb), n)] + rng.normal(size=(n, emb.shape[1])).astype(np.float32) * (noise / np.sqrt(emb.shape[1]))
    return q / np.linalg.norm(q, axis=1, keepdims=True)

def timed(f):   # (result, wall seconds, CPU seconds of all threads)
    t0, c0 = time.perf_counter(), time.process_time()
    r = f()
    return r, time.perf_counter() - t0, time.process_time() - c0

def one(kind, emb, q, ref_d, ref_i, n_exact):
    ix, t_build, _ = timed(lambda: build_index(emb, kind))
    ix.search(q[:100], 1)                                   # warm
    (i, d), t, cpu = timed(lambda: ix.search(q if kind != 'exact' else q[:n_exact], 1))
    n_q = len(q) if kind != 'exact' else n_exact
    agree = np.mean((i[:n_exact, 0] == ref_i) | (d[:n_exact, 0] <= ref_d + 1e-6))
    mem = faiss.serialize_index(ix.index).nbytes / len(emb)
    threads = faiss.omp_get_max_threads()
    return dict(kind=kind, build=t_build, bytes=mem, qps=n_q / t, qps_cpu=n_q * threads / cpu, agree=agree,
                params=ix.params)

def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--sizes', type=int, nargs='+', default=[250_000, 1_000_000])
    ap.add_argument('--kinds', nargs='+', default=['exact', 'ivf', 'hnsw'])
    ap.add_argument('--random', action='store_true', help='i.i.d. Gaussian embeddings instead of streets')
    ap.add_argument('--threads', type=int, default=2)
    ap.add_argument('--queries', type=int, default=20_000)
    ap.add_argument('--noise', type=float, default=0.1, help='query noise (fraction of unit length)')
    a = ap.parse_args()
    faiss.omp_set_num_threads(a.threads)
    print(f"{os.cpu_count()} cores, {a.threads} FAISS threads, load average {os.getloadavg()[0]:.1f} at the start "
          f"(wall times suffer when it exceeds the cores); data: {'random' if a.random else 'streets'}, "
          f"{a.queries} batched queries, noise {a.noise}", flush=True)
    print(f"{'places':>9} {'kind':>6} {'auto?':>5} {'build s':>8} {'B/place':>8} {'queries/s':>10} {'q/s (CPU)':>10} {'R@1 agree':>9}  params")
    for n in a.sizes:
        rng = np.random.default_rng(0)
        emb = (l2 := lambda x: x / np.linalg.norm(x, axis=1, keepdims=True))(rng.normal(size=(n, 128)).astype(np.float32)) \
            if a.random else route_embeddings(n, 128)
        q = queries(emb, a.queries, a.noise)
        n_exact = 2000
        ref_d, ref_i = faiss.knn(q[:n_exact], emb, 1)
        for kind in a.kinds:
            r = one(kind, emb, q, ref_d[:, 0], ref_i[:, 0], n_exact)
            auto = 'yes' if index_kind(n) == kind else ''
            print(f"{n:>9} {kind:>6} {auto:>5} {r['build']:>8.1f} {r['bytes']:>8.0f} {r['qps']:>10.0f} {r['qps_cpu']:>10.0f} {r['agree']:>9.4f}  {r['params']}",
                  flush=True)
    print(f"load average {os.getloadavg()[0]:.1f} at the end; 'auto' is exact below {APPROX_MIN} places, ivf above")

if __name__ == '__main__': main()
