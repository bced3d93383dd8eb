"""Approximate search through PlaceDatabase(index=...): agreement with exact search, saving and reopening, bad input."""
import json
import numpy as np
import pytest

from radar_unsup_pr.core import RadarError
from radar_unsup_pr.database import PlaceDatabase
from radar_unsup_pr.index import APPROX_MIN, build_index, index_kind, load_index, route_embeddings


@pytest.fixture(scope='module')
def data():
    emb = route_embeddings(20_000, 64, seed=4)
    rng = np.random.default_rng(0)
    q = emb[rng.integers(0, len(emb), 1000)] + rng.normal(size=(1000, 64)).astype(np.float32) * 0.005
    n = len(emb)
    return emb, q / np.linalg.norm(q, axis=1, keepdims=True), np.arange(n, dtype=np.int64) * 250_000, \
        np.stack([np.arange(n, dtype=float), np.zeros(n)], 1)


def test_default_and_auto_are_the_exact_engines(data):
    emb, q, ts, xy = data
    base = PlaceDatabase(emb, ts, xy).query(q, k=5)
    for index in ('auto', 'exact'):
        m = PlaceDatabase(emb, ts, xy, index=index).query(q, k=5)
        np.testing.assert_array_equal(m.indices, base.indices)
        np.testing.assert_array_equal(m.distances, base.distances)   # bit-identical: the same engine


@pytest.mark.parametrize('kind', ['ivf', 'hnsw'])
def test_approximate_agrees_and_reopens(data, kind, tmp_path):
    emb, q, ts, xy = data
    exact = PlaceDatabase(emb, ts, xy).query(q, k=1)
    db = PlaceDatabase(emb, ts, xy, 'map', 'ck', index=kind)
    m = db.query(q, k=3)
    assert np.mean(m.indices[:, 0] == exact.indices[:, 0]) >= 0.99
    np.testing.assert_allclose(m.xy, xy[m.indices])
    db.save(tmp_path/'db')
    meta = json.loads((tmp_path/'db'/'database.json').read_text())
    assert meta['index'] == kind and (tmp_path/'db'/'index.faiss').is_file()
    back = PlaceDatabase.load(tmp_path/'db')
    assert back.index_kind == kind and back.place_index.params == db.place_index.params
    np.testing.assert_array_equal(back.query(q, k=3).indices, m.indices)
    assert repr(back).endswith(f'index {kind})')


def test_saved_without_index_stays_without(data, tmp_path):
    emb, q, ts, xy = data
    PlaceDatabase(emb[:500], ts[:500], xy[:500]).save(tmp_path/'plain')
    assert 'index' not in json.loads((tmp_path/'plain'/'database.json').read_text())
    assert not (tmp_path/'plain'/'index.faiss').exists()
    assert PlaceDatabase.load(tmp_path/'plain').index_kind is None


def test_rule():
    assert index_kind(APPROX_MIN - 1) == 'exact' and index_kind(APPROX_MIN) == 'ivf'
    ix = build_index(route_embeddings(3000, 16), 'ivf', breadth=3)
    assert ix.params == {'nlist': 76, 'breadth': 3}   # 4 sqrt(3000) -> 256, capped at 3000 // 39


def test_bad_input(data, tmp_path):
    emb, q, ts, xy = data
    with pytest.raises(RadarError, match='database is empty'): PlaceDatabase(np.zeros((0, 64)), ts[:0], xy[:0], index='ivf')
    with pytest.raises(RadarError, match='NaN'): build_index(np.full((10, 4), np.nan))
    with pytest.raises(RadarError, match="unknown kind 'annoy'"): PlaceDatabase(emb, ts, xy, index='annoy')
    with pytest.raises(RadarError, match='no saved index here'): load_index(tmp_path/'none.faiss')
