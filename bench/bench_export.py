"""CPU latency of the encoder in PyTorch, ONNX Runtime and TorchScript (the benchmark of the export chapter).

One image (batch 1, a robot's online query) and a batch of 16, on one CPU thread for every runtime, at the two
profiles' geometries: 64 px (quick: VGG-19 at a quarter of its channels) and 256 px (paper: the full VGG-19).
Untrained weights: latency does not depend on them. Best of 3 repetitions, milliseconds per call.
"""
import sys, tempfile, time
from pathlib import Path
import numpy as np, torch
from radar_unsup_pr.model import load_encoder
from radar_unsup_pr.export import random_run, export_run, ExportedEncoder

def latency(fn, reps):
    fn()
    best = np.inf
    for _ in range(3):
        t = time.perf_counter()
        for _ in range(reps): fn()
        best = min(best, (time.perf_counter() - t) / reps)
    return best * 1e3

def bench(profile, tmp, batches, reps):
    run = random_run(tmp/profile, profile)
    model, g = load_encoder(run, 'cpu')
    runtimes = {'PyTorch (eager)': lambda x: model(torch.from_numpy(x)).numpy(),
                'ONNX Runtime': ExportedEncoder(export_run(run, tmp/f'{profile}.onnx', 'onnx')),
                'TorchScript': ExportedEncoder(export_run(run, tmp/f'{profile}.pt', 'torchscript'))}
    rows = []
    for n in batches:
        x = np.random.default_rng(0).random((n, 1, g.cart_width, g.cart_width), np.float32)
        with torch.inference_mode(): ms = {k: latency(lambda: f(x), reps[n]) for k, f in runtimes.items()}
        rows.append((f"{g.cart_width} px ({profile}, VGG-19/{model.channel_div}), batch {n}", ms))
    return rows

def main():
    torch.set_num_threads(1)
    with tempfile.TemporaryDirectory() as d:
        rows = bench('quick', Path(d), (1, 16), {1: 20, 16: 3}) + bench('paper', Path(d), (1, 16), {1: 3, 16: 1})
    names = list(rows[0][1])
    print(f"| images | {' | '.join(n + ' (ms)' for n in names)} | ONNX / PyTorch | TorchScript / PyTorch |")
    print('|---|' + '---:|' * (len(names) + 2))
    for label, ms in rows:
        base = ms['PyTorch (eager)']
        print(f"| {label} | {' | '.join(f'{ms[n]:.1f}' for n in names)} | {ms['ONNX Runtime'] / base:.2f} | "
              f"{ms['TorchScript'] / base:.2f} |")
    print(f"\ntorch {torch.__version__}, one thread; {sys.platform}")

if __name__ == '__main__': main()
