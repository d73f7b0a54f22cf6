import os

# one BLAS thread for tiny matrices (see graspforce.threads); set before numpy loads it
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MPLBACKEND", "Agg")

import matplotlib

from graspforce.threads import limit_blas_threads

matplotlib.use("Agg")
limit_blas_threads(1)


def pytest_configure(config):
    # long property and family sweeps; deselect with -m "not slow"
    config.addinivalue_line("markers", "slow: a long sweep (deselect with -m 'not slow')")
