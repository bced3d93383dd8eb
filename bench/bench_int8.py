"""Integer inference on one CPU thread, batch 1: the paper's encoder (VGG-19 at 256 px) in float32 PyTorch, float32
ONNX Runtime and int8 ONNX Runtime, measured in one run, with the search of a 10,000-place map; then int8 against
float32 embeddings (cosine) on every real Oxford scan in ../shared/data and on synthetic scans, for a trained run
and for the untrained paper-profile run; and Recall@1 of the trained run's int8 export against its float32 self.

    python bench/bench_int8.py WORLD TRAINED_RUN    # WORLD: a folder with map/, query/, train-00/ (the default world)

Latency is the best of 3 (wall clock and this process's CPU time): on a shared machine the CPU time is the
steadier figure. The int8 files are calibrated on 32 scans of the world's train-00 foray (a foray neither map
nor query).

Measured results, and what they say against the 4 Hz and cosine 0.99 targets: the export chapter (13a).
"""
import sys, tempfile, time
from pathlib import Path
import numpy as np, torch
from radar_unsup_pr.core import shared_data
from radar_unsup_pr.forays import Foray
from radar_unsup_pr.radar import load_scan
from radar_unsup_pr.model import load_encoder
from radar_unsup_pr.embed import scan_images, embed_foray
from radar_unsup_pr.export import random_run, export_run, export_int8, ExportedEncoder, embedding_cosines
from radar_unsup_pr.localise import place_summary

def best_of(fn, reps=3):
    fn()
    wall, cpu = np.inf, np.inf
    for _ in range(reps):
        w, c = time.perf_counter(), time.process_time()
        fn()
        wall, cpu = min(wall, time.perf_counter() - w), min(cpu, time.process_time() - c)
    return 1e3 * wall, 1e3 * cpu

def latency(run, f32, i8):
    model, g = load_encoder(run, 'cpu')
    x = np.random.default_rng(0).random((1, 1, g.cart_width, g.cart_width), np.float32)
    db = np.random.default_rng(1).normal(size=(10_000, 128)).astype(np.float32)
    search = lambda e: int(np.argmax(db @ e[0]))
    rows = {}
    with torch.inference_mode():
        rows['PyTorch float32'] = best_of(lambda: model(torch.from_numpy(x)).numpy())
    for name, f in (('ONNX Runtime float32', f32), ('ONNX Runtime int8', i8)):
        enc = ExportedEncoder(f)
        rows[name] = best_of(lambda: enc(x))
        rows[name + ' + search (10,000 places)'] = best_of(lambda: search(enc(x)))
    return rows

def scans_of(world):
    data = shared_data()
    real = [] if data is None else [load_scan(p, sensor='oxford') for p in sorted((data/'oxford-sample').glob('*/radar/*.png'))]
    q = Foray(Path(world)/'query')
    return real, [q[i] for i in range(0, len(q), 50)]

def cosines(run, f32, i8, scans):
    if not scans: return 'no scans'
    model, g = load_encoder(run, 'cpu')
    x = scan_images(scans, g).numpy()
    c = embedding_cosines(ExportedEncoder(i8)(x), ExportedEncoder(f32)(x))
    return f"min {c.min():.4f}, mean {c.mean():.4f} over {len(c)}"

def recall(f32, i8, world, cache):
    out = {}
    for name, f in (('float32', f32), ('int8', i8)):
        q, m = (embed_foray(f, Foray(Path(world)/n), cache_dir=cache, progress=False) for n in ('query', 'map'))
        out[name] = place_summary(q.emb, m.emb, q.xy, m.xy)['recall_at_1']
    return out

def main(world, trained):
    torch.set_num_threads(1)
    tmp = Path(tempfile.mkdtemp())
    cal = Foray(Path(world)/'train-00')
    paper = random_run(tmp/'paper', 'paper')
    files = {}
    for name, run in (('paper (untrained, VGG-19, 256 px)', paper), ('trained quick run', Path(trained))):
        t = time.perf_counter()
        files[name] = (run, export_run(run, tmp/f'{len(files)}.onnx'), export_int8(run, tmp/f'{len(files)}i8.onnx', cal))
        print(f"{name}: exported and quantized in {time.perf_counter() - t:.0f} s", flush=True)
    print('\n| paper encoder, batch 1, one thread | wall ms | CPU ms |\n|---|---:|---:|')
    for k, (w, c) in latency(*files['paper (untrained, VGG-19, 256 px)']).items(): print(f"| {k} | {w:.1f} | {c:.1f} |")
    real, synth = scans_of(world)
    print('\n| run | int8 vs float32 cosine, real Oxford scans | synthetic scans (every 50th query scan) |\n|---|---|---|')
    for name, fs in files.items(): print(f"| {name} | {cosines(*fs, real)} | {cosines(*fs, synth)} |", flush=True)
    r = recall(*files['trained quick run'][1:], world, tmp/'cache')
    print(f"\ntrained quick run, Recall@1 (25 m): float32 {100 * r['float32']:.2f} %, int8 {100 * r['int8']:.2f} %")
    print(f"\ntorch {torch.__version__}, one thread; {sys.platform}")

if __name__ == '__main__': main(*sys.argv[1:3])
