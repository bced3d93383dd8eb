"`rupr_train` end to end on tiny toy forays: torchrun with 2 gloo ranks, a foray too short, bad names, resume."
import json, os, subprocess, sys
from pathlib import Path
import pytest
from radar_unsup_pr.cache import ImageGeometry
from radar_unsup_pr.testing import write_toy_foray
from radar_unsup_pr.model import load_encoder, read_checkpoint

ROOT = Path(__file__).resolve().parents[1]
TINY = dict(cart_width=32, cart_resolution=2.0, channel_div=8, batch_size=4, threads=1, log_every=2,
            prefetch=2)


@pytest.fixture(scope='module')
def data(tmp_path_factory):
    d = tmp_path_factory.mktemp('forays')
    for k in range(2): write_toy_foray(d/f'toy{k}', n=48, seed=k, n_bins=800)
    return d




def run_cli(*args, torchrun=False, env=None):
    torchrun_cmd = [str(Path(sys.executable).parent/'torchrun'), '--standalone', '--nproc_per_node', '2']
    cmd = (torchrun_cmd + ['-m', 'radar_unsup_pr.train']
           if torchrun else [sys.executable, '-m', 'radar_unsup_pr.train'])
    e = os.environ | {'OMP_NUM_THREADS': '1', 'PYTHONPATH': str(ROOT)} | (env or {})
    return subprocess.run(cmd + [str(a) for a in args], capture_output=True, text=True, timeout=300, env=e,
                          cwd=ROOT)


def test_torchrun_two_gloo_ranks(data, tmp_path):
    sets = sum((['--set', f'{k}={v}'] for k, v in (TINY | dict(cache_dir=tmp_path/'cache')).items()), [])
    r = run_cli(data, '--variant', 'vTR2', '--out', tmp_path/'ddp', '--steps', '4', '--no-progress', *sets,
                torchrun=True)
    assert r.returncode == 0, r.stdout + r.stderr
    info = json.loads((tmp_path/'ddp'/'config.json').read_text())['run']
    assert info['world_size'] == 2
    assert (tmp_path/'ddp'/'DONE').exists()
    rows = (tmp_path/'ddp'/'metrics.csv').read_text().splitlines()
    assert rows[0].startswith('epoch') and len(rows) == 1 + 1 + 2      # step 0, then log_every=2, 4 steps; rank 0 only
    health = [r.split(',')[-4:] for r in rows[1:]]
    assert all(v for v in health[0]) and all(v for v in health[-1]) and not any(health[1])  # start and end only
    model, geometry = load_encoder(tmp_path/'ddp', 'cpu')
    assert read_checkpoint(tmp_path/'ddp')['config']['variant'] == 'vTR2'
    assert geometry == ImageGeometry(32, 2.0) and model.channel_div == 8
    assert not any(k.startswith('module.') for k in model.state_dict())
    assert r.stdout.count('rupr_train: finished') == 1                   # only rank 0 reports


def test_short_foray(tmp_path):
    write_toy_foray(tmp_path/'short'/'s', n=20)                           # 4.75 s < 6 s
    r = run_cli(tmp_path/'short', '--variant', 'vTR2', '--out', tmp_path/'cli',
                '--set', f'cache_dir={tmp_path/"cache"}', '--no-progress')
    assert r.returncode == 2 and 'needs scans 6 s apart' in r.stderr and 'Traceback' not in r.stderr


@pytest.mark.parametrize('args,msg', [(['--variant', 'vX'], "unknown variant 'vX'"),
                                      (['--profile', 'fast'], "unknown profile 'fast'"),
                                      (['--set', 'speed=3'], "unknown training setting 'speed'")])
def test_cli_bad_names(data, tmp_path, args, msg):
    r = run_cli(data, '--out', tmp_path/'run', *args)
    assert r.returncode == 2 and msg in r.stderr and 'Traceback' not in r.stderr, r.stderr


def test_cli_trains_and_reports(data, tmp_path):
    sets = sum((['--set', f'{k}={v}'] for k, v in (TINY | dict(cache_dir=tmp_path/'cache')).items()), [])
    args = ('--variant', 'vR', '--profile', 'quick', '--out', tmp_path/'run', '--steps', '2', '--no-progress',
            *sets)
    r = run_cli(data, *args)
    assert r.returncode == 0, r.stderr
    assert 'finished: 2 steps' in r.stdout
    r = run_cli(data, *args, '--resume')
    assert r.returncode == 0 and 'already finished' in r.stdout, r.stdout + r.stderr
