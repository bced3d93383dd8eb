"The simulator end to end: the CLI on a tiny world, read back with `Foray` and the SDK's way; refusals; interruption."
import json, os, signal, subprocess, sys, time
from pathlib import Path
import numpy as np, cv2, pytest
from radar_unsup_pr.core import RadarError
from radar_unsup_pr.forays import Foray, find_forays
from radar_unsup_pr.simulate import main, read_trajectory

TINY = ['--forays', '3', '--km', '0.15', '--junctions', '2', '--bins', '300', '--no-progress', '--workers', '1']

def test_cli_tiny_world(tmp_path):
    out = tmp_path / 'w'
    r = subprocess.run([sys.executable, '-m', 'radar_unsup_pr.simulate', str(out), *TINY], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    split = json.loads((out / 'split.json').read_text())
    assert split == {'train': ['train-00'], 'map': 'map', 'query': 'query'}
    meta = json.loads((out / 'world.json').read_text()); assert meta['seed'] == 0 and meta['sensor']['bins'] == 300
    fs = find_forays(out); assert [f.name for f in fs] == ['map', 'query', 'train-00']
    for f in fs:
        assert len(f) > 5 and (f.path / 'foray.json').is_file()
        scan = f[0]; assert scan.power.shape[1] == 300 and scan.power.dtype == np.uint8
        # the dataset SDK's way: grayscale PNG, 8 bytes time, 2 bytes encoder, 1 valid byte, then power
        img = cv2.imread(str(f.scan_path(0)), cv2.IMREAD_GRAYSCALE)
        ts = np.ascontiguousarray(img[:, :8]).view(np.int64)[:, 0]
        enc = np.ascontiguousarray(img[:, 8:10]).view(np.uint16)[:, 0]
        assert ts[0] == f.timestamps[0] and (np.diff(ts) > 0).all()
        np.testing.assert_allclose(enc / 5600 * 2 * np.pi, scan.azimuths, atol=1e-6)
        np.testing.assert_array_equal(img[:, 11:], scan.power)
        assert f.positions.shape == (len(f), 2) and np.isfinite(f.positions).all()
        ins = (f.path / 'gps' / 'ins.csv').read_text().splitlines()
        assert len(ins[0].split(',')) == 15 and len(ins[1].split(',')) == 15
        t_odo, p_odo = read_trajectory(f.path / 'gt' / 'radar_odometry.csv')
        assert len(t_odo) == len(f)
    # the same command gives the same scans (seeded), in another folder
    out2 = tmp_path / 'w2'
    main([str(out2), *TINY])
    a, b = find_forays(out)[0], find_forays(out2)[0]
    np.testing.assert_array_equal(a[3].power, b[3].power)

def test_town_changing_between_forays(tmp_path):
    "`--leaf-loss`, `--facade-change`, `--furniture-change`: recorded, and the forays see other towns than without them."
    flags = ['--leaf-loss', '1', '--facade-change', '0.5', '--furniture-change', '0.5']
    main([str(tmp_path / 'changed'), *TINY, *flags]); main([str(tmp_path / 'plain'), *TINY])
    meta = json.loads((tmp_path / 'changed' / 'world.json').read_text())['world']
    assert (meta['leaf_loss'], meta['facade_change'], meta['furniture_change']) == (1.0, 0.5, 0.5)
    assert json.loads((tmp_path / 'changed' / 'query' / 'foray.json').read_text())['world']['facade_change'] == 0.5
    a, b = find_forays(tmp_path / 'changed'), find_forays(tmp_path / 'plain')
    np.testing.assert_array_equal(a[0].timestamps, b[0].timestamps)       # the same drives ...
    assert (a[0][3].power != b[0][3].power).mean() > 0.001               # ... through another town

def test_console_script_exit_status(tmp_path):
    "The installed `rupr_simulate` exits 0 on success (a console script hands `main`'s value to `sys.exit`)."
    exe = Path(sys.executable).with_name('rupr_simulate')
    if not exe.is_file(): pytest.skip(f"no console script beside {sys.executable}")
    r = subprocess.run([str(exe), str(tmp_path / 'w'), *TINY], capture_output=True, text=True)
    assert r.returncode == 0 and r.stderr == '', (r.returncode, r.stderr)   # not the list of forays as an error
    assert len(find_forays(tmp_path / 'w')) == 3

def test_refuses_non_empty_out(tmp_path):
    out = tmp_path / 'w'
    out.mkdir()
    (out / 'something').write_text('x')
    r = subprocess.run([sys.executable, '-m', 'radar_unsup_pr.simulate', str(out), *TINY], capture_output=True, text=True)
    assert r.returncode != 0 and 'not empty' in r.stderr and '--force' in r.stderr
    assert (out / 'something').is_file()
    main([str(out), *TINY, '--force'])                   # writes beside a user's file and never removes it
    assert (out / 'something').read_text() == 'x' and len(find_forays(out)) == 3

@pytest.mark.parametrize('args, msg', [(['--forays', '0'], 'at least 3'), (['--forays', '2'], 'at least 3'),
                                       (['--km', '-1'], 'km'), (['--resolution', '0'], 'resolution'),
                                       (['--off', 'nonsense'], 'unknown sensor effect'),
                                       (['--leaf-loss', '-0.1'], 'leaf_loss must be in [0, 1]'),
                                       (['--max-range', '-1'], 'max_range must be > 0 m'),
                                       (['--bin-size', '0'], 'bin_size must be > 0 m')])
def test_bad_parameters(tmp_path, args, msg, capsys):
    out = tmp_path / 'w'
    with pytest.raises(SystemExit): main([str(out), *TINY, *args])
    assert msg in capsys.readouterr().err
    assert not out.exists() or not any(out.iterdir())          # nothing was written

def test_bad_trajectory_and_unwritable_out(tmp_path, capsys):
    bad = tmp_path / 'traj.csv'; bad.write_text('a,b,c\n1,2,3\n4,5,6\n')
    with pytest.raises(SystemExit): main([str(tmp_path / 'w'), '--trajectory', str(bad), '--no-progress'])
    assert 'unknown trajectory format' in capsys.readouterr().err
    f = tmp_path / 'file'; f.write_text('x')
    with pytest.raises(SystemExit): main([str(f / 'sub'), *TINY])
    assert 'cannot be written' in capsys.readouterr().err

def test_interrupted_run_leaves_no_complete_foray(tmp_path):
    out = tmp_path / 'w'
    p = subprocess.Popen([sys.executable, '-m', 'radar_unsup_pr.simulate', str(out), '--forays', '3', '--km', '0.6',
                          '--junctions', '3', '--bins', '600', '--no-progress', '--workers', '1'],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 60
    while time.time() < deadline and not list(out.glob('.*.partial/radar/*.png')): time.sleep(0.05)
    os.kill(p.pid, signal.SIGKILL); p.wait()
    partial = list(out.glob('.*.partial'))
    assert partial, "the run should have been interrupted while writing"
    with pytest.raises(RadarError): find_forays(out)           # no complete foray
    with pytest.raises(RadarError): Foray(partial[0])          # and the partial one does not open

def test_simulate_along_ins_csv(tmp_path):
    "A user's own route: simulate along the INS of a simulated foray; the new foray follows it."
    out = tmp_path / 'w'; main([str(out), *TINY])
    q = Foray(out / 'query')
    main([str(tmp_path / 'along'), '--trajectory', str(q.path / 'gps' / 'ins.csv'), '--max-scans', '5',
          '--bins', '200', '--no-progress', '--workers', '1'])
    a = Foray(tmp_path / 'along' / 'along')
    assert len(a) == 5 and a[0].power.shape == (400, 200) or a[0].power.shape == (399, 200)
    t, p = read_trajectory(q.path / 'gps' / 'ins.csv')
    exp = np.stack([np.interp(a.timestamps, t, p[:, 0]), np.interp(a.timestamps, t, p[:, 1])], 1)
    assert np.hypot(*(a.positions - exp).T).max() < 0.5          # same place, up to the INS noise
