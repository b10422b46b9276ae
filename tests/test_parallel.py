import pytest

from anklegait.parallel import parallel_map


def _square(x: int) -> int:
    return x * x


@pytest.mark.parametrize("backend", ["serial", "process"])
def test_order_is_kept(backend):
    assert parallel_map(_square, range(7), backend=backend, workers=2) == [x * x for x in range(7)]


def test_unknown_backend():
    with pytest.raises(ValueError, match="backend"):
        parallel_map(_square, [1], backend="mpi")
