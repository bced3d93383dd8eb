"""Other sensors end to end: the real excerpts of each dataset, their folder layouts, simulated forays of a preset,
refusals."""
import os, subprocess, sys
from pathlib import Path
import numpy as np, cv2, pytest
from radar_unsup_pr.core import RadarError, shared_data
from radar_unsup_pr.sensors import SENSORS, get_sensor
from radar_unsup_pr.radar import load_scan, save_scan
from radar_unsup_pr.radar import RadarScan
from radar_unsup_pr.forays import Foray, find_forays
from radar_unsup_pr.cache import ImageGeometry
from radar_unsup_pr.embed import scan_images

DATA = shared_data()
need_data = pytest.mark.skipif(DATA is None, reason="../shared/data (real scans of other datasets) is absent")
ENV = dict(os.environ, PYTHONPATH=os.pathsep.join([str(Path(__file__).parents[1]), os.environ.get('PYTHONPATH', '')]))

def run(*args):
    return subprocess.run([sys.executable, '-m', *map(str, args)], capture_output=True, text=True, env=ENV)

def real_files():
    o = DATA/'other-sensors'
    return {'oxford': sorted((DATA/'oxford-sample').glob('*/radar/*.png'))[0],
            'mulran': o/'mulran-kaist03'/'000000.png', 'boreas-rt': o/'boreas-rt'/'test_frame.png',
            'radiate': o/'radiate-tiny-foggy'/'Navtech_Polar'/'000001.png'}

@need_data
@pytest.mark.parametrize('name', ['oxford', 'mulran', 'boreas-rt', 'radiate'])
def test_real_scan_geometry_times_and_image(name):
    s, scan = SENSORS[name], load_scan(real_files()[name], sensor=name)
    assert scan.power.shape == (s.azimuths, s.bins) and scan.power.dtype == np.uint8
    assert scan.resolution == s.resolution
    assert (np.diff(scan.azimuths) > 0).all() and 0 <= scan.azimuths[0] < 0.02 and scan.azimuths[-1] > 6.2
    t = scan.timestamps
    assert (np.diff(t) >= 0).all() and 1.5e15 < t[0] < 1.8e15                 # microseconds, 2017 to 2027
    assert 0.2e6 < t[-1] - t[0] < 0.26e6                                       # one revolution at 4 Hz
    p = scan.power.astype(np.float32)
    assert 2 < p.mean() < 80 and p.std() > 5 and p.max() > 100                 # a noise floor with bright returns
    near, far = p[:, :int(20 / s.resolution)].mean(), p[:, -int(20 / s.resolution):].mean()
    assert near > far                                                          # returns fade with range

@need_data
def test_mulran_radiate_timestamps_files():
    rad = Foray(DATA/'other-sensors'/'radiate-tiny-foggy')
    assert rad.layout == 'radiate' and rad.sensor.name == 'radiate' and len(rad) == 18
    assert rad.timestamps[0] == 1574859771744660 and 0.2 < np.diff(rad.timestamps).mean() / 1e6 < 0.3
    assert rad[5].time == rad.timestamps[5]
    m = [load_scan(DATA/'other-sensors'/'mulran-kaist03'/f'{k:06d}.png', sensor='mulran').time for k in (0, 1, 10)]
    k = np.diff(m) / 0.25e6                                                    # whole revolutions at 4 Hz apart
    np.testing.assert_allclose(k, np.round(k), atol=0.02)
    assert round(k[0]) == 1 and k[1] > 1

@need_data
def test_cross_sensor_images_share_the_metric_scale():
    "At 0.5 m per pixel every sensor's image is dark exactly beyond its own range: RADIATE at 100 m, Oxford at 163 m."
    scans = {n: load_scan(f, sensor=n) for n, f in real_files().items()}
    g = ImageGeometry(720, 0.5)
    imgs = {n: scan_images(s, g)[0, 0].numpy() for n, s in scans.items()}
    assert {im.shape for im in imgs.values()} == {(720, 720)}
    c = (np.arange(720) - 359.5) * 0.5
    r = np.hypot(*np.meshgrid(c, c))
    for n, im in imgs.items():
        reach = SENSORS[n].max_range
        assert im[(r > reach + 2) & (r < 178)].max(initial=0) == 0, n
        assert im[(r > 10) & (r < min(reach, 178) - 5)].mean() > 0.02, n

def test_width_mismatch_names_file_and_geometry(tmp_path):
    s = SENSORS['oxford']
    scan = load_scan(save_scan(tmp_path/'1547131046606586.png', _fake_scan(300)))
    assert scan.power.shape == (400, 300)                                      # no preset: any width, as always
    with pytest.raises(RadarError, match=r"1547131046606586.png: a 400 x 311 image does not match the sensor "
                                         r"'oxford'.*expected 400 x 3779 .* or 3768 x 400"):
        load_scan(tmp_path/'1547131046606586.png', sensor='oxford')
    with pytest.raises(RadarError, match=r"x.png: unknown sensor 'sonar'; known presets: oxford, mulran, boreas, "
                                         r"boreas-rt, radiate"):
        load_scan(tmp_path/'x.png', sensor='sonar')

def _fake_scan(bins, seed=0):
    rng = np.random.default_rng(seed)
    az = (np.arange(400) * 14 / 5600 * 2 * np.pi).astype(np.float32)
    return RadarScan(1547131046606586 + np.arange(400, dtype=np.int64) * 625, az, np.ones(400, bool),
                     rng.integers(0, 255, (400, bins), dtype=np.uint8))

def test_foray_of_a_preset_refuses_scans_of_another_width(tmp_path):
    f = tmp_path/'drive'; (f/'radar').mkdir(parents=True)
    t = 1547131046606586
    save_scan(f/'radar'/f'{t}.png', _fake_scan(576))
    (f/'radar.timestamps').write_text(f'{t} 1\n')
    assert Foray(f, sensor='radiate')[0].power.shape == (400, 576)
    with pytest.raises(RadarError, match=rf"{t}.png: a 400 x 587 image does not match the sensor 'mulran'.*3360 bins"):
        Foray(f, sensor='mulran')[0]

def test_unknown_sensor_command_line(tmp_path):
    r = run('radar_unsup_pr.simulate', tmp_path/'w', '--sensor', 'sonar', '--no-progress')
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == ["rupr_simulate: error: --sensor: unknown sensor 'sonar'; "
                                             "known presets: oxford, mulran, boreas, boreas-rt, radiate"]
    r = run('radar_unsup_pr.simulate', tmp_path/'w', '--sensor', 'radiate', '--bins', '300')
    assert r.returncode == 2 and "--bins 300 contradicts the sensor 'radiate'" in r.stderr

@pytest.fixture(scope='module')
def radiate_world(tmp_path_factory):
    out = tmp_path_factory.mktemp('sim')/'radiate'
    r = run('radar_unsup_pr.simulate', out, '--sensor', 'radiate', '--forays', '3', '--km', '0.15',
            '--junctions', '2', '--no-progress', '--workers', '1')
    assert r.returncode == 0, r.stderr
    return out

def test_simulated_preset_reads_back_and_evaluates(radiate_world, tmp_path):
    fs = find_forays(radiate_world)
    assert [f.name for f in fs] == ['map', 'query', 'train-00'] and {f.sensor.name for f in fs} == {'radiate'}
    img = cv2.imread(str(fs[0].scan_path(0)), cv2.IMREAD_UNCHANGED)
    assert img.shape == (400, 11 + 576)                                        # the Oxford layout, RADIATE's geometry
    assert fs[0][0].resolution == SENSORS['radiate'].resolution
    r = run('radar_unsup_pr.evaluate', '--baseline', 'raw', '--map', radiate_world/'map',
            '--query', radiate_world/'query', '--out', tmp_path/'ev', '--quiet', '--no-figures',
            '--cart-width', '64', '--cart-resolution', '2', '--cache-dir', tmp_path/'cache')
    assert r.returncode == 0, r.stderr
    assert 'Recall@1' in r.stdout

@need_data
def test_map_query_preset_mismatch(tmp_path):
    q = DATA/'other-sensors'/'radiate-tiny-foggy'
    m = DATA/'oxford-sample'/'2019-01-10-14-36-48-radar-oxford-10k-partial'
    r = run('radar_unsup_pr.evaluate', '--baseline', 'raw', '--map', m, '--query', q, '--out', tmp_path/'ev',
            '--quiet')
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith(f"rupr_evaluate: error: {q}: the query is from the sensor 'radiate'")
    assert "576 bins of 0.173611 m" in lines[0] and "3768 bins of 0.0432 m" in lines[0] and str(m) in lines[0]
