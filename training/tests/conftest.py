import os
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)


@pytest.fixture(scope="session")
def shards_dir(tmp_path_factory):
    from training import fake_shards

    d = tmp_path_factory.mktemp("fake_shards")
    fake_shards.make(str(d), n_train=48, n_val=16, n_test=0, seed=3)
    return str(d)
