"""rupr_evaluate end to end on tiny synthetic forays, and the bad inputs of its command line."""
import json, subprocess, sys
from pathlib import Path
import numpy as np
import pytest
import torch

from radar_unsup_pr.radar import load_scan, save_scan, spin
from radar_unsup_pr.testing import write_toy_foray
from radar_unsup_pr.forays import Foray
from radar_unsup_pr.poses import INS_COLUMNS
from radar_unsup_pr.embed import load_embeddings
from radar_unsup_pr.cache import ImageGeometry
from radar_unsup_pr.model import build_encoder, encoder_checkpoint
from radar_unsup_pr.evaluate import main

N = 24  # scans per toy foray: 1 m apart (4 m/s at 4 Hz)
SMALL = ['--cart-width', '64', '--cart-resolution', '1', '--radius', '3', '--pos-radius', '3', '--neg-radius', '6', '--quiet']


def write_ins(path, timestamps, xy):
    rows = [','.join(INS_COLUMNS)]
    for t, (x, y) in zip(timestamps, xy):
        v = dict(timestamp=t, ins_status='INS_SOLUTION_GOOD', northing=x, easting=y, utm_zone='30U')
        rows.append(','.join(str(v.get(c, 0)) for c in INS_COLUMNS))
    (Path(path)/'gps').mkdir(exist_ok=True)
    (Path(path)/'gps'/'ins.csv').write_text('\n'.join(rows) + '\n')


@pytest.fixture(scope='module')
def forays(tmp_path_factory):
    root = tmp_path_factory.mktemp('forays')
    mp = Foray(write_toy_foray(root/'map', n=N, n_bins=500))
    write_ins(mp.path, mp.timestamps, np.stack([np.arange(N) * 1.0, np.zeros(N)], 1))
    qp = Foray(write_toy_foray(root/'query', n=N, n_bins=500, t0=1_548_000_000_000_000))
    for i in range(N):                      # the same street, sensor a quarter turn round
        s = load_scan(qp.scan_path(i)); s.power = spin(s.power, np.pi / 2); save_scan(qp.scan_path(i), s)
    write_ins(qp.path, qp.timestamps, np.stack([np.arange(N) * 1.0, np.zeros(N)], 1))
    far = Foray(write_toy_foray(root/'far', n=N, n_bins=500, seed=3, t0=1_549_000_000_000_000))
    write_ins(far.path, far.timestamps, np.stack([np.arange(N) * 1.0 + 5000, np.zeros(N)], 1))  # 5 km away
    return dict(map=mp, query=qp, far=far, cache=root/'cache')


@pytest.fixture(scope='module')
def checkpoint(tmp_path_factory):
    "A checkpoint in radar_unsup_pr.model's format (an untrained, narrow encoder: the file format is what is tested)."
    run = tmp_path_factory.mktemp('run')
    torch.manual_seed(0)
    torch.save(encoder_checkpoint(build_encoder(channel_div=16), ImageGeometry(64, 1.0)), run/'checkpoint.pt')
    return run


def cli(argv):
    "Run rupr_evaluate in-process; its results as written to metrics.json."
    assert main(argv) is None          # console scripts exit with main()'s value: it must be None
    out = Path(argv[argv.index('--out') + 1])
    return json.loads((out/'metrics.json').read_text())


def args(f, out, *extra):
    return ['--map', str(f['map'].path), '--query', str(f['query'].path), '--out', str(out), '--cache-dir', str(f['cache']), *SMALL, *extra]


def test_cli_baseline_subprocess(forays, tmp_path):
    out = tmp_path/'sc'
    r = subprocess.run([sys.executable, '-m', 'radar_unsup_pr.evaluate', *args(forays, out, '--baseline', 'scan_context')],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    for name in ('metrics.json', 'metrics.md', 'matrices.png', 'matrices.pdf', 'pr_curve.png', 'pr_curve.pdf',
                 'recall_at_n.png', 'recall_at_n.pdf'):
        assert (out/name).is_file(), name
    res = json.loads((out/'metrics.json').read_text())
    assert res['recall_at_n']['1'] == 1.0                  # Scan Context undoes the spin
    assert set(res['recall_at_precision']) == {'0.95', '0.98', '0.99'}
    assert 0 < res['f_scores']['F1'] <= 1
    assert '| Recall@1 (3 m) | 100.00 % |' in (out/'metrics.md').read_text()
    assert 'Recall@1' in r.stdout


def test_console_script_exit_code(forays, tmp_path):
    exe = Path(sys.executable).with_name('rupr_evaluate')
    if not exe.is_file(): pytest.skip('rupr_evaluate is not installed in this environment')
    r = subprocess.run([str(exe), *args(forays, tmp_path/'rk', '--baseline', 'ring_key', '--no-figures')], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    r = subprocess.run([str(exe), *args(forays, tmp_path/'rk', '--baseline', 'sift')], capture_output=True, text=True, timeout=300)
    assert r.returncode == 2 and "unknown baseline 'sift'" in r.stderr


def test_cli_checkpoint_reuses_embeddings(forays, checkpoint, tmp_path):
    out = tmp_path/'ck'
    res = cli(args(forays, out, '--checkpoint', str(checkpoint)))
    emb = out/'embeddings'/'map.npz'
    e = load_embeddings(emb)
    assert e.emb.shape == (N, 128) and e.checkpoint == str(checkpoint) and e.foray == 'map'
    np.testing.assert_allclose(e.xy[:, 0], np.arange(N))
    before = emb.stat().st_mtime_ns
    assert cli(args(forays, out, '--checkpoint', str(checkpoint))) == res
    assert emb.stat().st_mtime_ns == before                 # read back, not recomputed
    for n in range(1, 26): assert 0 <= res['recall_at_n'][str(n)] <= 1


def test_cli_trunk_features_and_whitening(forays, checkpoint, tmp_path):
    out = tmp_path/'rep'
    res = cli(args(forays, out, '--checkpoint', str(checkpoint), '--features', 'trunk', '--whiten', '8', '--no-figures'))
    e = load_embeddings(out/'embeddings'/'trunk'/'map.npz')
    assert e.emb.shape == (N, 512 // 16)                   # the trunk's pooled features, saved apart from the head's
    assert not (out/'embeddings'/'map.npz').exists()
    assert res['evaluated'].endswith('(trunk features) (whitened to 8)')
    for n in range(1, 26): assert 0 <= res['recall_at_n'][str(n)] <= 1


def test_cli_loop_closure_default_exclusion(forays, tmp_path):
    out = tmp_path/'lc'
    a = ['--map', str(forays['map'].path), '--query', str(forays['map'].path), '--out', str(out), '--cache-dir', str(forays['cache']),
         *SMALL, '--baseline', 'ring_key', '--no-figures']
    res = cli(a + ['--exclude-s', '0.5'])
    assert res['exclude_s'] == 0.5 and res['n_localisable'] == N
    assert not (out/'matrices.png').exists()
    res = cli(a)                                            # same foray: 30 s excluded by default, longer than the drive
    assert res['exclude_s'] == 30.0 and res['recall_at_n']['1'] is None


def test_cli_query_never_within_radius_warns(forays, tmp_path, capsys):
    a = ['--map', str(forays['map'].path), '--query', str(forays['far'].path), '--out', str(tmp_path/'far'),
         '--cache-dir', str(forays['cache']), *SMALL, '--baseline', 'ring_key']
    res = cli(a)
    err = capsys.readouterr().err
    assert 'warning' in err and 'undefined' in err
    assert res['recall_at_n']['1'] is None and res['recall_at_precision']['0.95'] is None and res['f_scores']['F1'] is None
    assert res['n_left_out'] == N
    assert 'undefined' in (tmp_path/'far'/'metrics.md').read_text()
    assert json.loads((tmp_path/'far'/'metrics.json').read_text())['recall_at_n']['1'] is None   # null, never 0


@pytest.mark.parametrize('extra,msg', [
    (['--baseline', 'sift'], "unknown baseline 'sift'"),
    (['--baseline', 'raw', '--radius', '0'], 'radius must be a positive'),
    (['--baseline', 'raw', '--radius', '-3'], 'radius must be a positive'),
    (['--baseline', 'raw', '--neg-radius', '2'], 'neg_radius (2.0) must be >= pos_radius (3.0)'),
    (['--baseline', 'vgg19_imagenet'], 'needs a local torchvision VGG-19 weights file'),
    (['--checkpoint', '/nonexistent/run'], 'no such checkpoint'),
    ([], 'give --checkpoint or --baseline'),
    (['--baseline', 'raw', '--features', 'trunk'], '--features is for checkpoints, not baselines'),
    (['--baseline', 'raw', '--features', 'neck'], '--features must be one of head, trunk'),
    (['--baseline', 'raw', '--whiten', '0'], '--whiten must be an integer >= 1'),
])
def test_cli_bad_input(forays, tmp_path, capsys, extra, msg):
    with pytest.raises(SystemExit) as ex: main(args(forays, tmp_path/'bad', *extra))
    assert ex.value.code == 2
    assert msg in capsys.readouterr().err


def test_cli_missing_foray(forays, tmp_path, capsys):
    with pytest.raises(SystemExit):
        main(['--map', str(tmp_path/'nowhere'), '--query', str(forays['query'].path), '--out', str(tmp_path/'x'), '--baseline', 'raw'])
    assert 'nowhere: no such foray folder' in capsys.readouterr().err


# The metrics' bad inputs (lengths, NaN, an empty database, radii, no query within the radius) are tested
# once, for every metric, in nbs/15_metrics.ipynb ("The same bad inputs refused by every metric").


def test_cli_real_scans(tmp_path):
    "The 8 real Oxford scans (with their GPS) through the whole pipeline, against themselves."
    from radar_unsup_pr.core import shared_data
    root = shared_data(Path(__file__).parent)
    sample = None if root is None else root/'oxford-sample'/'2019-01-10-14-36-48-radar-oxford-10k-partial'
    if sample is None or not sample.is_dir(): pytest.skip('no shared data (../shared/data)')
    out = tmp_path/'real'
    res = cli(['--map', str(sample), '--query', str(sample), '--out', str(out), '--cache-dir', str(tmp_path/'cache'),
               '--baseline', 'scan_context', '--exclude-s', '0', '--quiet'])
    assert res['n_queries'] == 8 and res['n_database'] == 8
    assert res['recall_at_n']['1'] == 1.0           # with nothing excluded, every scan finds itself
    assert (out/'matrices.png').is_file()
