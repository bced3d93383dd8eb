"""Where invariance pays: Recall@1 of reversed and same-direction queries against their lateral offset from the
nearest map scan (the conditions chapter's offsets), for trained runs and baselines on one map and query; and each
model's paired-bootstrap difference to a reference model (vTR2 by default) on the same queries, all and reversed,
with its verdict (holds / tie / fails by whether the 95 % interval excludes zero). Writes one JSON result file
(--result, atomically) that the scaling chapter reads.

    python bench/bench_invariance.py --map W/map --query W/query --model vTR2=RUNS/vTR2 --model shift4=OPT/shift4 \
        --model vTR2_turns2=RUNS/vTR2@turns=2 --baseline fft_radvlad --result nbs/results/invariance/demo.json

A model `NAME=RUN@turns=T` embeds with the run's weights pooled over T turns in eval mode (training does not use
`turns`: the same weights a run with --set turns=T would learn).
"""
import argparse, json, sys
from pathlib import Path
import numpy as np
from radar_unsup_pr.forays import Foray
from radar_unsup_pr.model import load_encoder
from radar_unsup_pr.evaluate import foray_embeddings
from radar_unsup_pr.embed import EmbedRun
from radar_unsup_pr.conditions import lateral_offsets
from radar_unsup_pr.uncertainty import Bootstrap, bootstrap_recall, paired_difference, verdict
from radar_unsup_pr.scaling import save_record
sys.path.insert(0, str(Path(__file__).parent))
from bench_scaling import pair_record

OFFSET_BINS = (0.0, 1.5, 3.0, 4.5, 6.0, np.inf)   # |lateral offset| bins (m)

def model_embeddings(spec, mp, qp, work, cache_dir, geometry):
    "(query, map) embeddings of `NAME=RUN[@turns=T]`, or of a baseline name on the images of `geometry`."
    if '=' not in spec:
        kw = dict(baseline=spec, folder=Path(work)/'baselines', map_foray=mp, geometry=geometry)
    else:
        name, run = spec.split('=', 1)
        run, _, turns = run.partition('@turns=')
        if turns:
            enc, g = load_encoder(run, 'cpu')
            enc.turns = int(turns)
            kw = dict(checkpoint=enc, geometry=g, folder=Path(work)/name)
        else: kw = dict(checkpoint=run, folder=Path(work)/name)
    run = EmbedRun(cache_dir=cache_dir, progress=False)
    return foray_embeddings(qp, run=run, **kw), foray_embeddings(mp, run=run, **kw)

def by_offset(h, off, mask, boot):
    "{bin: Recall@1 interval dict or None} of the queries of `mask` in each |offset| bin."
    out = {}
    for lo, hi in zip(OFFSET_BINS, OFFSET_BINS[1:]):
        m = mask & (np.abs(off) >= lo) & (np.abs(off) < hi) & ~np.isnan(h)
        out[f"{lo:g}-{hi:g} m"] = bootstrap_recall(h[m], boot).as_dict() if m.any() else None
    return out

def run_settings(spec, ref_spec):
    "The training settings of a run that differ from the reference run's (its eval-mode turns too), or None."
    if '=' not in spec: return None
    read = lambda sp: json.loads((Path(sp.split('=', 1)[1].partition('@')[0])/'config.json').read_text())['config']
    a, b = read(spec), read(ref_spec)
    out = {k: v for k, v in a.items() if k not in ('data', 'cache_dir', 'threads', 'device') and b.get(k) != v}
    turns = spec.partition('@turns=')[2]
    return out | (dict(turns=int(turns)) if turns else {})

def iv_text(d): return '' if d is None else f"{100 * d['estimate']:.1f} [{100 * d['lo']:.1f}, {100 * d['hi']:.1f}]"

if __name__ == '__main__':
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--map', required=True); ap.add_argument('--query', required=True)
    ap.add_argument('--model', action='append', default=[], metavar='NAME=RUN[@turns=T]')
    ap.add_argument('--baseline', action='append', default=[])
    ap.add_argument('--reference', default='vTR2', help="the model every other is compared with")
    ap.add_argument('--geometry-from', default=None, help="a run whose images the baselines use (default: the reference's)")
    ap.add_argument('--work', default='/tmp/invariance'); ap.add_argument('--cache-dir', default=None)
    ap.add_argument('--result', default=None, help="the JSON result file to write")
    args = ap.parse_args()
    mp, qp, boot = Foray(args.map), Foray(args.query), Bootstrap()
    runs = dict(m.split('=', 1) for m in args.model)
    geometry = load_encoder(args.geometry_from or runs[args.reference].partition('@')[0], 'cpu')[1]
    recs, specs = {}, {s.split('=', 1)[0]: s for s in args.model + args.baseline}
    for spec in args.model + args.baseline:
        q, db = model_embeddings(spec, mp, qp, args.work, args.cache_dir, geometry)
        recs[spec.split('=', 1)[0]] = pair_record(q, db, qp, mp)
        recs[spec.split('=', 1)[0]]['offset'] = [float(v) for v in lateral_offsets(q.xy, db.xy, mp.headings[db.index])[0]]
    ref = recs[args.reference]
    H = {k: np.array([np.nan if v is None else v for v in r['hits']], float) for k, r in recs.items()}
    same, off = np.array(ref['same']), np.array(ref['offset'])
    out = dict(kind='invariance', map=mp.name, query=qp.name, reference=args.reference, command=' '.join(sys.argv),
               offset_bins=[f"{lo:g}-{hi:g} m" for lo, hi in zip(OFFSET_BINS, OFFSET_BINS[1:])], models={})
    print(f"{'model':16s} {'all':>19s} {'same':>19s} {'reversed':>19s}   all - ref [95 %] / reversed - ref [95 %]")
    for k, h in H.items():
        m = dict(recall={p: bootstrap_recall(h[msk], boot).as_dict() for p, msk in
                         (('all', np.ones_like(same)), ('same', same), ('reversed', ~same))},
                 by_offset=dict(same=by_offset(h, off, same, boot), reversed=by_offset(h, off, ~same, boot)))
        m['settings'] = run_settings(specs[k], specs[args.reference])
        if k != args.reference:
            for p, msk in (('all', np.ones_like(same)), ('reversed', ~same)):
                iv = paired_difference(h[msk], H[args.reference][msk], boot)
                m[f'difference_{p}'] = dict(iv.as_dict(), verdict=verdict(iv))
        out['models'][k] = m
        d = ' / '.join(f"{iv_text(m[f'difference_{p}'])} {m[f'difference_{p}']['verdict']}" for p in ('all', 'reversed')
                       if f'difference_{p}' in m)
        print(f"{k:16s} {iv_text(m['recall']['all']):>19s} {iv_text(m['recall']['same']):>19s} "
              f"{iv_text(m['recall']['reversed']):>19s}   {d}")
    print(f"\nRecall@1 by |lateral offset| (m), {args.reference}'s queries: "
          f"same {np.median(np.abs(off[same])):.2f} m median, reversed {np.median(np.abs(off[~same])):.2f} m")
    for part in ('same', 'reversed'):
        print(f"{part:9s} " + ' | '.join(out['offset_bins']))
        for k, m in out['models'].items():
            print(f"  {k:14s} " + ' | '.join(iv_text(v) or '-' for v in m['by_offset'][part].values()))
    if args.result:
        out['queries'] = dict(same=[bool(v) for v in same], offset=ref['offset'], hits={k: r['hits'] for k, r in recs.items()})
        save_record(Path(args.result).parent, Path(args.result).stem, out)
