"Training end to end on tiny toy forays: torchrun with 2 gloo ranks, exact resume, no pose files, bad input."
import json, os, shutil, subprocess, sys, warnings
from pathlib import Path
import numpy as np
import pytest
import torch
from radar_unsup_pr.core import RadarError
from radar_unsup_pr.cache import ImageGeometry
from radar_unsup_pr.testing import write_toy_foray
import radar_unsup_pr.train as T
from radar_unsup_pr.train import train_variant
from radar_unsup_pr.model import load_encoder, read_checkpoint

ROOT = Path(__file__).resolve().parents[1]
TINY = dict(cart_width=32, cart_resolution=2.0, channel_div=8, batch_size=4, threads=1, log_every=2,
            prefetch=2)


@pytest.fixture(scope='module')
def data(tmp_path_factory):
    d = tmp_path_factory.mktemp('forays')
    for k in range(2): write_toy_foray(d/f'toy{k}', n=48, seed=k, n_bins=800)
    return d


def tiny(tmp_path, **kw): return TINY | dict(cache_dir=str(tmp_path/'cache'), progress=False) | kw


def tiny_config(d, variant, tmp_path):
    return T.make_config(d, variant, **{k: v for k, v in tiny(tmp_path).items() if k != 'progress'})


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


def test_ranks_draw_different_instances(data, tmp_path):
    forays, caches = T.build_caches(tiny_config(data, 'vTR', tmp_path), progress=False)
    cfg = T.make_config(data, 'vTR', batch_size=4)
    s0, s1 = (T.make_sampler(cfg, forays, caches, T.Dist(rank=r, world=2)) for r in (0, 1))
    b0, b1 = s0.batch(0, 0), s1.batch(0, 0)
    pairs = lambda b: {(f, s) for f, s in zip(b.foray[:4], b.scan[:4])}
    assert not pairs(b0) & pairs(b1)


def test_resume_equals_straight(data, tmp_path):
    a = train_variant(data, 'vTR2', out=tmp_path/'a', epochs=2, **tiny(tmp_path))
    train_variant(data, 'vTR2', out=tmp_path/'b', epochs=1, **tiny(tmp_path))
    assert not (tmp_path/'b'/'DONE').read_text() == ''
    b = train_variant(data, 'vTR2', out=tmp_path/'b', epochs=2, resume=True, **tiny(tmp_path))
    assert a['global_step'] == b['global_step'] > 0
    wa = load_encoder(tmp_path/'a', 'cpu')[0].state_dict()
    wb = load_encoder(tmp_path/'b', 'cpu')[0].state_dict()
    for k in wa: torch.testing.assert_close(wa[k], wb[k], rtol=1e-5, atol=1e-6)
    again = train_variant(data, 'vTR2', out=tmp_path/'b', epochs=2, resume=True, **tiny(tmp_path))
    assert again.get('skipped')


def test_steps_cap_then_resume(data, tmp_path):
    r = train_variant(data, 'vT', out=tmp_path/'s', steps=3, **tiny(tmp_path))
    assert r['global_step'] == 3
    r = train_variant(data, 'vT', out=tmp_path/'s', steps=5, resume=True, **tiny(tmp_path))
    assert r['global_step'] == 5 and not r.get('skipped')


def test_no_pose_files(data, tmp_path, monkeypatch):
    "Training is unsupervised: it works with every pose file deleted and never touches `Foray.poses`."
    d = tmp_path/'nopose'; shutil.copytree(data, d)
    for f in d.iterdir():
        (f/'gps').mkdir(); (f/'gt').mkdir()
        for p in ('gps/ins.csv', 'gps/gps.csv', 'gt/radar_odometry.csv'): (f/p).write_text('garbage\n')
        for p in ('gps/ins.csv', 'gps/gps.csv', 'gt/radar_odometry.csv'): (f/p).unlink()
        shutil.rmtree(f/'gps'); shutil.rmtree(f/'gt')
    import radar_unsup_pr.forays as F
    def boom(self): raise AssertionError('the training path read poses')
    monkeypatch.setattr(F.Foray, 'poses', property(boom))
    r = train_variant(d, 'vTR2', out=tmp_path/'run', steps=3, **tiny(tmp_path))
    assert r['global_step'] == 3 and (tmp_path/'run'/'DONE').exists()


def test_short_foray(tmp_path):
    write_toy_foray(tmp_path/'short'/'s', n=20)                           # 4.75 s < 6 s
    with pytest.raises(RadarError, match='needs scans 6 s apart'):
        train_variant(tmp_path/'short', 'vTR2', out=tmp_path/'run', steps=2, **tiny(tmp_path))
    r = run_cli(tmp_path/'short', '--variant', 'vTR2', '--out', tmp_path/'cli',
                '--set', f'cache_dir={tmp_path/"cache"}', '--no-progress')
    assert r.returncode == 2 and 'needs scans 6 s apart' in r.stderr and 'Traceback' not in r.stderr


def test_missing_scans(data, tmp_path):
    d = tmp_path/'m'; shutil.copytree(data/'toy0', d/'toy0')
    sorted((d/'toy0'/'radar').glob('*.png'))[10].unlink()
    with pytest.raises(RadarError, match='missing'):
        train_variant(d, 'vTR2', out=tmp_path/'run', steps=2, **tiny(tmp_path))


def test_corrupt_scan_is_skipped(data, tmp_path):
    d = tmp_path/'c'; shutil.copytree(data/'toy0', d/'toy0')
    bad = sorted((d/'toy0'/'radar').glob('*.png'))[7]; bad.write_bytes(bad.read_bytes()[:300])
    with pytest.warns(UserWarning, match='skipped 1 corrupt'):
        r = train_variant(d, 'vTR2', out=tmp_path/'run', steps=4, **tiny(tmp_path))
    assert r['global_step'] == 4
    cfg = tiny_config(d, 'vTR2', tmp_path)
    s = T.make_sampler(cfg, *T.build_caches(cfg, progress=False))
    drawn = {int(x) for e in range(2) for k in range(s.steps_per_epoch) for x in s.batch(e, k).scan}
    assert 7 not in drawn


def test_nan_loss_keeps_last_checkpoint(data, tmp_path, monkeypatch):
    train_variant(data, 'vTR', out=tmp_path/'run', epochs=1, **tiny(tmp_path))
    before = (tmp_path/'run'/'checkpoint.pt').read_bytes()
    real = T.isif_loss
    monkeypatch.setattr(T, 'isif_loss', lambda z, t: real(z, t) * float('nan'))
    with pytest.raises(RadarError, match='loss became nan.*last good checkpoint stays'):
        train_variant(data, 'vTR', out=tmp_path/'run', epochs=2, resume=True, **tiny(tmp_path))
    assert (tmp_path/'run'/'checkpoint.pt').read_bytes() == before
    assert not list((tmp_path/'run').glob('*.tmp*'))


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


def test_checkpoint_holds_encoder_and_geometry(data, tmp_path):
    train_variant(data, 'vT', out=tmp_path/'run', steps=2, **tiny(tmp_path, cart_resolution=1.0, n_azimuths=200))
    ck = read_checkpoint(tmp_path/'run')
    assert {'encoder', 'geometry', 'model', 'optimizer', 'config', 'rng', 'sampler'} <= set(ck)
    assert ck['geometry'] == ImageGeometry(32, 1.0, n_azimuths=200).to_dict()
    enc = ck['encoder']
    assert {k: enc[k] for k in ('dim', 'channel_div', 'rgb', 'pool', 'head_bn', 'bn', 'input_norm')} == dict(
        dim=128, channel_div=8, rgb=False, pool='avg', head_bn=True, bn=True, input_norm='data')   # the quick profile
    assert 0 < enc['input_mean'] < 1 and enc['input_std'] > 0 and ck['run']['input_mean'] == enc['input_mean']


def test_bn_data_norm_cosine_resume_exactly(data, tmp_path, monkeypatch):
    "The new encoder and schedule settings: the input statistics are measured once and kept, resume stays exact."
    kw = tiny(tmp_path, bn=True, input_norm='data', lr=1e-3, warmup=3, schedule='cosine')
    a = train_variant(data, 'vTR2', out=tmp_path/'a', epochs=2, **kw)
    real = T.train_step
    def killed_in_epoch_1(run, x, e, s):
        if e == 1: raise KeyboardInterrupt
        return real(run, x, e, s)
    monkeypatch.setattr(T, 'train_step', killed_in_epoch_1)
    with pytest.raises(KeyboardInterrupt): train_variant(data, 'vTR2', out=tmp_path/'b', epochs=2, **kw)
    monkeypatch.setattr(T, 'train_step', real)
    b = train_variant(data, 'vTR2', out=tmp_path/'b', epochs=2, resume=True, **kw)
    assert a['global_step'] == b['global_step'] > 3
    ma, mb = load_encoder(tmp_path/'a', 'cpu')[0], load_encoder(tmp_path/'b', 'cpu')[0]
    assert ma.bn and ma.input_norm == 'data' and 0 < ma.input_mean < 1 and ma.input_std > 0
    assert (ma.input_mean, ma.input_std) == (mb.input_mean, mb.input_std)
    for k, v in ma.state_dict().items(): torch.testing.assert_close(v, mb.state_dict()[k], rtol=1e-5, atol=1e-6)
    lr = [float(r.split(',')[5]) for r in (tmp_path/'a'/'metrics.csv').read_text().splitlines()[1:]]
    assert lr[0] == pytest.approx(1e-3 / 3) and max(lr) == pytest.approx(1e-3, rel=0.05) and lr[-1] < 1e-4
    ha, hb = ([[float(v or 'nan') for v in r.split(',')[-4:]] for r in (tmp_path/x/'metrics.csv').read_text()
               .splitlines()[1:]] for x in 'ab')
    np.testing.assert_allclose(ha, hb, rtol=1e-3)                              # the same health, row by row


def test_collapse_warning(data, tmp_path, monkeypatch):
    "A collapsed embedding is a CollapseWarning at the end of the epoch; a healthy one is not."
    monkeypatch.setattr(T, 'collapse_reason', lambda h: 'mean cosine 0.99 > 0.8')
    with pytest.warns(T.CollapseWarning, match=r'vT, epoch 0, step \d+: the embedding has collapsed \(mean cosine'):
        train_variant(data, 'vT', out=tmp_path/'c', epochs=1, **tiny(tmp_path))
    monkeypatch.setattr(T, 'collapse_reason', lambda h: None)
    with warnings.catch_warnings():
        warnings.simplefilter('error', T.CollapseWarning)
        train_variant(data, 'vT', out=tmp_path/'h', epochs=1, **tiny(tmp_path))
