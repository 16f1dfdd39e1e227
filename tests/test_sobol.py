"""Our scrambled Sobol' points are scipy's, bit for bit, and need no scipy.stats."""

import subprocess
import sys

import numpy as np
import pytest
from scipy.stats import qmc

from synverify.search import sobol
from synverify.search.sobol import scrambled_sobol

SEEDS = (0, 1, 2, 7, 12345, 2**31 - 1, 2**40 + 3)


@pytest.mark.parametrize("d", [1, 2, 3, 5, 8, 21, 64])
@pytest.mark.parametrize("m", [0, 1, 5, 13])
def test_bit_identical_to_scipy(d, m):
    for seed in SEEDS:
        ours = scrambled_sobol(d, m, seed)
        theirs = qmc.Sobol(d, scramble=True, seed=seed).random_base2(m)
        assert ours.dtype == theirs.dtype and np.array_equal(ours, theirs), (d, m, seed)


def test_numpy_integer_seed_and_every_d_up_to_64():
    for d in range(1, 65):
        seed = np.int64(d)
        assert np.array_equal(scrambled_sobol(d, 4, seed),
                              qmc.Sobol(d, scramble=True, seed=seed).random_base2(4)), d


def test_without_the_data_file_scipy_computes_them(monkeypatch):
    expected = scrambled_sobol(5, 6, 3)
    monkeypatch.setattr(sobol, "_direction_file", lambda: None)
    sobol._joe_kuo.cache_clear()
    try:
        assert sobol._joe_kuo() is None
        assert np.array_equal(scrambled_sobol(5, 6, 3), expected)
    finally:
        sobol._joe_kuo.cache_clear()


def test_out_of_range():
    with pytest.raises(ValueError):
        scrambled_sobol(2, sobol.BITS + 1, 0)
    with pytest.raises(ValueError):
        scrambled_sobol(qmc.Sobol.MAXDIM + 1, 0, 0)


def test_sobol_box_does_not_import_scipy_stats():
    code = ("import sys\n"
            "from synverify.search.sampling import sobol_box\n"
            "Z = sobol_box([0, -1, 2], [1, 1, 5], 100, 4)\n"
            "assert Z.shape == (128, 3), Z.shape\n"
            "print('scipy.stats' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"
