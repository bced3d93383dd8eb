"""rupr_localise --bag end to end: a toy query written by rosbags as a ROS 1 and a ROS 2 bag, and its bad input."""
import csv, subprocess, sys
import numpy as np
import pytest
import torch

from radar_unsup_pr.testing import write_toy_foray, write_toy_ins
from radar_unsup_pr.cache import ImageGeometry
from radar_unsup_pr.model import build_encoder, encoder_checkpoint
from radar_unsup_pr.forays import Foray
from radar_unsup_pr.bags import write_bag
from radar_unsup_pr.localise import TRACK_COLUMNS

N = 40


@pytest.fixture(scope='module')
def world(tmp_path_factory):
    root = tmp_path_factory.mktemp('bags')
    mp = Foray(write_toy_foray(root/'map', n=N, n_bins=800))
    write_toy_ins(mp.path, mp.timestamps, np.c_[np.arange(N) * 1.0, np.zeros(N)])  # 4 m/s at 4 Hz
    mp = Foray(root/'map')                        # read again, with its positions
    rng, t0 = np.random.default_rng(1), 1_548_000_000_000_000
    query = []
    for i in range(N // 2):                       # the map's street at twice the speed, re-noised
        s = mp[2 * i]
        s.power = np.clip(s.power + rng.integers(-30, 30, s.power.shape), 0, 255).astype(np.uint8)
        s.timestamps = s.timestamps - s.time + t0 + i * 250_000
        query.append(s)
    bags = {1: write_bag(root/'query.bag', query, '/radar/polar', ros=1, layout='oxford', delay_us=20_000),
            2: write_bag(root/'query_ros2', query, '/radar/polar', ros=2, layout='oxford', delay_us=20_000)}
    run = root/'run'
    run.mkdir()
    torch.manual_seed(0)
    torch.save(encoder_checkpoint(build_encoder(channel_div=16), ImageGeometry(64, 1.0)), run/'checkpoint.pt')
    from radar_unsup_pr.database import PlaceDatabase
    from radar_unsup_pr.embed import EmbedRun
    PlaceDatabase.from_checkpoint(run/'checkpoint.pt', mp, out=root/'db',
                                  run=EmbedRun(device='cpu', cache_dir=root/'cache', progress=False))
    return dict(db=root/'db', bags=bags, t0=t0, root=root)


def cli(*argv):
    return subprocess.run([sys.executable, '-m', 'radar_unsup_pr.localise', *map(str, argv)], capture_output=True,
                          text=True, timeout=600)


@pytest.mark.parametrize('ros', [1, 2])
def test_bag_streams_fixes(world, tmp_path, ros):
    out = tmp_path/'track.csv'
    r = cli('--map', world['db'], '--bag', world['bags'][ros], '--topic', '/radar/polar', '--seq', 3, '--out', out)
    assert r.returncode == 0, r.stderr
    with open(out, newline='') as f: rows = list(csv.DictReader(f))
    assert len(rows) == N // 2 and tuple(rows[0]) == TRACK_COLUMNS
    t = [int(x['timestamp']) for x in rows]
    assert t == [world['t0'] + i * 250_000 for i in range(N // 2)]       # header stamps, not the bag's times
    places = np.array([int(x['place']) for x in rows])
    assert np.median(np.abs(places - 2 * np.arange(N // 2))) <= 2        # the street at twice the speed
    lines = r.stdout.strip().splitlines()
    assert len(lines) == N // 2 + 1 and lines[0].startswith('t=0.00 s: place ') and lines[5].startswith('t=1.25 s')
    assert lines[-1].startswith(f'{N // 2} scans localised') and out.with_suffix('.png').is_file()


@pytest.mark.parametrize('case, message', [
    ('missing topic', "no topic '/Navtech/Polar'; its topics: /radar/polar (sensor_msgs/msg/Image)"),
    ('missing bag', 'nowhere.bag: no such bag'),
    ('query and bag', 'give --query (the foray to localise) or --bag'),
    ('wrong preset', 'does not match the sensor'),
])
def test_bad_bag(world, tmp_path, case, message):
    base = ['--map', world['db'], '--out', tmp_path/'t.csv', '--quiet']
    argv = {'missing topic': ['--bag', world['bags'][2]],
            'missing bag': ['--bag', tmp_path/'nowhere.bag'],
            'query and bag': ['--bag', world['bags'][1], '--query', world['root']/'map'],
            'wrong preset': ['--bag', world['bags'][1], '--topic', '/radar/polar', '--sensor', 'radiate']}[case]
    r = cli(*base, *argv)
    assert r.returncode == 2, (r.returncode, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('rupr_localise: error: ') and message in lines[0], r.stderr
