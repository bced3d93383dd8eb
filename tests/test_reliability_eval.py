"""Reliability on the evaluation side: reused results are current, user files are never deleted, every failure a message.

The command-line cases run the commands in this process (one in a subprocess of its own); set RUPR_TEST_CODE to
a checkout to run them all as subprocesses against another version of the package (e.g. the old main: every
command-line test here fails there).
"""
import contextlib, importlib, io, json, os, subprocess, sys
from pathlib import Path
from types import SimpleNamespace
import numpy as np
import pytest

from radar_unsup_pr.testing import write_toy_foray
from radar_unsup_pr.forays import Foray
from radar_unsup_pr.poses import INS_COLUMNS, ODOMETRY_COLUMNS

N = 16  # scans per toy foray, 1 m apart
SMALL = ['--radius', '3', '--pos-radius', '3', '--neg-radius', '6', '--quiet', '--no-figures']
CODE = os.environ.get('RUPR_TEST_CODE')

WRITE_CHECKPOINT = '''
import sys, torch
torch.manual_seed(int(sys.argv[2]))
try:
    from radar_unsup_pr.model import build_encoder, encoder_checkpoint
    from radar_unsup_pr.cache import ImageGeometry
    ck = encoder_checkpoint(build_encoder(channel_div=16), ImageGeometry(64, 1.0))
except ImportError:                      # an older package, without model.encoder_checkpoint
    from dataclasses import asdict
    from radar_unsup_pr.train import TrainConfig, make_model
    cfg = TrainConfig(name='quick', width=16, cart_width=64, cart_resolution=1.0)
    ck = dict(model=make_model(cfg).state_dict(), config=asdict(cfg))
torch.save(ck, sys.argv[1])
'''


def env():
    e = dict(os.environ, OMP_NUM_THREADS='1')
    if CODE: e['PYTHONPATH'] = CODE
    return e


def command(module, *args, timeout=120, separate=False):
    "Run `rupr_<module>`: in this process (fast), or as `python -m` (`separate`, or any RUPR_TEST_CODE)."
    if CODE is None and not separate:
        main = importlib.import_module(f'radar_unsup_pr.{module}').main
        out, err, code = io.StringIO(), io.StringIO(), 0
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try: main([str(a) for a in args])
            except SystemExit as e: code = e.code
        return SimpleNamespace(returncode=code, stdout=out.getvalue(), stderr=err.getvalue())
    return subprocess.run([sys.executable, '-m', f'radar_unsup_pr.{module}', *map(str, args)], capture_output=True,
                          text=True, timeout=timeout, env=env(), cwd=CODE)


def write_checkpoint(path, seed):
    "An untrained narrow encoder's checkpoint (in a subprocess under RUPR_TEST_CODE: that version's format)."
    if CODE is None:
        import torch
        from radar_unsup_pr.model import build_encoder, encoder_checkpoint
        from radar_unsup_pr.cache import ImageGeometry
        from radar_unsup_pr.model import save_checkpoint_file as save_atomic
        torch.manual_seed(seed)
        save_atomic(encoder_checkpoint(build_encoder(channel_div=16), ImageGeometry(64, 1.0)), Path(path))
        return path
    r = subprocess.run([sys.executable, '-c', WRITE_CHECKPOINT, str(path), str(seed)], capture_output=True,
                       text=True, env=env(), timeout=120, cwd=CODE)
    assert r.returncode == 0, r.stderr
    return path


def write_ins(path, timestamps, xy, bad_line=None):
    "gps/ins.csv; `bad_line` (a file line number) gets 'abc' for its northing."
    rows = [','.join(INS_COLUMNS)]
    for i, (t, (x, y)) in enumerate(zip(timestamps, xy)):
        v = dict(timestamp=t, ins_status='INS_SOLUTION_GOOD', northing=x, easting=y, utm_zone='30U')
        if bad_line == i + 2: v['northing'] = 'abc'
        rows.append(','.join(str(v.get(c, 0)) for c in INS_COLUMNS))
    (Path(path)/'gps').mkdir(exist_ok=True)
    (Path(path)/'gps'/'ins.csv').write_text('\n'.join(rows) + '\n')


def write_odometry(path, timestamps, step=1.0):
    "gt/radar_odometry.csv driving `step` metres straight ahead between scans (the foray's own frame)."
    rows = [','.join(ODOMETRY_COLUMNS)]
    for dst, src in zip(timestamps[:-1], timestamps[1:]):
        v = dict(source_timestamp=src, destination_timestamp=dst, x=step, source_radar_timestamp=src,
                 destination_radar_timestamp=dst)
        rows.append(','.join(str(v.get(c, 0)) for c in ODOMETRY_COLUMNS))
    (Path(path)/'gt').mkdir(exist_ok=True)
    (Path(path)/'gt'/'radar_odometry.csv').write_text('\n'.join(rows) + '\n')


def toy(path, seed=0, t0=1_547_000_000_000_000, ins=True):
    f = Foray(write_toy_foray(path, n=N, n_bins=300, seed=seed, t0=t0))
    if ins: write_ins(f.path, f.timestamps, np.stack([np.arange(N) * 1.0, np.zeros(N)], 1))
    return f


@pytest.fixture(scope='module')
def forays(tmp_path_factory):
    root = tmp_path_factory.mktemp('forays')
    return dict(map=toy(root/'map'), query=toy(root/'query', seed=1, t0=1_548_000_000_000_000), root=root)


@pytest.fixture(scope='module')
def checkpoint(tmp_path_factory):
    return write_checkpoint(tmp_path_factory.mktemp('ck')/'checkpoint.pt', 0)


def evaluate(map, query, out, *extra, cache=None, **kw):
    cache = cache or Path(out).parent/'cache'
    return command('evaluate', '--map', map, '--query', query, '--out', out, '--cache-dir', cache, *SMALL, *extra, **kw)


def one_line_error(r, *words):
    "Exit status 2 and one line 'rupr_x: error: ...' on stderr holding `words`."
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2, r.stderr
    assert len(lines) == 1 and ': error: ' in lines[0], r.stderr
    for w in words: assert w in lines[0], (w, lines[0])


def saved(out, name):
    with np.load(Path(out)/'embeddings'/f'{name}.npz') as z: return z['emb'].copy()


# a checkpoint retrained in place, evaluated into the same --out, gives the new numbers
def test_retrained_checkpoint_in_place_reports_new_numbers(forays, tmp_path):
    from radar_unsup_pr.embed import embed_foray, EmbedRun
    ck = write_checkpoint(tmp_path/'run.pt', 0)
    out = tmp_path/'ev'
    assert evaluate(forays['map'].path, forays['query'].path, out, '--checkpoint', ck).returncode == 0
    old = saved(out, 'map')
    write_checkpoint(ck, 1)                                  # retrained in place: same path, new weights
    r = evaluate(forays['map'].path, forays['query'].path, out, '--checkpoint', ck)
    assert r.returncode == 0, r.stderr
    assert 'the checkpoint (or baseline) changed' in r.stderr          # the line saying why
    assert not np.array_equal(saved(out, 'map'), old)
    fresh = embed_foray(ck, forays['map'], run=EmbedRun(device='cpu', cache_dir=tmp_path/'cache', progress=False))
    np.testing.assert_allclose(saved(out, 'map'), fresh.emb, atol=1e-6)


# the pose reader's own message reaches the user
def test_bad_ins_csv_message_reaches_the_user(checkpoint, tmp_path):
    mp, qp = toy(tmp_path/'map'), toy(tmp_path/'query', seed=1, t0=1_548_000_000_000_000)
    write_ins(qp.path, qp.timestamps, np.stack([np.arange(N) * 1.0, np.zeros(N)], 1), bad_line=10)
    r = evaluate(mp.path, qp.path, tmp_path/'ev', '--checkpoint', checkpoint)
    one_line_error(r, "ins.csv: line 10, column 'northing': 'abc' is not a number")


# fixing a bad ins.csv is not undone by positions cached as NaN
def test_fixed_ins_csv_is_not_kept_from_the_cache(checkpoint, tmp_path):
    mp, qp = toy(tmp_path/'map'), toy(tmp_path/'query', seed=1, t0=1_548_000_000_000_000)
    out = tmp_path/'ev'
    write_ins(qp.path, qp.timestamps, np.stack([np.arange(N) * 1.0, np.zeros(N)], 1), bad_line=10)
    assert evaluate(mp.path, qp.path, out, '--checkpoint', checkpoint).returncode == 2
    write_ins(qp.path, qp.timestamps, np.stack([np.arange(N) * 1.0, np.zeros(N)], 1))   # fixed
    r = evaluate(mp.path, qp.path, out, '--checkpoint', checkpoint)
    assert r.returncode == 0, r.stderr
    assert json.loads((out/'metrics.json').read_text())['n_localisable'] == N


# a query foray swapped under the same name is embedded anew
def test_swapped_query_foray_is_embedded_anew(forays, checkpoint, tmp_path):
    mp = forays['map']
    qp = toy(tmp_path/'query', seed=1, t0=1_548_000_000_000_000)
    out = tmp_path/'ev'
    assert evaluate(mp.path, qp.path, out, '--checkpoint', checkpoint).returncode == 0
    old = saved(out, 'query')
    qp = toy(tmp_path/'new'/'query', seed=2, t0=1_549_000_000_000_000)     # another drive, the same name
    r = evaluate(mp.path, qp.path, out, '--checkpoint', checkpoint)
    assert r.returncode == 0, r.stderr
    assert "the foray's scans changed" in r.stderr
    with np.load(out/'embeddings'/'query.npz') as z: assert z['timestamps'][0] == qp.timestamps[0]
    assert not np.array_equal(saved(out, 'query'), old)


# a second evaluation into the same --out is refused while the first runs
def test_concurrent_evaluation_into_one_out_is_refused(forays, tmp_path):
    out = tmp_path/'ev'
    out.mkdir()
    holder = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(60)'])
    try:
        (out/'.rupr_evaluate.lock').write_text(str(holder.pid))
        r = evaluate(forays['map'].path, forays['query'].path, out, '--baseline', 'ring_key')
        one_line_error(r, str(out), f'pid {holder.pid}')
        assert not (out/'metrics.json').exists()
    finally:
        holder.kill()
        holder.wait()


# a lock left by a dead process is taken over, and released after the run
def test_stale_lock_of_a_dead_process_is_taken_over(forays, tmp_path):
    out = tmp_path/'ev'
    out.mkdir()
    dead = subprocess.Popen([sys.executable, '-c', 'pass'])
    dead.wait()
    (out/'.rupr_evaluate.lock').write_text(str(dead.pid))
    r = evaluate(forays['map'].path, forays['query'].path, out, '--baseline', 'ring_key')
    assert r.returncode == 0, r.stderr
    assert not (out/'.rupr_evaluate.lock').exists()
    res = json.loads((out/'metrics.json').read_text())
    assert f"| {res['n_localisable']} / {res['n_left_out']} |" in r.stdout   # printed: this run's numbers


# positions in a foray's own odometry frame are not compared with another foray's
def test_odometry_frames_are_not_compared_across_forays(forays, tmp_path):
    qp = toy(tmp_path/'query', seed=1, t0=1_548_000_000_000_000, ins=False)
    write_odometry(qp.path, qp.timestamps)
    r = evaluate(forays['map'].path, qp.path, tmp_path/'ev', '--baseline', 'ring_key')
    one_line_error(r, str(qp.path), 'radar odometry', 'ins.csv')
    assert not (tmp_path/'ev').exists()
    r = evaluate(qp.path, qp.path, tmp_path/'lc', '--baseline', 'ring_key', '--exclude-s', '1')  # loop closure
    assert r.returncode == 0, r.stderr


# --out that is a file (the command itself, in a process of its own)
def test_out_that_is_a_file(forays, tmp_path):
    (tmp_path/'ev').write_text('mine')
    r = evaluate(forays['map'].path, forays['query'].path, tmp_path/'ev', '--baseline', 'ring_key', separate=True)
    one_line_error(r, str(tmp_path/'ev'), 'not a folder')
    assert (tmp_path/'ev').read_text() == 'mine'


# an --out that cannot be written
@pytest.mark.parametrize('where', ['file', 'sys'])
def test_unwritable_out(forays, tmp_path, where):
    (tmp_path/'f').write_text('mine')
    out = tmp_path/'f'/'ev' if where == 'file' else Path('/sys/rupr_unwritable_out')
    r = evaluate(forays['map'].path, forays['query'].path, out, '--baseline', 'ring_key', cache=tmp_path/'cache')
    one_line_error(r, str(out), 'cannot be written')
    assert not out.exists()


# validation errors leave no empty --out folder behind
def test_no_empty_out_after_a_validation_error(forays, tmp_path):
    r = evaluate(forays['map'].path, forays['query'].path, tmp_path/'ev', '--checkpoint', tmp_path/'none.pt')
    one_line_error(r, 'none.pt: no such checkpoint')
    assert not (tmp_path/'ev').exists()
    r = command('reproduce', '--data', tmp_path/'nowhere', '--out', tmp_path/'rp', '--quiet')
    one_line_error(r, 'nowhere')
    assert not (tmp_path/'rp').exists()


# rupr_reproduce refuses a folder of someone else's files
def test_reproduce_refuses_a_foreign_out(forays, tmp_path):
    out = tmp_path/'X'
    out.mkdir()
    (out/'notes.txt').write_text('mine')
    (out/'results.csv').write_text('my own table')
    r = command('reproduce', '--data', tmp_path/'nowhere', '--out', out, '--quiet')
    one_line_error(r, str(out), '--force', 'notes.txt')
    assert (out/'notes.txt').read_text() == 'mine' and (out/'results.csv').read_text() == 'my own table'


# even with --force, the user's files in X/world are never deleted
def test_reproduce_never_deletes_user_files_in_world(tmp_path):
    out = tmp_path/'X'
    (out/'world'/'my_forays'/'a').mkdir(parents=True)
    (out/'world'/'notes.txt').write_text('mine')
    (out/'world'/'my_forays'/'a'/'x.txt').write_text('mine too')
    try: r = command('reproduce', '--out', out, '--force', '--world-forays', '3', '--world-km', '0.1', '--quiet',
                     timeout=60)
    except subprocess.TimeoutExpired: r = None                  # the old code goes on to simulate and train
    assert (out/'world'/'notes.txt').read_text() == 'mine'
    assert (out/'world'/'my_forays'/'a'/'x.txt').read_text() == 'mine too'
    assert r is not None
    one_line_error(r, str(out/'world'), 'notes.txt')
