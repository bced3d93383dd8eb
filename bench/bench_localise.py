"""Latency of the online localiser per scan, on ONE CPU core: the image (resampling and Cartesian projection),
the embedding (also under bfloat16 autocast, `bf16=True`), the search (distances to every map place) and the sequence update, against the radar's 4 Hz
(250 ms a scan): wall time per stage, and CPU time per update, which is what one
idle core would take on a busy machine. The quick encoder (64 px at 2 m, VGG-19 / 4) and the paper's (256 px at 0.5 m, VGG-19), both
untrained (latency does not depend on the weights), maps of 10,000 and 250,000 places of 128-d, K = 1 and 10.
Scans: toy scans of the CTS350-X's geometry (400 azimuths x 3768 bins of 0.0432 m).

    python bench/bench_localise.py [--places 10000 250000] [--seq 1 10] [--scans 20]

Measured on a shared 2-core Xeon (load average 4.4), 1 thread, median ms per scan over 10 updates:

          encoder   places   K     image embedding    search  sequence    total   CPU ms  4 Hz?
      quick 64 px    10000   1       1.8       4.7       0.8       0.3      7.5      7.6    yes
      quick 64 px    10000  10       1.7       4.7       0.9       1.1      8.4      8.5    yes
      quick 64 px   250000   1       2.1       5.5      17.9       1.1     27.2     27.2    yes
      quick 64 px   250000  10       1.9       5.7      19.0      15.9     40.3     40.4    yes
     paper 256 px    10000   1       2.8     456.4       1.3       0.4    461.0    448.2     NO
     paper 256 px    10000  10       2.5     425.1       1.3       1.2    429.9    403.4     NO
     paper 256 px   250000   1       2.9     410.9      19.5       1.3    432.1    422.4     NO
     paper 256 px   250000  10       2.7     414.8      18.3      14.1    450.1    426.3     NO
       paper bf16    10000   1       3.1     248.4       1.1       0.5    253.3    244.9    yes
       paper bf16    10000  10       2.9     213.3       1.1       1.2    218.4    216.1    yes
       paper bf16   250000   1       2.7     216.8      17.8       1.4    239.2    235.3    yes
       paper bf16   250000  10       2.6     207.9      18.1      14.9    245.6    244.6    yes

The paper's VGG-19 at 256 px does not keep up at 4 Hz on one core in float32 (~2.3 Hz); under bfloat16
autocast it does, narrowly here. A separate measurement of the bf16 forward pass alone (same machine,
other load) took 95 ms CPU; CPU time on a shared core still grows when the sibling hyperthread is busy.

Since then a sequence on a map of 'auto'-approximate size scores exact windows only at the approximate index's
CANDIDATES nearest places to its newest scan. Again at 250,000 places, K = 10 (`--places 250000 --seq 10
--scans 10`, load average 8.6 falling to 5.1; this run's CPU has no bfloat16 arithmetic, so bf16 is emulated):

          encoder   places   K     image embedding    search  sequence    total   CPU ms  4 Hz?
      quick 64 px   250000  10       7.2       9.2       0.4       6.8     23.1     13.4    yes
     paper 256 px   250000  10       5.7     911.6       0.5       7.0    922.2    626.1     NO
       paper bf16   250000  10       4.4    8248.0       0.5       6.3   8258.9   5593.9     NO

The search and sequence stages at 250,000 places take 7 ms together instead of 34.
"""
import argparse, os, tempfile, time
from pathlib import Path
import numpy as np
import torch
import faiss
from radar_unsup_pr.testing import write_toy_foray
from radar_unsup_pr.cache import ImageGeometry
from radar_unsup_pr.database import PlaceDatabase
from radar_unsup_pr.forays import Foray
from radar_unsup_pr.index import route_embeddings
from radar_unsup_pr.localise import Localiser
from radar_unsup_pr.model import build_encoder

ENCODERS = {'quick 64 px': (ImageGeometry(64, 2.0), 4, False),     # (images, VGG channel divisor, bf16)
            'paper 256 px': (ImageGeometry(256, 0.5), 1, False),
            'paper bf16': (ImageGeometry(256, 0.5), 1, True)}
STAGES = ('image', 'embedding', 'search', 'sequence')

def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--places', type=int, nargs='+', default=[10_000, 250_000])
    ap.add_argument('--seq', type=int, nargs='+', default=[1, 10])
    ap.add_argument('--scans', type=int, default=20, help='timed updates per case (after 3 warm-up updates)')
    a = ap.parse_args()
    torch.set_num_threads(1)
    faiss.omp_set_num_threads(1)
    scans = list(Foray(write_toy_foray(Path(tempfile.mkdtemp())/'toy', n=8, n_bins=3768)))
    print(f"1 thread (torch, FAISS); {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at the start "
          f"(wall times suffer when it exceeds the cores); median wall ms per stage and scan over {a.scans} updates, "
          f"and the CPU time of a whole update (what one idle core would need; 4 Hz: < 250 ms)", flush=True)
    print(f"{'encoder':>13} {'places':>8} {'K':>3} " + ' '.join(f'{s:>9}' for s in STAGES) + f" {'total':>8} {'CPU ms':>8} {'4 Hz?':>6}")
    for name, (geometry, channel_div, bf16) in ENCODERS.items():
        torch.manual_seed(0)
        model = build_encoder(channel_div=channel_div).eval()
        for m in a.places:
            db = PlaceDatabase(route_embeddings(m, 128), np.arange(m, dtype=np.int64), np.zeros((m, 2)))
            for K in a.seq:
                loc = Localiser(db, model, seq_len=K, geometry=geometry, bf16=bf16)
                times, cpu = [], []
                for i in range(3 + a.scans):
                    c0 = time.process_time()
                    loc.update(scans[i % len(scans)])
                    if i < 3: continue
                    times.append([loc.timing[s] for s in STAGES])
                    cpu.append(time.process_time() - c0)
                med = np.median(np.array(times), 0) * 1e3
                tot, c = np.median(np.array(times).sum(1)) * 1e3, np.median(cpu) * 1e3
                print(f"{name:>13} {m:>8} {K:>3} " + ' '.join(f'{v:>9.1f}' for v in med) + f" {tot:>8.1f} {c:>8.1f} "
                      f"{'yes' if c < 250 else 'NO':>6}", flush=True)
    print(f"load average {os.getloadavg()[0]:.1f} at the end")

if __name__ == '__main__': main()
