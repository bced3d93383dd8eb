"""Integer inference on one CPU thread, batch 1: the paper's encoder (VGG-19 at 256 px) in float32 PyTorch, float32
ONNX Runtime and int8 ONNX Runtime (8-bit weights, the default, and 7-bit, `reduce_range`), measured in one run,
with the search of a 10,000-place map; the one-core limit (what ONNX Runtime reaches on single large
convolutions in float32 and int8, in GFLOP/s, against the encoder's convolution GFLOP); then int8 against float32
embeddings (cosine) on every real Oxford scan in ../shared/data and on synthetic scans (every 25th query scan),
for a trained run and for the untrained paper-profile run, both quantizations; and Recall@1 of the trained run's
int8 export against its float32 self on the default benchmark.

    python bench/bench_int8.py WORLD TRAINED_RUN [OUT.json]  # WORLD: a folder with map/, query/, train-00/

Latency is the best of 6 (wall clock and this process's CPU time), the ways measured in turns so that a change of
load hits all alike: on a shared machine the CPU time is the steadier figure. The int8 files are calibrated on 32 scans of the world's train-00 foray (a foray neither map
nor query). OUT.json (default nbs/results/int8.json) holds the results; the export chapter (13a) shows them.
"""
import json, os, sys, tempfile, time
from pathlib import Path
import numpy as np, torch
from radar_unsup_pr.core import shared_data
from radar_unsup_pr.forays import Foray
from radar_unsup_pr.radar import load_scan
from radar_unsup_pr.model import load_encoder
from radar_unsup_pr.embed import scan_images, embed_foray, EmbedRun
from radar_unsup_pr.export import (random_run, export_run, export_int8, export_onnx, export_metadata, quantize_onnx,
                                   calibration_images, ExportedEncoder, embedding_cosines)
from radar_unsup_pr.localise import place_summary

def best_of(fn, reps=3):
    fn()
    wall, cpu = np.inf, np.inf
    for _ in range(reps):
        w, c = time.perf_counter(), time.process_time()
        fn()
        wall, cpu = min(wall, time.perf_counter() - w), min(cpu, time.process_time() - c)
    return 1e3 * wall, 1e3 * cpu

def latency(run, f32, i8s, reps=5):
    "Best wall and CPU ms of each way, measured in turns (one of each, `reps` times), so that load hits all alike."
    model, g = load_encoder(run, 'cpu')
    x = np.random.default_rng(0).random((1, 1, g.cart_width, g.cart_width), np.float32)
    db = np.random.default_rng(1).normal(size=(10_000, 128)).astype(np.float32)
    search = lambda e: int(np.argmax(db @ e[0]))
    def torch_f32():
        with torch.inference_mode(): return model(torch.from_numpy(x)).numpy()
    ways = {'PyTorch float32': torch_f32}
    for name, f in [('ONNX Runtime float32', f32)] + [(f'ONNX Runtime int8 ({k})', f) for k, f in i8s.items()]:
        enc = ExportedEncoder(f)
        ways[name] = lambda enc=enc: enc(x)
        ways[name + ' + search (10,000 places)'] = lambda enc=enc: search(enc(x))
    best = {k: (np.inf, np.inf) for k in ways}
    for _ in range(reps + 1):
        for k, fn in ways.items():
            w, c = best_of(fn, reps=1)
            best[k] = (min(best[k][0], w), min(best[k][1], c))
    return best

def conv_flops(run):
    "The encoder's convolution FLOP for one image (2 x multiply-adds)."
    model, g = load_encoder(run, 'cpu')
    ops = []
    hook = lambda m, i, o: ops.append(2 * m.in_channels * m.out_channels * m.kernel_size[0] * m.kernel_size[1]
                                      * o.shape[2] * o.shape[3] // m.groups)
    hs = [m.register_forward_hook(hook) for m in model.modules() if isinstance(m, torch.nn.Conv2d)]
    with torch.no_grad(): model(torch.zeros(1, 1, g.cart_width, g.cart_width))
    for h in hs: h.remove()
    return float(sum(ops))

def one_conv(path, cin, cout, hw):
    "A float32 ONNX file of one 3 x 3 convolution; its FLOP."
    import onnx
    from onnx import helper, TensorProto, numpy_helper
    rng = np.random.default_rng(0)
    w = numpy_helper.from_array((rng.normal(size=(cout, cin, 3, 3)) * 0.05).astype(np.float32), 'w')
    b = numpy_helper.from_array(np.zeros(cout, np.float32), 'b')
    node = helper.make_node('Conv', ['images', 'w', 'b'], ['y'], pads=[1, 1, 1, 1])
    g = helper.make_graph([node], 'conv', [helper.make_tensor_value_info('images', TensorProto.FLOAT, [1, cin, hw, hw])],
                          [helper.make_tensor_value_info('y', TensorProto.FLOAT, [1, cout, hw, hw])], [w, b])
    onnx.save(helper.make_model(g, opset_imports=[helper.make_opsetid('', 17)]), path)
    return 2.0 * cin * cout * 9 * hw * hw

def peak(tmp):
    "GFLOP/s (CPU time) that ONNX Runtime reaches on one thread on single large convolutions, float32 and int8."
    import onnxruntime as ort
    rows = []
    for cin, cout, hw in ((256, 256, 64), (64, 64, 128), (512, 512, 32)):
        flops = one_conv(str(tmp/'conv.onnx'), cin, cout, hw)
        x = np.abs(np.random.default_rng(1).normal(size=(1, cin, hw, hw))).astype(np.float32)
        quantize_onnx(tmp/'conv.onnx', tmp/'conv8.onnx', x, {})
        so = ort.SessionOptions()
        so.intra_op_num_threads = so.inter_op_num_threads = 1
        row = dict(layer=f'{cin} -> {cout} channels, 3 x 3, {hw} x {hw} px', gflop=flops / 1e9)
        for kind, f in (('float32', 'conv.onnx'), ('int8', 'conv8.onnx')):
            s = ort.InferenceSession(str(tmp/f), so, providers=['CPUExecutionProvider'])
            _, cpu = best_of(lambda: s.run(None, {'images': x}))
            row[kind] = flops / (cpu / 1e3) / 1e9
        rows.append(row)
    return rows

def scans_of(world):
    data = shared_data()
    real = [] if data is None else [load_scan(p, sensor='oxford') for p in sorted((data/'oxford-sample').glob('*/radar/*.png'))]
    q = Foray(Path(world)/'query')
    return real, [q[i] for i in range(0, len(q), 25)]

def cosines(run, f32, i8, scans):
    "(min, mean, n) cosine of int8 to float32 embeddings of the scans."
    if not scans: return None
    model, g = load_encoder(run, 'cpu')
    x = scan_images(scans, g).numpy()
    c = embedding_cosines(ExportedEncoder(i8)(x), ExportedEncoder(f32)(x))
    return [float(c.min()), float(c.mean()), len(c)]

def recall(f32, i8, world, cache):
    out = {}
    for name, f in (('float32', f32), ('int8', i8)):
        run = EmbedRun(cache_dir=cache, progress=False)
        q, m = (embed_foray(f, Foray(Path(world)/n), run=run) for n in ('query', 'map'))
        out[name] = place_summary(q.emb, m.emb, q.xy, m.xy)['recall_at_1']
    return out

def exports(run, tmp, cal):
    "float32, int8 (8-bit weights: `export_int8` as `rupr_export --int8` makes it) and int8 with 7-bit weights."
    model, g = load_encoder(run, 'cpu')
    f32 = export_run(run, tmp/'f32.onnx')
    i8 = export_int8(run, tmp/'i8.onnx', cal, min_cosine=0.0)       # fidelity measured here, not refused
    meta = dict(export_metadata(g, model.dim, str(run)), precision='int8')
    i7 = quantize_onnx(export_onnx(model, tmp/'f32b.onnx', meta), tmp/'i7.onnx', calibration_images(cal, g, 32), meta,
                       reduce_range=True)
    return f32, {'8-bit weights': i8, '7-bit weights': i7}

def markdown(res):
    "The results as Markdown tables."
    L = ['| paper encoder (VGG-19, 256 px), batch 1, one thread | wall ms | CPU ms |', '|---|---:|---:|']
    L += [f'| {k} | {w:.0f} | {c:.0f} |' for k, (w, c) in res['latency'].items()]
    L += ['', f"The one-core limit: ONNX Runtime on single convolutions (GFLOP/s by CPU time), against the paper "
          f"encoder's {res['encoder_gflop']:.1f} GFLOP of convolutions a scan:", '',
          '| convolution | GFLOP | float32 GFLOP/s | int8 GFLOP/s | encoder at that rate, float32 / int8 (ms) |',
          '|---|---:|---:|---:|---:|']
    L += [f"| {r['layer']} | {r['gflop']:.2f} | {r['float32']:.0f} | {r['int8']:.0f} | "
          f"{1e3 * res['encoder_gflop'] / r['float32']:.0f} / {1e3 * res['encoder_gflop'] / r['int8']:.0f} |" for r in res['peak']]
    L += ['', '| run | int8 | cosine to float32, real Oxford scans (min / mean, n) | synthetic scans (min / mean, n) |',
          '|---|---|---|---|']
    fmt = lambda c: 'no scans' if c is None else f'{c[0]:.4f} / {c[1]:.4f}, {c[2]}'
    for run, d in res['fidelity'].items():
        L += [f'| {run} | {k} | {fmt(v["real"])} | {fmt(v["synthetic"])} |' for k, v in d.items()]
    r = res['recall']
    L += ['', f"Trained run, Recall@1 (25 m) on the default benchmark: float32 {100 * r['float32']:.2f} %, "
          f"int8 (8-bit weights) {100 * r['int8']:.2f} %."]
    return '\n'.join(L) + '\n'

def main(world, trained, out='nbs/results/int8.json'):
    torch.set_num_threads(1)
    tmp, load0 = Path(tempfile.mkdtemp()), os.getloadavg()[0]
    cal = Foray(Path(world)/'train-00')
    runs = {'paper (untrained, VGG-19, 256 px)': random_run(tmp/'paper', 'paper'), 'trained quick run': Path(trained)}
    files = {}
    for k, (name, run) in enumerate(runs.items()):
        (tmp/str(k)).mkdir()
        files[name] = exports(run, tmp/str(k), cal)
    paper = runs['paper (untrained, VGG-19, 256 px)']
    res = dict(latency=latency(paper, *files['paper (untrained, VGG-19, 256 px)']), encoder_gflop=conv_flops(paper) / 1e9,
               peak=peak(tmp))
    real, synth = scans_of(world)
    res['fidelity'] = {name: {k: dict(real=cosines(runs[name], f32, f, real), synthetic=cosines(runs[name], f32, f, synth))
                              for k, f in i8s.items()} for name, (f32, i8s) in files.items()}
    f32, i8s = files['trained quick run']
    res['recall'] = recall(f32, i8s['8-bit weights'], world, tmp/'cache')
    res['what'] = (f"bench/bench_int8.py {time.strftime('%Y-%m-%d')}: one thread, batch 1; torch {torch.__version__}; "
                   f"{os.cpu_count()} cores, load average {load0:.1f} at the start and {os.getloadavg()[0]:.1f} at the end")
    res['markdown'] = markdown(res)
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    Path(out).write_text(json.dumps(res, indent=1))
    print(res['what'])
    print(res['markdown'])

if __name__ == '__main__': main(*sys.argv[1:4])
