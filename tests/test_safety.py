"""Files a user is sent never run code, outputs never overwrite inputs or a user's files, and bad input is one line.

Every command line is run as a user runs it (`python -m radar_unsup_pr.<command>`) on tiny toy forays; each
case must end with exit status 2, one line `rupr_x: error: ...` on stderr, and nothing lost or created.
"""
import json, os, subprocess, sys, time
from pathlib import Path
import numpy as np
import pytest
import torch

from radar_unsup_pr.testing import write_toy_foray
from radar_unsup_pr.cache import ImageGeometry
from radar_unsup_pr.model import build_encoder, encoder_checkpoint
from radar_unsup_pr.embed import Embeddings, save_embeddings
from radar_unsup_pr.forays import Foray
from radar_unsup_pr.poses import INS_COLUMNS, ODOMETRY_COLUMNS

ROOT = Path(__file__).resolve().parents[1]
N = 24
LONG = 'x' * 300


class Payload:
    "An object whose unpickling creates the file `path` (what a hostile checkpoint could do instead)."
    def __init__(self, path): self.path = Path(path)
    def __reduce__(self): return (Path.touch, (self.path,))


def write_ins(path, timestamps, xy):
    vals = lambda t, x, y: dict(timestamp=t, ins_status='INS_SOLUTION_GOOD', northing=x, easting=y, utm_zone='30U')
    rows = [','.join(str(vals(t, x, y).get(c, 0)) for c in INS_COLUMNS) for t, (x, y) in zip(timestamps, xy)]
    (Path(path)/'gps').mkdir(exist_ok=True)
    (Path(path)/'gps'/'ins.csv').write_text('\n'.join([','.join(INS_COLUMNS)] + rows) + '\n')


def save_ck(path, geometry=ImageGeometry(32, 2.0), **extra):
    torch.manual_seed(0)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    torch.save(encoder_checkpoint(build_encoder(channel_div=16), geometry) | extra, path)
    return Path(path)


def database(folder, checkpoint, n=6, xy=None, poses=('ins', 'ins.csv', 'x'), key=None):
    "A saved PlaceDatabase folder naming `checkpoint` as its encoder."
    folder.mkdir(parents=True)
    xy = np.zeros((n, 2)) if xy is None else xy
    key = key if key is not None else dict(model='m', foray=dict(scans='s', n=n, poses=list(poses)), geometry=None)
    save_embeddings(folder/'embeddings.npz', Embeddings(np.eye(n, 8, dtype=np.float32), np.arange(n, dtype=np.int64),
                                                        xy, 'map', str(checkpoint), np.arange(n), key))
    (folder/'database.json').write_text(json.dumps(dict(foray='map', checkpoint=str(checkpoint), n=n, dim=8,
                                                        backend='auto')))
    return folder


@pytest.fixture(scope='module')
def w(tmp_path_factory):
    root = tmp_path_factory.mktemp('safety')
    mp = Foray(write_toy_foray(root/'map', n=N, n_bins=800))
    write_ins(mp.path, mp.timestamps, np.stack([np.arange(N) * 1.0, np.zeros(N)], 1))
    qp = Foray(write_toy_foray(root/'query', n=N, n_bins=800, seed=1, t0=1_548_000_000_000_000))
    write_ins(qp.path, qp.timestamps, np.stack([np.arange(N) * 1.0, np.zeros(N)], 1))
    odo = write_toy_foray(root/'odo', n=N, n_bins=800, seed=2)
    (odo/'gt').mkdir()
    ts = Foray(odo).timestamps
    step = lambda a, b: dict(x=1.0, source_radar_timestamp=a, destination_radar_timestamp=b, source_timestamp=a,
                             destination_timestamp=b)
    (odo/'gt'/'radar_odometry.csv').write_text('\n'.join([','.join(ODOMETRY_COLUMNS)] + [
        ','.join(str(step(a, b).get(c, 0)) for c in ODOMETRY_COLUMNS) for b, a in zip(ts[:-1], ts[1:])]) + '\n')
    nopose = write_toy_foray(root/'nopose', n=N, n_bins=800, seed=3)
    run = root/'run'
    save_ck(run/'checkpoint.pt')
    evil = save_ck(root/'evil'/'checkpoint.pt', extra=Payload(root/'PWNED'))
    return dict(root=root, map=mp.path, query=qp.path, odo=odo, nopose=nopose, run=run, evil=evil,
                pwned=root/'PWNED', cache=root/'cache')


def run(command, *argv, cwd=None, timeout=300):
    env = os.environ | {'OMP_NUM_THREADS': '1', 'PYTHONPATH': os.environ.get('PYTHONPATH') or str(ROOT)}
    t0 = time.time()
    timeout = int(os.environ.get('RUPR_SAFETY_TIMEOUT', timeout))    # shorter to check an older version quickly
    r = subprocess.run([sys.executable, '-m', f'radar_unsup_pr.{command}', *map(str, argv)], capture_output=True,
                       text=True, timeout=timeout, env=env, cwd=cwd)
    r.seconds = time.time() - t0
    return r


def one_line_error(r, command, *words):
    "Exit 2 and one line `rupr_<command>: error: ...` holding `words`."
    assert r.returncode == 2, (r.returncode, r.stderr[-2000:])
    lines = [ln for ln in r.stderr.strip().splitlines() if 'warning' not in ln.lower()]
    assert len(lines) == 1 and lines[0].startswith(f'rupr_{command}: error: '), r.stderr[-2000:]
    for word in words: assert word in lines[0], lines[0]


def evaluate(w, out, *extra):
    return run('evaluate', '--map', w['map'], '--query', w['query'], '--out', out, '--cache_dir', w['cache'],
               '--quiet', '--no-figures', *extra)


# --- code in a checkpoint never runs -------------------------------------------------------------------------------

def test_payload_runs_when_loaded_unsafely(w, tmp_path):
    "The payload is real: an unsafe load creates the file (so the tests below can fail)."
    mark = tmp_path/'ran'
    save_ck(tmp_path/'ck.pt', extra=Payload(mark))
    torch.load(tmp_path/'ck.pt', weights_only=False)
    assert mark.exists()


def reproduce_out(w, tmp_path):
    "An experiment folder as rupr_reproduce leaves it, whose runs/vR/checkpoint.pt was replaced by the payload."
    from radar_unsup_pr.reproduce import training_key, MANIFEST
    data = w['root']
    (data/'split.json').write_text(json.dumps(dict(train=['odo'], map='map', query='query')))
    out = tmp_path/'exp'
    (out/'runs'/'vR').mkdir(parents=True)
    (out/MANIFEST).write_text(json.dumps(dict(written=['runs'], runs={'vR': training_key([data/'odo'])}, foreign=[])))
    (out/'runs'/'vR'/'checkpoint.pt').write_bytes(w['evil'].read_bytes())
    (out/'runs'/'vR'/'DONE').write_text('{}')
    (out/'runs'/'vR'/'config.json').write_text(json.dumps(dict(config={}, run={})))
    return ['--data', data, '--out', out, '--variants', 'vR', '--baselines', '--quiet']


def train_resume(w, tmp_path):
    out = tmp_path/'run'
    out.mkdir()
    (out/'checkpoint.pt').write_bytes(w['evil'].read_bytes())
    (out/'config.json').write_text(json.dumps(dict(config={}, run={})))
    return [w['map'], '--out', out, '--resume', '--no-progress', '--set', 'cart_width=32', '--set', 'channel_div=16']


ENTRY_POINTS = {
    'evaluate --checkpoint': ('evaluate', lambda w, t: ['--map', w['map'], '--query', w['query'], '--out', t/'ev',
                                                         '--checkpoint', w['evil'], '--cache_dir', w['cache'], '--quiet']),
    'localise --checkpoint': ('localise', lambda w, t: ['--map', w['map'], '--query', w['query'], '--out', t/'t.csv',
                                                         '--checkpoint', w['evil'], '--cache_dir', w['cache'], '--quiet']),
    'localise --map SAVED_DB': ('localise', lambda w, t: ['--map', database(t/'db', w['evil']), '--query', w['query'],
                                                           '--out', t/'t.csv', '--cache_dir', w['cache'], '--quiet']),
    'export': ('export', lambda w, t: [w['evil'].parent, '--out', t/'e.onnx']),
    'train --resume': ('train', train_resume),
    'reproduce re-run': ('reproduce', reproduce_out),
}


@pytest.mark.parametrize('entry', ENTRY_POINTS)
def test_payload_checkpoint_refused(w, tmp_path, entry):
    command, argv = ENTRY_POINTS[entry]
    w['pwned'].unlink(missing_ok=True)
    r = run(command, *argv(w, tmp_path))
    assert not w['pwned'].exists(), 'the checkpoint ran its code'
    one_line_error(r, command, 'refused', 'convert_checkpoint')


def test_checkpoint_of_main_still_loads(w, tmp_path):
    "The checkpoints main wrote held the torch version as an object: they load, and export, as they are."
    ck = save_ck(tmp_path/'old'/'checkpoint.pt', run=dict(torch=torch.__version__))
    r = run('export', ck.parent, '--out', tmp_path/'e.onnx')
    assert r.returncode == 0, r.stderr


# --- outputs never replace inputs or a user's files ----------------------------------------------------------------

def test_export_out_is_the_checkpoint(w, tmp_path):
    (tmp_path/'r').mkdir()
    ck = tmp_path/'r'/'checkpoint.pt'
    ck.write_bytes((w['run']/'checkpoint.pt').read_bytes())
    before = ck.read_bytes()
    one_line_error(run('export', tmp_path/'r', '--out', ck), 'export', 'is an input')
    assert ck.read_bytes() == before


def test_export_foreign_file_refused(w, tmp_path):
    (tmp_path/'notes.onnx').write_text('mine')
    one_line_error(run('export', w['run'], '--out', tmp_path/'notes.onnx'), 'export', 'is not an encoder rupr_export wrote')
    assert (tmp_path/'notes.onnx').read_text() == 'mine'


def test_localise_out_png_refused(w, tmp_path):
    one_line_error(run('localise', '--map', w['map'], '--query', w['query'], '--checkpoint', w['run'], '--out',
                       tmp_path/'track.png', '--quiet'), 'localise', '.csv')


def test_localise_foreign_csv_refused(w, tmp_path):
    (tmp_path/'notes.csv').write_text('date,amount\n')
    one_line_error(run('localise', '--map', w['map'], '--query', w['query'], '--checkpoint', w['run'], '--out',
                       tmp_path/'notes.csv', '--quiet'), 'localise', 'is not a track')
    assert (tmp_path/'notes.csv').read_text() == 'date,amount\n'


def test_evaluate_foreign_folder_refused(w, tmp_path):
    out = tmp_path/'mine'
    out.mkdir()
    for n in ('metrics.md', 'metrics.json', 'matrices.png'): (out/n).write_text('mine')
    one_line_error(evaluate(w, out, '--baseline', 'raw'), 'evaluate', 'is not an evaluation folder')
    one_line_error(evaluate(w, out, '--baseline', 'raw', '--force'), 'evaluate', 'would be')
    assert all((out/n).read_text() == 'mine' for n in ('metrics.md', 'metrics.json', 'matrices.png'))


def test_evaluate_twice_into_its_own_folder(w, tmp_path):
    "The output rule still lets an evaluation be run again into its own folder."
    assert evaluate(w, tmp_path/'ev', '--baseline', 'raw').returncode == 0
    r = evaluate(w, tmp_path/'ev', '--baseline', 'raw')
    assert r.returncode == 0, r.stderr


def test_train_foreign_metrics_refused_before_writing(w, tmp_path):
    out = tmp_path/'run'
    out.mkdir()
    config = json.dumps(dict(config=dict(mine=1), run={}))
    (out/'config.json').write_text(config)
    (out/'metrics.csv').write_text('date,amount\n')
    one_line_error(run('train', w['map'], '--out', out, '--no-progress'), 'train', 'not the metrics of a run')
    assert (out/'config.json').read_text() == config


def test_train_lock(w, tmp_path):
    "A second rupr_train into one --out is refused while the first (here: this process) holds it."
    out = tmp_path/'run'
    out.mkdir()
    (out/'.rupr_train.lock').write_text(str(os.getpid()))
    one_line_error(run('train', w['map'], '--out', out, '--no-progress', '--set', 'cart_width=32'), 'train',
                   f'another rupr_train (pid {os.getpid()})')


def test_simulate_force_keeps_user_files(tmp_path):
    out = tmp_path/'world'
    (out/'map').mkdir(parents=True)
    (out/'world.json').write_text('{}')
    (out/'.notes').write_text('mine')
    (out/'map'/'foray.json').write_text('{}')
    (out/'map'/'mine.txt').write_text('mine')
    one_line_error(run('simulate', out, '--force', '--forays', '3', '--no-progress'), 'simulate', 'map/mine.txt')
    assert (out/'.notes').read_text() == 'mine' and (out/'map'/'mine.txt').read_text() == 'mine'


# --- validated before any work, the same way everywhere ------------------------------------------------------------

def test_reproduce_split_paths_normalised(w, tmp_path):
    split = tmp_path/'split.json'
    split.write_text(json.dumps(dict(train=['odo', './query'], map='map', query='query')))
    one_line_error(run('reproduce', '--data', w['root'], '--split', split, '--out', tmp_path/'exp', '--quiet'),
                   'reproduce', 'both trains and tests')
    assert not (tmp_path/'exp').exists()


def test_reproduce_epochs_0_fails_fast(tmp_path):
    r = run('reproduce', '--out', tmp_path/'exp', '--epochs', '0', '--quiet')
    one_line_error(r, 'reproduce', 'epochs')
    assert r.seconds < 60 and not (tmp_path/'exp'/'world').exists()


def test_localise_other_encoder_than_database(w, tmp_path):
    "A database embedded by one encoder is not localised against with another (a 64 px one here)."
    from radar_unsup_pr.database import PlaceDatabase
    from radar_unsup_pr.embed import EmbedRun
    db = PlaceDatabase.from_checkpoint(w['run'], Foray(w['map']), out=tmp_path/'db',
                                       run=EmbedRun(device='cpu', cache_dir=w['cache'], progress=False))
    other = save_ck(tmp_path/'other'/'checkpoint.pt', ImageGeometry(64, 1.0))
    one_line_error(run('localise', '--map', tmp_path/'db', '--query', w['query'], '--checkpoint', other, '--out',
                       tmp_path/'t.csv', '--cache_dir', w['cache'], '--quiet'), 'localise', 'another encoder')
    assert len(db) == N and not (tmp_path/'t.csv').exists()


def test_localise_odometry_map_refused(w, tmp_path):
    one_line_error(run('localise', '--map', w['odo'], '--query', w['query'], '--checkpoint', w['run'], '--out',
                       tmp_path/'t.csv', '--cache_dir', w['cache'], '--quiet'), 'localise', 'radar odometry')


def test_localise_map_without_poses_refused(w, tmp_path):
    one_line_error(run('localise', '--map', database(tmp_path/'db', w['run'], xy=np.full((6, 2), np.nan)),
                       '--query', w['query'], '--out', tmp_path/'t.csv', '--quiet'), 'localise', 'no positions')


def test_localise_map_is_query_is_loop_closure(w, tmp_path):
    "The query given as its own map is loop closure (its recent past excluded), not every scan finding itself."
    r = run('localise', '--map', w['map'], '--query', w['map'], '--checkpoint', w['run'], '--out', tmp_path/'t.csv',
            '--cache_dir', w['cache'], '--quiet')
    assert r.returncode == 0, r.stderr
    import csv
    rows = list(csv.DictReader(open(tmp_path/'t.csv')))
    assert not any(r['error_m'] and float(r['error_m']) == 0 and r['place'] == str(i) for i, r in enumerate(rows))


@pytest.mark.parametrize('extra, words', [
    (['--checkpoint', 'RUN', '--baseline', 'raw'], ['--checkpoint or --baseline']),
    (['--baseline', 'raw', '--match_precision', '2'], ['match_precision']),
    (['--baseline', 'raw', '--seq', '0'], ['--seq']),
    (['--baseline', 'raw', '--exclude_s', '-1'], ['exclude_s']),
    (['--baseline', 'raw', '--device', 'tpu'], ['tpu']),
    (['--baseline', 'raw', '--device', 'cuda'], ['cuda']),
    (['--baseline', 'raw', '--embeddings', 'FILE'], ['not a file']),
    (['--baseline', 'vgg19_imagenet', '--weights', 'MISSING'], ['no such weights file']),
], ids=['checkpoint and baseline', 'match_precision', 'seq 0', 'exclude_s -1', 'device tpu', 'device cuda',
        'embeddings file', 'weights missing'])
def test_evaluate_bad_settings_before_writing(w, tmp_path, extra, words):
    if '--device' in extra and 'cuda' in extra and torch.cuda.is_available(): pytest.skip('CUDA is here')
    (tmp_path/'FILE').write_text('x')
    subs = dict(RUN=w['run'], FILE=tmp_path/'FILE', MISSING=tmp_path/'missing.pth')
    r = evaluate(w, tmp_path/'ev', *[str(subs.get(a, a)) for a in extra])
    one_line_error(r, 'evaluate', *words)
    assert not (tmp_path/'ev').exists()


def test_evaluate_lock_is_a_directory(w, tmp_path):
    (tmp_path/'ev'/'.rupr_evaluate.lock').mkdir(parents=True)
    one_line_error(evaluate(w, tmp_path/'ev', '--baseline', 'raw', '--force'), 'evaluate', 'lock')


def test_train_threads_bounded(w, tmp_path):
    one_line_error(run('train', w['map'], '--out', tmp_path/'run', '--set', 'threads=100000', '--no-progress'),
                   'train', 'threads')
    assert not (tmp_path/'run').exists()


# --- what used to be a traceback is one line -----------------------------------------------------------------------

BAD_CHECKPOINTS = {
    'state-dict keys': lambda ck: ck | dict(model={'x': torch.zeros(1)}),
    'shapes': lambda ck: ck | dict(model={k: v.reshape(-1)[:1] for k, v in ck['model'].items()}),
    'encoder arguments': lambda ck: ck | dict(encoder=ck['encoder'] | dict(depth=3)),
    'model not a dict': lambda ck: ck | dict(model=[1, 2]),
}


@pytest.mark.parametrize('command', ['evaluate', 'export', 'localise'])
@pytest.mark.parametrize('case', BAD_CHECKPOINTS)
def test_bad_checkpoint_one_line(w, tmp_path, command, case):
    ck = torch.load(w['run']/'checkpoint.pt', weights_only=True)
    (tmp_path/'bad').mkdir()
    torch.save(BAD_CHECKPOINTS[case](ck), tmp_path/'bad'/'checkpoint.pt')
    argv = {'evaluate': ['--map', w['map'], '--query', w['query'], '--out', tmp_path/'ev', '--checkpoint',
                         tmp_path/'bad', '--cache_dir', w['cache'], '--quiet'],
            'export': [tmp_path/'bad', '--out', tmp_path/'e.onnx'],
            'localise': ['--map', w['map'], '--query', w['query'], '--out', tmp_path/'t.csv', '--checkpoint',
                         tmp_path/'bad', '--cache_dir', w['cache'], '--quiet']}[command]
    one_line_error(run(command, *argv), command, 'checkpoint.pt')


def test_timestamp_of_20_digits(w, tmp_path):
    f = write_toy_foray(tmp_path/'f', n=4, n_bins=800)
    lines = (f/'radar.timestamps').read_text().splitlines()
    (f/'radar.timestamps').write_text('\n'.join(['1' * 20 + ' 1'] + lines[1:]) + '\n')
    one_line_error(run('evaluate', '--map', f, '--query', f, '--out', tmp_path/'ev', '--baseline', 'raw', '--quiet'),
                   'evaluate', 'radar.timestamps')


def bad_db(w, folder, case):
    db = database(folder, w['run'])
    if case == 'database.json bad': (db/'database.json').write_text('{not json')
    if case == 'database.json a list': (db/'database.json').write_text('[1, 2]')
    if case in ('index.json bad', 'index.json without kind'):
        meta = json.loads((db/'database.json').read_text()) | dict(index='ivf')
        (db/'database.json').write_text(json.dumps(meta))
        (db/'index.faiss').write_bytes(b'')
        (db/'index.json').write_text('{bad' if case == 'index.json bad' else '{"n": 6}')
    if case == "a bad key in embeddings.npz":
        with np.load(db/'embeddings.npz') as z: d = dict(z)
        np.savez(db/'embeddings.npz', **(d | dict(key=np.array('{not json'))))
    return db


@pytest.mark.parametrize('case', ['database.json bad', 'database.json a list', 'index.json bad',
                                  'index.json without kind', 'a bad key in embeddings.npz'])
def test_bad_database_one_line(w, tmp_path, case):
    db = bad_db(w, tmp_path/'db', case)
    r = run('localise', '--map', db, '--query', w['query'], '--out', tmp_path/'t.csv', '--quiet')
    one_line_error(r, 'localise', 'db')


OUT_CASES = ['a directory', 'under /proc', 'a missing parent', '300 characters']


def bad_out(tmp_path, case, name):
    return {'a directory': tmp_path, 'under /proc': Path('/proc')/name, 'a missing parent': tmp_path/'no'/name,
            '300 characters': tmp_path/(LONG + name)}[case]


@pytest.mark.parametrize('case', OUT_CASES)
def test_localise_bad_out_before_work(w, tmp_path, case):
    r = run('localise', '--map', w['map'], '--query', w['query'], '--checkpoint', w['run'], '--out',
            bad_out(tmp_path, case, 't.csv'), '--cache_dir', tmp_path/'cache', '--quiet')
    one_line_error(r, 'localise')
    assert not (tmp_path/'cache').exists()                     # refused before any work


@pytest.mark.parametrize('case', OUT_CASES)
def test_export_bad_out(w, tmp_path, case):
    one_line_error(run('export', w['run'], '--out', bad_out(tmp_path, case, 'e.onnx')), 'export')


def test_export_from_a_read_only_working_folder(w, tmp_path):
    "A relative --out in a folder that cannot be written (here /proc, which even root cannot write)."
    one_line_error(run('export', w['run'], '--out', 'e.onnx', cwd='/proc'), 'export', 'cannot be written')


@pytest.mark.parametrize('command', ['simulate', 'train', 'export', 'evaluate', 'localise', 'reproduce'])
def test_name_of_300_characters(w, tmp_path, command):
    out = tmp_path/LONG
    argv = {'simulate': [out, '--forays', '3', '--no-progress'],
            'train': [w['map'], '--out', out, '--no-progress'],
            'export': [w['run'], '--out', out],
            'evaluate': ['--map', w['map'], '--query', w['query'], '--out', out, '--baseline', 'raw', '--quiet'],
            'localise': ['--map', w['map'], '--query', w['query'], '--checkpoint', w['run'], '--out', out, '--quiet'],
            'reproduce': ['--out', out, '--quiet']}[command]
    one_line_error(run(command, *argv), command, 'longer than 255 bytes')


def test_train_out_under_proc(w, tmp_path):
    one_line_error(run('train', w['map'], '--out', '/proc/x', '--no-progress'), 'train', 'cannot be written')
