"""Embedding health of a reproduction's map embeddings (no labels needed): effective rank and mean pairwise
cosine of every learned variant's map embeddings, read from `rupr_reproduce`'s `embeddings/` folder.
Usage: python bench/bench_health.py [RESULTS] [--csv FILE]   (RESULTS: the `--out` folder of rupr_reproduce,
default runs/demo, the folder of `make demo`)"""
import argparse, csv, sys
from pathlib import Path
import numpy as np
from radar_unsup_pr.loss import effective_rank, mean_cosine
from radar_unsup_pr.sampling import VARIANTS

def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('results', type=Path, nargs='?', default=Path('runs/demo'))
    p.add_argument('--csv', type=Path)
    a = p.parse_args()
    if not (a.results / 'embeddings').is_dir():
        print(f"skipped: no {a.results / 'embeddings'} (run `make demo` or rupr_reproduce --out {a.results} first)")
        return
    rows = []
    for v in VARIANTS:
        f = a.results / 'embeddings' / v / 'map.npz'
        if not f.is_file(): sys.exit(f"{f}: no map embeddings (run rupr_reproduce --out {a.results} first)")
        z = np.load(f)['emb']
        rows.append(dict(model=v, n=len(z), dim=z.shape[1], effective_rank=effective_rank(z), mean_cosine=mean_cosine(z)))
    print(f"map embeddings of {a.results} (targets: effective rank >= 32, mean cosine <= 0.3)")
    print("| model | scans | dim | effective rank | mean cosine |\n|---|---|---|---|---|")
    for r in rows: print(f"| {r['model']} | {r['n']} | {r['dim']} | {r['effective_rank']:.1f} | {r['mean_cosine']:.3f} |")
    if a.csv:
        with open(a.csv, 'w', newline='') as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)

if __name__ == '__main__': main()
