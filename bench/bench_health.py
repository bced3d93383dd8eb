"""Embedding health of a reproduction's map embeddings (no labels needed): effective rank and mean pairwise
cosine of every learned variant's map embeddings, and for reference of every baseline's map descriptors,
read from `rupr_reproduce`'s `embeddings/` folder.
Usage: python bench/bench_health.py [RESULTS] [--csv FILE]   (RESULTS: the `--out` folder of rupr_reproduce,
default runs/demo, the folder of `make demo`)"""
import argparse, csv, sys
from pathlib import Path
import numpy as np
from radar_unsup_pr.loss import effective_rank, mean_cosine
from radar_unsup_pr.sampling import VARIANTS

def health_row(model, kind, path):
    "One model's row: scans, dimension, effective rank and mean cosine of its map embeddings in `path`."
    z = np.load(path)['emb']
    return dict(model=model, kind=kind, n=len(z), dim=z.shape[1], effective_rank=effective_rank(z),
                effective_rank_rv=effective_rank(z, squared=False), mean_cosine=mean_cosine(z))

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
        rows.append(health_row(v, 'variant', f))
    for f in sorted(a.results.glob('embeddings/*/map.*.npz')):                  # baselines: map.<name>.npz
        rows.append(health_row(f.parent.name, 'baseline', f))
    print(f"map embeddings of {a.results} (targets: effective rank >= 32, mean cosine <= 0.3; the rank of the "
          "variance spectrum, and beside it Roy and Vetterli's of the plain singular values)")
    print("| model | kind | scans | dim | effective rank | (Roy-Vetterli) | mean cosine |\n|---|---|---|---|---|---|---|")
    for r in rows: print(f"| {r['model']} | {r['kind']} | {r['n']} | {r['dim']} | {r['effective_rank']:.1f} | "
                         f"{r['effective_rank_rv']:.1f} | {r['mean_cosine']:.3f} |")
    if a.csv:
        with open(a.csv, 'w', newline='') as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)

if __name__ == '__main__': main()
