"""fracpack: dense random packings of power-law polydisperse disks and their fractal exponents."""

import os as _os

__version__ = "0.1.0"


def _numba_threads_error() -> str | None:
    """numba reads NUMBA_NUM_THREADS when it is first imported and fails with a traceback
    on 0 or abc: such a value is taken out of the environment here, before any numba
    import, and its sentence kept for the command line to refuse with (exit 2)."""
    text = _os.environ.get("NUMBA_NUM_THREADS", "")
    try:
        if not text.strip() or float(text) >= 1 and float(text).is_integer():
            return None
    except ValueError:
        pass
    del _os.environ["NUMBA_NUM_THREADS"]
    return (f"NUMBA_NUM_THREADS = {text!r} must be a whole number of threads >= 1; unset it "
            f"(numba then uses every core) or set e.g. NUMBA_NUM_THREADS=2")


#: why the environment cannot run fracpack's kernels (None: it can); see _numba_threads_error
ENVIRONMENT_ERROR = _numba_threads_error()
