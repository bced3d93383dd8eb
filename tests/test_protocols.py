"""rupr_evaluate --protocol over a dataset folder, end to end on tiny synthetic forays laid out under the real names."""
import json
from pathlib import Path
import numpy as np
import pytest

from radar_unsup_pr.testing import write_toy_foray, write_toy_ins
from radar_unsup_pr.forays import Foray
from radar_unsup_pr.protocols import OPEN_RADVLAD_FORAYS
from radar_unsup_pr.evaluate import main

N = 30  # scans per toy foray, 1 m apart
SMALL = ['--cart-width', '64', '--cart-resolution', '1', '--quiet', '--baseline', 'raw']


def toy(root, name, k, off=0.0):
    "A toy foray at ROOT/NAME along the same street (the last third `off` metres to the side)."
    f = Foray(write_toy_foray(root/name, n=N, n_bins=400, seed=k % 2, t0=1_547_000_000_000_000 + k * 10**10))
    xy = np.stack([np.arange(N) * 1.0, np.zeros(N)], 1)
    xy[2 * N // 3:, 1] = off
    write_toy_ins(f.path, f.timestamps, xy)
    return f


@pytest.fixture(scope='module')
def oxford(tmp_path_factory):
    "Three of Open-RadVLAD's forays (one as Oxford's download names it), RadarLoc's pair among them."
    root = tmp_path_factory.mktemp('oxford')
    toy(root, '2019-01-15-13-06-37-radar-oxford-10k', 0)
    toy(root, '2019-01-18-14-14-42', 1, off=30.0)       # the last third 30 m off: RadarLoc drops those queries
    toy(root, OPEN_RADVLAD_FORAYS[0], 2)
    return root


def run(data, out, protocol, cache):
    assert main(['--protocol', protocol, '--data', str(data), '--out', str(out), '--cache-dir', str(cache), *SMALL]) is None
    return json.loads((out/'summary.json').read_text())


def test_open_radvlad(oxford, tmp_path, capsys):
    s = run(oxford, tmp_path/'orv', 'open-radvlad', tmp_path/'cache')
    test = capsys.readouterr()
    assert s['pairs'] == 6                                   # every ordered pair of the three found
    assert len(s['missing']) == 27 and '2019-01-10-12-32-52' in s['missing']
    assert '27 of the protocol' in test.err
    assert s['figure'] == 'median Recall@1 over pairs' and s['lo'] <= s['estimate'] <= s['hi']
    rows = (tmp_path/'orv'/'pairs.csv').read_text().splitlines()
    assert len(rows) == 7 and rows[0].startswith('map,query,queries,dropped')
    m = json.loads((tmp_path/'orv'/'pairs'/'2019-01-18-14-14-42_against_2019-01-15-13-06-37'/'metrics.json').read_text())
    assert m['n_queries'] == N // 10 and m['protocol']['query_stride'] == 10 and m['n_dropped'] == 0
    assert 'median Recall@1 over pairs' in (tmp_path/'orv'/'summary.md').read_text()


def test_radarloc_drops_far_queries(oxford, tmp_path):
    s = run(oxford, tmp_path/'rl', 'radarloc', tmp_path/'cache')
    assert s['pairs'] == 1 and s['missing'] == []
    m = json.loads((tmp_path/'rl'/'pairs'/'2019-01-18-14-14-42_against_2019-01-15-13-06-37'/'metrics.json').read_text())
    assert m['n_dropped'] == N // 3 and m['n_queries'] == N - N // 3
    assert m['radius'] == 5.0 and m['protocol']['drop_beyond'] == 20.0


def test_mulran_and_bad_input(tmp_path, capsys):
    root = tmp_path/'mulran'
    for k, n in enumerate(('KAIST01', 'KAIST02', 'Sejong01')): toy(root, n, k)
    s = run(root, tmp_path/'mr', 'mulran', tmp_path/'cache')
    assert s['pairs'] == 1 and set(s['missing']) == {'Sejong02', 'Riverside01', 'Riverside02'}
    assert s['figure'] == 'median maximum F1 over pairs'
    for argv, msg in ((['--protocol', 'kitti', '--data', str(root)], "unknown protocol 'kitti'"),
                      (['--protocol', 'radarloc', '--data', str(root)], "none of protocol radarloc's pairs"),
                      (['--data', str(root)], '--data needs --protocol'),
                      ([], 'give --map and --query')):
        with pytest.raises(SystemExit) as ex: main([*argv, '--out', str(tmp_path/'x'), *SMALL])
        assert ex.value.code == 2 and msg in capsys.readouterr().err, msg
    assert not (tmp_path/'x').exists()


def test_reproduce_protocol_flag(tmp_path, monkeypatch):
    "`rupr_reproduce --protocol NAME --train-seeds N` reach the experiment; without them, the paper's protocol and one seed."
    import radar_unsup_pr.reproduce as rp
    from radar_unsup_pr.metrics import PAPER_PROTOCOL
    from radar_unsup_pr.protocols import PROTOCOLS
    seen = []
    def fake(data, split, profile, out, *args, protocol=None, train_seeds=None, **kw):
        seen.append((protocol, train_seeds))
        Path(out).mkdir(parents=True, exist_ok=True)
        (Path(out)/'results.md').write_text('| model |\n')
        if train_seeds > 1:   # what the command prints after several seeds
            for f in rp.SEED_FILES[1::2]: (Path(out)/f).write_text(f'{f}\n')
    monkeypatch.setattr(rp, 'reproduce', fake)
    rp.main(['--out', str(tmp_path/'a'), '--quiet'])
    rp.main(['--out', str(tmp_path/'b'), '--protocol', 'radarloc', '--train-seeds', '3', '--quiet'])
    assert seen == [(PAPER_PROTOCOL, 1), (PROTOCOLS['radarloc'], 3)]
    with pytest.raises(SystemExit) as ex: rp.main(['--out', str(tmp_path/'c'), '--protocol', 'kitti', '--quiet'])
    assert ex.value.code == 2
