"""The half turn, variant by variant: Recall@1 of each variant a reproduction trained, embedded as trained
(`turns=1`, the paper's embedding) and pooled over each scan and its half turn (`turns=2`) or its four quarter
turns (`turns=4`; the model chapter's `RadarEncoder`). The weights are the run's own: only the embedding differs.

    python bench/bench_turns.py [EXPERIMENT] [--label NAME] [--out nbs/results/turns.csv]

EXPERIMENT is an output folder of `rupr_reproduce` (its experiment.json, runs/ and the world it names), by default
`runs/demo`, the folder of `make demo`. Rows for the same label are replaced; the training chapter reads the CSV.
"""
import argparse, csv, json, sys
from pathlib import Path
from radar_unsup_pr.forays import Foray
from radar_unsup_pr.embed import embed_foray, load_model, EmbedRun
from radar_unsup_pr.reproduce import read_split, read_results
from bench_ablations import scores      # Recall@1 overall and by direction, and the map's health, as the ablations

ROOT = Path(__file__).resolve().parents[1]
COLS = ['label', 'world_seed', 'variant', 'turns', 'recall_at_1', 'recall_at_1_same', 'recall_at_1_reversed',
        'n_same', 'n_reversed', 'map_effective_rank', 'map_mean_cosine', 'best_baseline', 'best_baseline_recall_at_1']

def experiment_world(exp:Path, meta:dict) -> Path:
    "The world (data folder) that experiment folder `exp`, whose experiment.json holds `meta`, was run on."
    d = Path(meta['data'])
    for cand in (d, exp/d.name):                       # as run (relative to where it ran), or inside the folder
        if (cand/'split.json').is_file(): return cand
    sys.exit(f"{exp}: cannot find its world {d} (with split.json)")

def score(model, geometry, mf:Foray, qf:Foray, cache_dir) -> dict:
    "The scores of map against query, embedding both with `model` as it is (its turns included)."
    kw = dict(geometry=geometry, run=EmbedRun(cache_dir=cache_dir, progress=False), strict=True)
    return scores(embed_foray(model, qf, **kw), embed_foray(model, mf, **kw), qf, mf)

def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('experiment', nargs='?', default='runs/demo', help="a rupr_reproduce output folder")
    ap.add_argument('--label', help="its name in the table (default: world seed S)")
    ap.add_argument('--turns', type=int, nargs='+', default=[1, 2, 4])
    ap.add_argument('--out', default=str(ROOT/'nbs'/'results'/'turns.csv'))
    a = ap.parse_args(argv)
    exp = Path(a.experiment)
    if not (exp/'experiment.json').is_file():
        print(f"skipped: no {exp/'experiment.json'} (run `make demo` or rupr_reproduce --out {exp} first)")
        return 0
    meta = json.loads((exp/'experiment.json').read_text())
    world = experiment_world(exp, meta)
    split = read_split(world/'split.json', world)
    mf, qf = Foray(world/split.map), Foray(world/split.query)
    label = a.label or f"world seed {meta.get('world_seed', 0)}"
    results = read_results(exp/'results.csv')
    best = max((r for r in results if r['kind'] == 'baseline'), key=lambda r: r['Recall@1'])
    rows = []
    for v in meta['variants']:
        model, geometry, _ = load_model(exp/'runs'/v, 'cpu')
        for t in a.turns:
            model.turns = t
            rows.append(dict(label=label, world_seed=meta.get('world_seed', 0), variant=v, turns=t,
                             **score(model, geometry, mf, qf, exp/'cache'), best_baseline=best['model'],
                             best_baseline_recall_at_1=best['Recall@1']))
            r = rows[-1]
            print(f"{label} {v} turns={t}: R@1 {100 * r['recall_at_1']:.2f} same {100 * r['recall_at_1_same']:.2f} "
                  f"rev {100 * r['recall_at_1_reversed']:.2f}", flush=True)
    out = Path(a.out)
    old = [r for r in csv.DictReader(out.open())] if out.is_file() else []
    old = [r for r in old if r['label'] != label] + rows
    with out.open('w', newline='') as fh:
        w = csv.DictWriter(fh, COLS)
        w.writeheader()
        w.writerows(old)
    return 0

if __name__ == '__main__': sys.exit(main())
