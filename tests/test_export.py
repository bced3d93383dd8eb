"rupr_export end to end: ONNX through onnxruntime and TorchScript through torch.jit.load give PyTorch's embeddings."
import json, os, subprocess, sys
from pathlib import Path
import numpy as np, pytest, torch
import onnx, onnxruntime as ort
from radar_unsup_pr.core import shared_data
from radar_unsup_pr.model import load_encoder
from radar_unsup_pr.embed import scan_images
from radar_unsup_pr.export import random_run, META_KEY
from radar_unsup_pr.radar import load_scan

DATA = shared_data()
ENV = dict(os.environ, PYTHONPATH=os.pathsep.join([str(Path(__file__).parents[1]), os.environ.get('PYTHONPATH', '')]))

def rupr_export(*args):
    return subprocess.run([sys.executable, '-m', 'radar_unsup_pr.export', *map(str, args)], capture_output=True,
                          text=True, env=ENV)

def scans_of_every_sensor():
    if DATA is None: return []
    o = DATA/'other-sensors'
    return [load_scan(sorted((DATA/'oxford-sample').glob('*/radar/*.png'))[0], sensor='oxford'),
            load_scan(o/'mulran-kaist03'/'000000.png', sensor='mulran'),
            load_scan(o/'boreas-rt'/'test_frame.png', sensor='boreas-rt'),
            load_scan(o/'radiate-tiny-foggy'/'Navtech_Polar'/'000001.png', sensor='radiate')]

@pytest.fixture(scope='module', params=[('quick', {}), ('quick', dict(turns=2)), ('paper', dict(channel_div=8))],
                ids=['quick', 'quick-half-turn', 'paper-256px'])
def run_dir(request, tmp_path_factory):
    profile, kw = request.param
    return random_run(tmp_path_factory.mktemp('run')/profile, profile, seed=3, **kw)

def images_for(geometry, n=4):
    W = geometry.cart_width
    synthetic = torch.from_numpy(np.random.default_rng(1).random((n, 1, W, W), np.float32))
    real = scans_of_every_sensor()
    return torch.cat([synthetic, scan_images(real, geometry)]) if real else synthetic

def test_onnx_with_onnxruntime(run_dir, tmp_path):
    out = tmp_path/'enc.onnx'
    r = rupr_export(run_dir, '--format', 'onnx', '--out', out)
    assert r.returncode == 0, r.stderr
    model, g = load_encoder(run_dir, 'cpu')
    meta = json.loads({p.key: p.value for p in onnx.load(str(out)).metadata_props}[META_KEY])
    assert (meta['cart_width'], meta['cart_resolution'], meta['dim']) == (g.cart_width, g.cart_resolution, model.dim)
    assert meta['max_range'] == g.max_range and meta['bin_size'] == g.bin_size and meta['n_azimuths'] == 400
    x = images_for(g)
    if DATA is None: print("real scans skipped: ../shared/data is absent")
    sess = ort.InferenceSession(str(out), providers=['CPUExecutionProvider'])
    got = sess.run(None, {'images': x.numpy()})[0]
    with torch.no_grad(): ref = model(x).numpy()
    assert got.shape == ref.shape and np.abs(got - ref).max() < 1e-5

def test_torchscript_with_jit_load(run_dir, tmp_path):
    out = tmp_path/'enc.pt'
    r = rupr_export(run_dir, '--format', 'torchscript', '--out', out)
    assert r.returncode == 0, r.stderr
    assert f"wrote {out} (torchscript)" in r.stdout
    model, g = load_encoder(run_dir, 'cpu')
    extra = {META_KEY + '.json': ''}
    ts = torch.jit.load(str(out), map_location='cpu', _extra_files=extra)
    assert json.loads(extra[META_KEY + '.json'])['cart_width'] == g.cart_width
    x = images_for(g)
    with torch.no_grad(): got, ref = ts(x).numpy(), model(x).numpy()
    assert np.abs(got - ref).max() < 1e-5

@pytest.mark.parametrize('args, message', [
    (['{run}', '--format', 'tflite', '--out', '{tmp}/e'], "--format: 'tflite'; use 'onnx' or 'torchscript'"),
    (['{run}', '--format', 'onnx'], "--out FILE is required"),
    (['{tmp}/nope', '--out', '{tmp}/e.onnx'], "{tmp}/nope: no such checkpoint"),
    (['{tmp}/junk.pt', '--out', '{tmp}/e.onnx'], "{tmp}/junk.pt: unreadable checkpoint"),
])
def test_bad_input_one_line_error(tmp_path, args, message):
    (tmp_path/'junk.pt').write_bytes(b'not a checkpoint')
    run = random_run(tmp_path/'run')
    f = lambda s: s.format(run=run, tmp=tmp_path)
    r = rupr_export(*map(f, args))
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('rupr_export: error: ') and f(message) in lines[0], r.stderr

def test_help_lists_the_options():
    r = rupr_export('--help')
    assert r.returncode == 0 and '--format' in r.stdout and '--out' in r.stdout and 'onnx' in r.stdout

def test_int8_end_to_end_and_its_fidelity_guard(tmp_path):
    "--int8 writes a file ONNX Runtime opens; --min_cosine above 1 refuses it, in one line, leaving no file."
    from radar_unsup_pr.testing import write_toy_foray
    run, cal = random_run(tmp_path/'run'), write_toy_foray(tmp_path/'cal', n=8, n_bins=1100)
    r = rupr_export(run, '--int8', '--calibration', cal, '--calibration_scans', 4, '--out', tmp_path/'i8.onnx')
    assert r.returncode == 0, r.stderr
    meta = json.loads({p.key: p.value for p in onnx.load(str(tmp_path/'i8.onnx')).metadata_props}[META_KEY])
    assert meta['precision'] == 'int8' and meta['calibration']['scans'] == 4
    r = rupr_export(run, '--int8', '--calibration', cal, '--min_cosine', 1.01, '--out', tmp_path/'no.onnx')
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and 'below 1.01' in lines[0], r.stderr
    assert not (tmp_path/'no.onnx').exists()
