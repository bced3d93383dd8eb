"""Reliability on the training side: run folders that are not ours, bad settings, a cache that cannot be written,
resumed metrics, and a simulation killed mid-way. Every failure is one line and exit 2."""
import json, os, signal, subprocess, sys, time
from pathlib import Path
import pytest
import radar_unsup_pr
from radar_unsup_pr.testing import write_toy_foray

# the code the command lines run: this package's, or $RUPR_TEST_CODE's (to run them against another checkout)
CODE = Path(os.environ.get('RUPR_TEST_CODE') or Path(radar_unsup_pr.__file__).resolve().parents[1])
DIV = 'channel_div' if 'channel_div' in (CODE/'radar_unsup_pr'/'train.py').read_text() else 'width'   # old name
TINY = dict(cart_width=32, cart_resolution=2.0, channel_div=8, batch_size=4, threads=1, log_every=2, prefetch=0)


@pytest.fixture(scope='module')
def data(tmp_path_factory):
    d = tmp_path_factory.mktemp('forays')
    for k in range(2): write_toy_foray(d/f'toy{k}', n=48, seed=k, n_bins=800)
    return d


def cli(module, *args):
    "Run `python -m radar_unsup_pr.<module> ARGS`: (exit status, stdout, stderr)."
    env = os.environ | {'OMP_NUM_THREADS': '1', 'PYTHONPATH': str(CODE)}
    r = subprocess.run([sys.executable, '-m', f'radar_unsup_pr.{module}', *map(str, args)], capture_output=True,
                       text=True, timeout=300, env=env, cwd=CODE)
    return r.returncode, r.stdout, r.stderr


def sets(tmp_path, **kw):
    "`--set` flags of the tiny settings (and `kw`)."
    kw = TINY | dict(cache_dir=tmp_path/'cache') | kw
    return sum((['--set', f"{DIV if k == 'channel_div' else k}={v}"] for k, v in kw.items()), [])


def refused(rc, err, *parts):
    "Exit status 2 and one line `rupr_x: error: ...` holding every part."
    lines = err.strip().splitlines()
    assert rc == 2 and len(lines) == 1 and ': error: ' in lines[0], (rc, err)
    for p in parts: assert p in lines[0], (p, err)


# --- a folder of other files is not a run folder
def test_train_refuses_foreign_folder(data, tmp_path):
    out = tmp_path/'mine'
    out.mkdir()
    (out/'notes.txt').write_text('keep me')
    (out/'config.json').write_text('{"mine": 1}')
    (out/'DONE').write_text('my own DONE')
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    rc, _, err = cli('train', data, '--variant', 'vT', '--out', out, '--steps', '2', '--no-progress',
                     *sets(tmp_path))
    refused(rc, err, str(out), 'not a run folder')
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


def test_resume_refuses_foreign_metrics_header(data, tmp_path):
    out = tmp_path/'run'
    rc, _, err = cli('train', data, '--variant', 'vT', '--out', out, '--steps', '2', '--no-progress', *sets(tmp_path))
    assert rc == 0, err
    (out/'metrics.csv').write_text('when,what\n1,2\n')
    rc, _, err = cli('train', data, '--variant', 'vT', '--out', out, '--steps', '4', '--resume', '--no-progress',
                     *sets(tmp_path))
    refused(rc, err, 'metrics.csv', 'when,what')
    assert (out/'metrics.csv').read_text() == 'when,what\n1,2\n'


# --- --out a file or unwritable, the cache folder unwritable
def test_out_is_a_file(data, tmp_path):
    (tmp_path/'f').write_text('x')
    rc, _, err = cli('train', data, '--out', tmp_path/'f', '--steps', '2', '--no-progress', *sets(tmp_path))
    refused(rc, err, str(tmp_path/'f'), 'not a folder')
    assert (tmp_path/'f').read_text() == 'x'


def test_out_unwritable(data, tmp_path):
    (tmp_path/'f').write_text('x')
    rc, _, err = cli('train', data, '--out', tmp_path/'f'/'run', '--steps', '2', '--no-progress',
                     *sets(tmp_path))
    refused(rc, err, str(tmp_path/'f'/'run'), 'cannot be written')


def test_cache_folder_unwritable(data, tmp_path):
    (tmp_path/'f').write_text('x')
    out = tmp_path/'run'
    rc, _, err = cli('train', data, '--out', out, '--steps', '2', '--no-progress',
                     *sets(tmp_path, cache_dir=tmp_path/'f'/'cache'))
    refused(rc, err, str(tmp_path/'f'/'cache'), 'cache folder cannot be written')
    assert not out.exists()                                   # nothing that looks like a run


# --- every setting is checked before anything is written
@pytest.mark.parametrize('flags,part', [
    (['--set', 'lr=-1'], 'lr=-1.0'), (['--set', 'lr=nan'], 'lr=nan'),
    (['--set', 'temperature=0'], 'temperature=0.0'),
    (['--set', 'log_every=0'], 'log_every=0'), (['--set', 'threads=-1'], 'threads=-1'),
    (['--set', 'n_azimuths=0'], 'n_azimuths=0'), (['--set', 'device=tpu'], "device='tpu'"),
    (['--set', 'head_bn=maybe'], 'head_bn=maybe'), (['--set', 'positive_offset=0'], 'positive_offset=0.0'),
    (['--set', 'negative_offset=1'], 'negative_offset=1.0'),
    (['--epochs', '0'], 'epochs=0'), (['--epochs', '-1'], 'epochs=-1'),
    (['--steps', '0'], 'steps=0'), (['--steps', '-5'], 'steps=-5')])
def test_bad_settings_refused(data, tmp_path, flags, part):
    out = tmp_path/'run'
    rc, _, err = cli('train', data, '--variant', 'vTR2', '--out', out, '--no-progress', *sets(tmp_path),
                     *flags)
    refused(rc, err, part)
    assert not out.exists() and not (tmp_path/'cache').exists()


# --- every scan corrupt
def test_every_scan_corrupt_says_so(tmp_path):
    f = write_toy_foray(tmp_path/'bad', n=6, n_bins=300)
    for p in (f/'radar').iterdir(): p.write_bytes(b'nothing')
    rc, _, err = cli('train', f, '--variant', 'vT', '--out', tmp_path/'run', '--steps', '2', '--no-progress',
                     *sets(tmp_path))
    refused(rc, err, 'bad: every one of its 6 scans is corrupt')
    assert not (tmp_path/'run').exists()


# --- rupr_simulate
@pytest.mark.parametrize('n', ['0', '-1'])
def test_simulate_max_scans(tmp_path, n):
    from radar_unsup_pr.poses import ODOMETRY_COLUMNS
    traj = tmp_path/'odo.csv'                                 # a valid, very short trajectory
    traj.write_text(','.join(ODOMETRY_COLUMNS) + '\n3,2,1,0,0,0,0,0.5,3,2\n2,1,1,0,0,0,0,0,2,1\n')
    rc, _, err = cli('simulate', tmp_path/'out', '--trajectory', traj, '--max-scans', n, '--no-progress')
    refused(rc, err, f'--max-scans must be >= 1, got {n}')
    assert not (tmp_path/'out').exists()


def _children(pid:int) -> list:
    p = Path(f'/proc/{pid}/task/{pid}/children')
    return [int(c) for c in p.read_text().split()] if p.exists() else []


def _running(pid:int) -> bool:
    try: state = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()[0]
    except (FileNotFoundError, IndexError): return False
    return state not in ('Z', 'X')


def test_killed_simulation_stops_at_once(tmp_path):
    out = tmp_path/'world'
    env = os.environ | {'OMP_NUM_THREADS': '1', 'PYTHONPATH': str(CODE)}
    p = subprocess.Popen([sys.executable, '-m', 'radar_unsup_pr.simulate', str(out), '--forays', '3',
                          '--km', '0.5', '--workers', '2', '--no-progress'], env=env, cwd=CODE,
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        t0 = time.time()
        while time.time() - t0 < 120 and not list(out.glob('.*.partial/radar/*.png')): time.sleep(0.2)
        workers = _children(p.pid)
        assert workers and list(out.glob('.*.partial/radar/*.png')), 'the simulation did not start'
        os.kill(p.pid, signal.SIGKILL)
        p.wait()
        time.sleep(2)
        assert not [w for w in workers if _running(w)], 'workers outlived their parent'
        n = len(list(out.glob('.*.partial/radar/*.png')))
        time.sleep(3)
        assert len(list(out.glob('.*.partial/radar/*.png'))) == n
        if (out/'split.json').exists():                      # names only forays that were written
            split = json.loads((out/'split.json').read_text())
            names = [*split['train'], split['map'], split['query']]
            assert all((out/n/'radar.timestamps').exists() for n in names)
    finally:
        if p.poll() is None: p.kill()
        for w in _children(p.pid): os.kill(w, signal.SIGKILL)
