"""rupr_localise end to end on toy forays (a map, a query at twice its speed, loop closure), and its bad input."""
import csv, subprocess, sys
from pathlib import Path
import numpy as np
import pytest
import torch

from radar_unsup_pr.testing import write_toy_foray
from radar_unsup_pr.cache import ImageGeometry
from radar_unsup_pr.model import build_encoder, encoder_checkpoint
from radar_unsup_pr.forays import Foray
from radar_unsup_pr.poses import INS_COLUMNS
from radar_unsup_pr.radar import save_scan
from radar_unsup_pr.database import PlaceDatabase
from radar_unsup_pr.embed import EmbedRun
from radar_unsup_pr.localise import TRACK_COLUMNS

N = 40


def write_ins(path, timestamps, xy):
    vals = lambda t, x, y: dict(timestamp=t, ins_status='INS_SOLUTION_GOOD', northing=x, easting=y, utm_zone='30U')
    rows = [','.join(str(vals(t, x, y).get(c, 0)) for c in INS_COLUMNS) for t, (x, y) in zip(timestamps, xy)]
    (Path(path)/'gps').mkdir(exist_ok=True)
    (Path(path)/'gps'/'ins.csv').write_text('\n'.join([','.join(INS_COLUMNS)] + rows) + '\n')


@pytest.fixture(scope='module')
def world(tmp_path_factory):
    root = tmp_path_factory.mktemp('loc')
    mp = Foray(write_toy_foray(root/'map', n=N, n_bins=800))
    write_ins(mp.path, mp.timestamps, np.stack([np.arange(N) * 1.0, np.zeros(N)], 1))
    qp = Foray(write_toy_foray(root/'query', n=N // 2, n_bins=800, t0=1_548_000_000_000_000))
    rng = np.random.default_rng(1)
    for i in range(N // 2):                       # the map's street at twice the speed, re-noised
        s = mp[2 * i]
        s.power = np.clip(s.power + rng.integers(-30, 30, s.power.shape), 0, 255).astype(np.uint8)
        s.timestamps = s.timestamps - s.time + int(qp.timestamps[i])
        save_scan(qp.scan_path(i), s)
    write_ins(qp.path, qp.timestamps, np.stack([np.arange(N // 2) * 2.0, np.full(N // 2, 0.5)], 1))
    short = Foray(write_toy_foray(root/'short', n=4, n_bins=300))   # a sensor of 13 m range
    write_ins(short.path, short.timestamps, np.zeros((4, 2)))
    run = root/'run'
    run.mkdir()
    torch.manual_seed(0)
    torch.save(encoder_checkpoint(build_encoder(channel_div=16), ImageGeometry(64, 1.0)), run/'checkpoint.pt')
    return dict(map=mp.path, query=qp.path, short=short.path, run=run, cache=root/'cache', root=root)


def cli(*argv):
    return subprocess.run([sys.executable, '-m', 'radar_unsup_pr.localise', *map(str, argv)], capture_output=True,
                          text=True, timeout=600)


def read(path):
    with open(path, newline='') as f: return list(csv.DictReader(f))


def test_map_foray_with_sequences(world, tmp_path):
    out = tmp_path/'track.csv'
    r = cli('--map', world['map'], '--query', world['query'], '--checkpoint', world['run'], '--seq', 3, '--out', out,
            '--cache_dir', world['cache'], '--quiet')
    assert r.returncode == 0, r.stderr
    rows = read(out)
    assert len(rows) == N // 2 and tuple(rows[0]) == TRACK_COLUMNS
    err = np.array([float(x['error_m']) for x in rows])
    assert np.isfinite(err).all() and np.median(err) < 5          # the street is 40 m; neighbours are 1 m apart
    assert all(0 <= int(x['place']) < N for x in rows) and out.with_suffix('.png').is_file()
    assert 'scans localised; median error' in r.stdout


def test_turned_sequences(world, tmp_path):
    "--turned: each scan embedded also turned half a revolution; the query follows the map's way, so fixes stay good."
    out = tmp_path/'turned.csv'
    r = cli('--map', world['map'], '--query', world['query'], '--checkpoint', world['run'], '--seq', 3, '--turned',
            '--out', out, '--cache_dir', world['cache'], '--quiet')
    assert r.returncode == 0, r.stderr
    rows = read(out)
    err = np.array([float(x['error_m']) for x in rows])
    assert len(rows) == N // 2 and np.isfinite(err).all() and np.median(err) < 5


def test_saved_database_names_its_encoder(world, tmp_path):
    PlaceDatabase.from_checkpoint(world['run']/'checkpoint.pt', Foray(world['map']), out=tmp_path/'db',
                                  run=EmbedRun(device='cpu', cache_dir=world['cache'], progress=False))
    r = cli('--map', tmp_path/'db', '--query', world['query'], '--out', tmp_path/'t.csv', '--quiet')
    assert r.returncode == 0, r.stderr
    assert len(read(tmp_path/'t.csv')) == N // 2


def test_loop_closure(world, tmp_path):
    r = cli('--loop_closure', '--query', world['map'], '--checkpoint', world['run'], '--seq', 2, '--exclude_s', 2,
            '--threshold', 10, '--out', tmp_path/'lc.csv', '--quiet')
    assert r.returncode == 0, r.stderr
    rows = read(tmp_path/'lc.csv')
    t = np.array([float(x['time_s']) for x in rows])
    assert all(int(x['place']) == -1 for x, s in zip(rows, t) if s < 2.2)     # a sequence of 2 needs 2 places 2 s old
    late = [x for x, s in zip(rows, t) if s >= 2.25]
    assert late and all(x['closure'] == '1' for x in late)                     # threshold 10: every fix closes
    assert all(float(x['place_timestamp']) <= float(x['timestamp']) - 2e6 for x in late)


def test_help_from_docments():
    r = cli('--help')
    assert r.returncode == 0 and 'scans per sequence' in r.stdout and '--loop_closure' in r.stdout


def bad_database(folder, emb):
    folder.mkdir()
    n = len(emb)
    np.savez(folder/'embeddings.npz', emb=emb, timestamps=np.arange(n, dtype=np.int64), xy=np.zeros((n, 2)),
             index=np.arange(n, dtype=np.int64), foray=np.array('map'), checkpoint=np.array(''))
    (folder/'database.json').write_text('{"foray": "map", "checkpoint": "", "n": %d, "dim": 4, "backend": "auto"}' % n)
    return folder


@pytest.mark.parametrize('case, message', [
    ('no map', 'give --map'),
    ('missing map', 'no such foray folder'),
    ('longer than the map', "a sequence of 41 scans is longer than the map's 40 places"),
    ('another sensor', "another sensor's geometry"),
    ('empty database', 'emb must be (N, D)'),
    ('NaN embeddings', 'contain NaN or inf'),
    ('turned loop closure', '--turned needs a --map'),
])
def test_bad_input(world, tmp_path, case, message):
    base = ['--query', world['query'], '--checkpoint', world['run'], '--out', tmp_path/'t.csv', '--cache_dir',
            world['cache'], '--quiet']
    argv = {'no map': lambda: base,
            'missing map': lambda: ['--map', tmp_path/'nowhere'] + base,
            'longer than the map': lambda: ['--map', world['map'], '--seq', N + 1] + base,
            'another sensor': lambda: ['--map', world['map'], '--query', world['short']] + base[2:],
            'empty database': lambda: ['--map', bad_database(tmp_path/'db', np.zeros((0,)))] + base,
            'NaN embeddings': lambda: ['--map', bad_database(tmp_path/'db', np.full((3, 4), np.nan))] + base,
            'turned loop closure': lambda: ['--loop_closure', '--turned'] + base}[case]()
    r = cli(*argv)
    assert r.returncode == 2, (r.returncode, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('rupr_localise: error: ') and message in lines[0], r.stderr
