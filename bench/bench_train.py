"""Training speed: images/s of the training step on the CPU for the quick and paper profiles, the data
pipeline's samples/s on its own (it must deliver >= 5x what training consumes), and, where CUDA is
present, the paper profile on the GPU with bf16 autocast (the encoder's convolutions are channels last
everywhere; the target is at least
2,000 images/s on an H100), plain and with batch norm (`bn`).

    .venv/bin/python bench/bench_train.py [--quick-steps 20] [--paper-steps 2] [--gpu-steps 30]
    .venv/bin/python bench/bench_train.py --gpu-only --csv nbs/results/train_gpu.csv    # the device check

Data: toy forays at the dataset's full scan size (400 azimuths x 3768 bins), written to a temp dir.
"""
import argparse, os, sys, tempfile, time
from pathlib import Path
import numpy as np
import torch
from radar_unsup_pr.testing import write_toy_foray
from radar_unsup_pr.train import make_config, build_caches, make_sampler, config_encoder
from radar_unsup_pr.sampling import load_batch
from radar_unsup_pr.loss import isif_loss


def pipeline_rate(sampler, caches, device, n_batches):
    "Samples (images) per second of sampler.batch + load_batch alone."
    n, t = 0, time.perf_counter()
    for k in range(n_batches):
        x = load_batch(caches, sampler.batch(0, k % sampler.steps_per_epoch), device)
        n += len(x)
    if device.type == 'cuda': torch.cuda.synchronize()
    return n / (time.perf_counter() - t)


def train_rate(cfg, sampler, caches, device, steps, amp):
    "Images per second of forward + loss + backward + Adam step, on batches prepared beforehand."
    torch.manual_seed(0)
    model = config_encoder(cfg).to(device)
    opt = torch.optim.Adam(model.parameters(), lr=cfg.lr)
    xs = [load_batch(caches, sampler.batch(0, k % sampler.steps_per_epoch), device) for k in range(min(steps + 1, 8))]
    def step(x):
        with torch.autocast('cuda', dtype=torch.bfloat16, enabled=amp): z = model(x)
        loss = isif_loss(z, cfg.temperature)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
    step(xs[0])                                                  # warm-up
    if device.type == 'cuda': torch.cuda.synchronize()
    n, t = 0, time.perf_counter()
    for k in range(steps):
        step(xs[(k + 1) % len(xs)])
        n += len(xs[0])
    if device.type == 'cuda': torch.cuda.synchronize()
    return n / (time.perf_counter() - t)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--quick-steps', type=int, default=20)
    ap.add_argument('--paper-steps', type=int, default=2)
    ap.add_argument('--paper-cpu-batch', type=int, default=2, help='instances per batch for the paper profile on the CPU')
    ap.add_argument('--gpu-steps', type=int, default=30)
    ap.add_argument('--gpu-batch', type=int, nargs='+', default=[12, 48], help='instances per batch on the GPU')
    ap.add_argument('--scans', type=int, default=60, help='scans per toy foray (3 forays)')
    ap.add_argument('--threads', type=int, default=None, help='torch CPU threads (default: all cores)')
    ap.add_argument('--gpu-only', action='store_true', help='skip the CPU rows (the device check)')
    ap.add_argument('--csv', default=None, help='also write the rows to this CSV')
    a = ap.parse_args(argv)
    torch.set_num_threads(a.threads or os.cpu_count())
    tmp = Path(tempfile.mkdtemp(prefix='bench_train_'))
    t = time.perf_counter()
    for k in range(3): write_toy_foray(tmp/'data'/f'toy{k}', n=a.scans, seed=k, n_bins=3768)
    print(f"# {3 * a.scans} toy scans of 400 x 3768 written in {time.perf_counter() - t:.1f} s; torch {torch.__version__}, "
          f"{torch.get_num_threads()} CPU threads, CUDA: {torch.cuda.get_device_name() if torch.cuda.is_available() else 'none'}")
    rows = []
    cpu = torch.device('cpu')
    cpu_rows = [] if a.gpu_only else [('quick', a.quick_steps, None), ('paper', a.paper_steps, a.paper_cpu_batch)]
    for profile, steps, batch in cpu_rows:
        over = dict(cache_dir=str(tmp/'cache'), device='cpu') | ({'batch_size': batch} if batch else {})
        cfg = make_config(tmp/'data', 'vTR2', profile, **over)
        t = time.perf_counter()
        forays, caches = build_caches(cfg, progress=False)
        t_cache = time.perf_counter() - t
        s = make_sampler(cfg, forays, caches)
        pipe = pipeline_rate(s, caches, cpu, 20)
        tr = train_rate(cfg, s, caches, cpu, steps, amp=False)
        rows.append((f"CPU {profile} ({cfg.geometry.cart_width}px, VGG-19/{cfg.channel_div}, vTR2 B={cfg.batch_size})", tr, pipe,
                     f"cache build {1e3 * t_cache / sum(map(len, caches)):.1f} ms/scan"))
    if torch.cuda.is_available():
        gpu = torch.device('cuda')
        for B, bn in [(B, bn) for bn in (False, True) for B in a.gpu_batch]:
            cfg = make_config(tmp/'data', 'vTR2', 'paper', cache_dir=str(tmp/'cache'), batch_size=B, bn=bn)
            forays, caches = build_caches(cfg, progress=False)
            s = make_sampler(cfg, forays, caches)
            torch.backends.cudnn.benchmark = True
            pipe = pipeline_rate(s, caches, gpu, 50)
            tr = train_rate(cfg, s, caches, gpu, a.gpu_steps, amp=True)
            net = 'VGG-19 bn' if bn else 'VGG-19'
            rows.append((f"GPU paper (256px, {net}, bf16, channels_last, vTR2 B={B}: {4 * B} img/step)", tr, pipe,
                         torch.cuda.get_device_name()))
    else:
        print("# no CUDA device: the GPU section (paper profile, bf16, channels_last) is skipped: unmeasured")
    if not rows: return 0
    w = max(len(r[0]) for r in rows)
    print(f"{'setting':<{w}}  {'train img/s':>11}  {'pipeline img/s':>14}  {'ratio':>6}  note")
    for name, tr, pipe, note in rows:
        print(f"{name:<{w}}  {tr:>11.1f}  {pipe:>14.0f}  {pipe / tr:>6.1f}  {note}")
    if a.csv:
        Path(a.csv).parent.mkdir(parents=True, exist_ok=True)
        Path(a.csv).write_text('setting,train_img_s,pipeline_img_s,note\n' + ''.join(
            f'"{n}",{tr:.1f},{pipe:.0f},"{note}"\n' for n, tr, pipe, note in rows))
    bad = [r[0] for r in rows if r[2] < 5 * r[1]]
    if bad:
        print(f"# FAIL: the pipeline delivers < 5x what training consumes for: {', '.join(bad)}")
        return 1
    print("# pipeline >= 5x training everywhere")
    return 0


if __name__ == '__main__': sys.exit(main())
