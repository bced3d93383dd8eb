"""Scans per second for reading and projecting real scans (the benchmark of the radar chapter).

Compares the dataset SDK's per-call conversion (`testing.sdk_radar_polar_to_cartesian`, as published:
it rebuilds its grid and converts the whole scan on every call) with `CartesianProjector` (grid built once).
Then writing: `save_scan`'s PNG encoding (`radar.PNG_FLAGS`) against OpenCV's default, CPU ms and kB a scan.
"""
import time, sys
import numpy as np, cv2
from radar_unsup_pr.core import shared_data
from radar_unsup_pr.radar import load_scan, polar_to_cartesian, CartesianProjector, PNG_FLAGS
from radar_unsup_pr.testing import sdk_radar_polar_to_cartesian

def rate(fn, n, reps):
    "Calls of `fn` (each handling `n` scans) per second: the best of 3 runs of `reps` calls."
    fn()
    best = np.inf
    for _ in range(3):
        t = time.perf_counter()
        for _ in range(reps): fn()
        best = min(best, time.perf_counter() - t)
    return n * reps / best

def main():
    data = shared_data()
    if data is None:
        print("skip: ../shared/data is absent")
        return
    files = sorted((data/'oxford-sample').glob('*/radar/*.png'))
    scans = [load_scan(f) for f in files]
    s = scans[0]
    fft = s.power.astype(np.float32) / 255
    proj = CartesianProjector(s.azimuths, s.resolution)
    batch = np.stack([x.power for x in scans if x.power.shape == s.power.shape])
    rows = [("load_scan (PNG decode + parse)", rate(lambda: [load_scan(f) for f in files], len(files), 3)),
            ("SDK radar_polar_to_cartesian, per call (float scan)",
             rate(lambda: sdk_radar_polar_to_cartesian(s.azimuths, fft, s.resolution, 0.5, 256), 1, 30)),
            ("polar_to_cartesian, per call (uint8 scan)",
             rate(lambda: polar_to_cartesian(s.azimuths, s.power, s.resolution), 1, 30)),
            ("CartesianProjector, single scan", rate(lambda: proj(s.power), 1, 200)),
            (f"CartesianProjector, batch of {len(batch)}", rate(lambda: proj(batch), len(batch), 30))]
    sdk = rows[1][1]
    title = f'operation (real scans, 256 x 256 at 0.5 m/px, OpenCV threads: {cv2.getNumThreads()})'
    print(f"{title:66s} {'scans/s':>10s} {'vs SDK':>8s}")
    for name, r in rows: print(f"{name:66s} {r:10.1f} {r / sdk:7.1f}x")

def png_rows(files):
    "(encoding, CPU ms to encode a scan, kB a scan) for OpenCV's default PNG and `save_scan`'s; each checked lossless."
    imgs = [cv2.imread(str(f), cv2.IMREAD_UNCHANGED) for f in files]
    rows = []
    for name, flags in [("OpenCV default (level 1, adaptive filter, LZ77)", [cv2.IMWRITE_PNG_COMPRESSION, 1]),
                        ("save_scan (level 1, SUB filter, Huffman only)", [cv2.IMWRITE_PNG_COMPRESSION, 1, *PNG_FLAGS])]:
        bufs = [cv2.imencode('.png', im, flags)[1] for im in imgs]
        for im, b in zip(imgs, bufs):
            if not np.array_equal(cv2.imdecode(b, cv2.IMREAD_UNCHANGED), im): raise SystemExit(f"{name}: not lossless")
        t = time.process_time()
        for _ in range(3):
            for im in imgs: cv2.imencode('.png', im, flags)
        rows.append((name, (time.process_time() - t) / 3 / len(imgs) * 1e3, np.mean([len(b) for b in bufs]) / 1e3))
    return rows

def png_main():
    data = shared_data()
    if data is None: return
    files = sorted((data/'oxford-sample').glob('*/radar/*.png'))
    print(f"{'PNG writing (real scans, one thread)':52s} {'CPU ms/scan':>12s} {'kB/scan':>9s}")
    for name, ms, kb in png_rows(files): print(f"{name:52s} {ms:12.1f} {kb:9.0f}")

if __name__ == '__main__':
    default = cv2.getNumThreads()
    for n in (1, default):      # one thread, then OpenCV's default (every core)
        cv2.setNumThreads(n)
        main()
        print()
    cv2.setNumThreads(1)
    png_main()
