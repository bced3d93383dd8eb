"`rupr_reproduce` end to end on a tiny world: outputs, a rerun that skips finished work, bad input."
import json, subprocess, sys, time
from pathlib import Path
import pytest

TINY_WORLD = ['--forays', '3', '--km', '0.15', '--junctions', '2', '--bins', '300', '--no-progress', '--workers', '1']
TINY_RUN = ['--variants', 'vR', 'vTR2', '--baselines', 'ring_key', '--steps', '2', '--epochs', '1', '--quiet']

def run(*args, **kw):
    return subprocess.run([sys.executable, '-m', 'radar_unsup_pr.reproduce', *map(str, args)], capture_output=True, text=True,
                          timeout=600, **kw)

@pytest.fixture(scope='module')
def world(tmp_path_factory):
    out = tmp_path_factory.mktemp('rp')/'world'
    r = subprocess.run([sys.executable, '-m', 'radar_unsup_pr.simulate', str(out), *TINY_WORLD], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return out

def test_end_to_end_and_rerun(world, tmp_path):
    out = tmp_path/'exp'
    r = run('--data', world, '--out', out, *TINY_RUN)
    assert r.returncode == 0, r.stdout + r.stderr
    for f in ('results.csv', 'results.md', 'ball-search.csv', 'db-cand.csv', 'ball-search.png', 'ball-search.pdf',
              'db-cand.png', 'db-cand.pdf', 'experiment.json', 'eval/vTR2/matrices.png', 'runs/vR/DONE', 'runs/vTR2/checkpoint.pt'):
        assert (out/f).is_file(), f
    assert '| vTR2 |' in r.stdout and 'results.csv' in r.stdout      # the table and where things are, printed
    header, *rows = (out/'results.csv').read_text().splitlines()
    assert header.startswith('model,kind,Recall@1,Recall@2,Recall@3,Recall@P95') and [x.split(',')[0] for x in rows] == ['vR', 'vTR2', 'ring_key']
    assert (out/'ball-search.csv').read_text().splitlines()[0] == 'metric,vR,vTR2'
    # a rerun skips trained variants and saved embeddings, and gives the same numbers
    ckpt = (out/'runs'/'vTR2'/'checkpoint.pt').stat().st_mtime_ns
    emb = sorted((out/'embeddings').rglob('*.npz')); stamps = [p.stat().st_mtime_ns for p in emb]
    r2 = run('--data', world, '--out', out, *TINY_RUN)
    assert r2.returncode == 0, r2.stderr
    assert (out/'runs'/'vTR2'/'checkpoint.pt').stat().st_mtime_ns == ckpt
    assert [p.stat().st_mtime_ns for p in emb] == stamps
    assert (out/'results.csv').read_text().splitlines()[1:] == rows

def test_prints_only_the_figures_it_wrote(world, tmp_path):
    "Without vTR2 no match matrices of vTR2 are drawn, and the summary names none."
    out = tmp_path/'exp'
    r = run('--data', world, '--out', out, '--variants', 'vR', '--baselines', 'ring_key', '--steps', '2', '--epochs', '1',
            '--quiet')
    assert r.returncode == 0, r.stdout + r.stderr
    assert not (out/'eval'/'vTR2'/'matrices.png').exists() and 'matrices.png' not in r.stdout, r.stdout

def test_bad_input(world, tmp_path):
    r = run('--data', world, '--split', tmp_path/'none.json', '--out', tmp_path/'x', *TINY_RUN)
    assert r.returncode == 2 and 'none.json: no such split file' in r.stderr
    bad = tmp_path/'bad.json'; bad.write_text(json.dumps(dict(train=['train-00'], map='map', query='nowhere')))
    r = run('--data', world, '--split', bad, '--out', tmp_path/'x', *TINY_RUN)
    assert r.returncode == 2 and 'nowhere not found under' in r.stderr
    r = run('--data', world, '--out', tmp_path/'x', '--variants', 'vX', '--quiet')
    assert r.returncode == 2 and "unknown variant(s) vX" in r.stderr
    r = run('--data', world, '--out', tmp_path/'x', '--baselines', 'nope', '--quiet')
    assert r.returncode == 2 and 'nope' in r.stderr
    assert not (tmp_path/'x'/'results.csv').exists()        # nothing that looks complete

def test_world_seed_flag_reaches_the_world(tmp_path, monkeypatch):
    "`--world-seed S` (and the world's shape flags) reach the synthetic world; their defaults are the default world's."
    import radar_unsup_pr.reproduce as rp
    from radar_unsup_pr.simulate import DEFAULT_FORAYS, DEFAULT_KM
    seen = []
    def fake(data, split, profile, out, *args, world=None, **kw):
        seen.append(world)
        (Path(out)/'results.md').parent.mkdir(parents=True, exist_ok=True)
        (Path(out)/'results.md').write_text('| model |\n')
    monkeypatch.setattr(rp, 'reproduce', fake)
    rp.main(['--out', str(tmp_path/'a'), '--world-seed', '3', '--quiet'])
    rp.main(['--out', str(tmp_path/'b'), '--world-forays', '5', '--world-km', '0.4', '--quiet'])
    rp.main(['--out', str(tmp_path/'c'), '--world-train', '12', '--quiet'])
    assert seen == [dict(forays=DEFAULT_FORAYS, km=DEFAULT_KM, seed=3), dict(forays=5, km=0.4, seed=0),
                    dict(forays=DEFAULT_FORAYS, km=DEFAULT_KM, seed=0, train=12)]

def test_long_profile_grows_the_default_world(tmp_path, monkeypatch):
    "`--profile long` asks for the default world with 40 training forays unless the world's training forays are given."
    import radar_unsup_pr.reproduce as rp
    seen = []
    monkeypatch.setattr(rp, 'run_experiment', lambda out, m, ex, t0: seen.append(ex.world) or [])
    rp.reproduce(profile='long', out=tmp_path/'a', progress=False)
    rp.reproduce(profile='long', out=tmp_path/'b', world=dict(seed=1, train=12), progress=False)
    rp.reproduce(profile='quick', out=tmp_path/'c', world=dict(seed=1), progress=False)
    assert seen == [dict(train=rp.PROFILE_TRAIN_FORAYS['long']), dict(seed=1, train=12), dict(seed=1)]

def test_help_names_the_world_flags():
    r = run('--help')
    assert r.returncode == 0
    text = ' '.join(r.stdout.split())
    for flag in ('--world_seed', '--world_forays', '--world_km', '--world_train'): assert flag in text, flag
    assert 'another town of the same kind' in text

def test_several_evaluation_forays(tmp_path):
    "A world with three evaluation forays: every model scored on its six ordered pairs, the per-pair table, the claims."
    world = tmp_path/'world'
    tiny = [a if a != '3' else '4' for a in TINY_WORLD] + ['--tests', '3']
    r = subprocess.run([sys.executable, '-m', 'radar_unsup_pr.simulate', str(world), *tiny], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert json.loads((world/'split.json').read_text())['test'] == ['map', 'query', 'test-02']
    out = tmp_path/'exp'
    r = run('--data', world, '--out', out, '--variants', 'vR', '--baselines', 'ring_key', '--steps', '2', '--epochs', '1',
            '--quiet')
    assert r.returncode == 0, r.stdout + r.stderr
    assert 'median over 6 ordered map/query pairs' in r.stdout, r.stdout
    header, *rows = (out/'pairs.csv').read_text().splitlines()
    assert header.startswith('model,map,query,') and len(rows) == 12         # two models, six pairs each
    assert {tuple(x.split(',')[1:3]) for x in rows} == {(m, q) for m in ('map', 'query', 'test-02')
                                                      for q in ('map', 'query', 'test-02') if m != q}
    assert (out/'claims.md').is_file() and json.loads((out/'experiment.json').read_text())['pairs'] == 6

def test_train_seeds_and_publish(world, tmp_path):
    "--train-seeds 2 --publish DEST: the seeds' mean and spread, and only the tables and figures copied, once finished."
    out, pub = tmp_path/'exp', tmp_path/'pub'
    r = run('--data', world, '--out', out, '--variants', 'vR', '--baselines', 'ring_key', '--steps', '2', '--epochs', '1',
            '--train-seeds', '2', '--publish', pub, '--quiet')
    assert r.returncode == 0, r.stdout + r.stderr
    assert 'tables and figures to' in r.stdout
    names = {str(p.relative_to(pub)) for p in pub.rglob('*') if p.is_file()}
    assert {'results.csv', 'seeds.csv', 'seeds.md', 'claims.md', 'pairs.csv', 'experiment.json',
            'eval/vR/metrics.json', 'seeds/seed1/eval/vR/metrics.json'} <= names, names
    assert {'seeds-results.csv', 'seeds-results.md', 'seeds-claims.csv', 'seeds-claims.md', 'eval/vR/hits.npz',
            'eval/ring_key/hits.npz', 'seeds/seed1/eval/vR/hits.npz'} <= names, names
    assert not any(n.startswith(('runs/', 'world', 'cache/', 'embeddings/')) or n.endswith('.pt')
                   or n.endswith('.npz') and not n.endswith('/hits.npz') for n in names)
    table = (pub/'seeds-results.csv').read_text()                 # recomputed from the published hits alone
    from radar_unsup_pr.reproduce import seed_results
    seed_results(pub, tmp_path/'again')
    assert (tmp_path/'again'/'seeds-results.csv').read_text() == table
    assert [r.split(',')[:3] for r in table.splitlines()[1:]] == [['vR', 'variant', '2'], ['ring_key', 'baseline', '1']]
    r = run('--data', world, '--out', tmp_path/'x', '--variants', 'vR', '--baselines', 'ring_key', '--steps', '2',
            '--epochs', '1', '--publish', tmp_path/'exp', '--quiet')
    assert r.returncode == 2 and 'not a published experiment' in r.stderr
