"""Other sensors end to end: a simulated foray of a preset read back and evaluated, a map and a query of different
sensors, and refusals (a scan of another width, an unknown sensor, contradicting flags)."""
import os, subprocess, sys
from pathlib import Path
import cv2, pytest
from radar_unsup_pr.core import shared_data
from radar_unsup_pr.sensors import SENSORS
from radar_unsup_pr.forays import find_forays

DATA = shared_data()
need_data = pytest.mark.skipif(DATA is None, reason="../shared/data (real scans of other datasets) is absent")
ENV = dict(os.environ, PYTHONPATH=os.pathsep.join([str(Path(__file__).parents[1]), os.environ.get('PYTHONPATH', '')]))

def run(*args):
    return subprocess.run([sys.executable, '-m', *map(str, args)], capture_output=True, text=True, env=ENV)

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
