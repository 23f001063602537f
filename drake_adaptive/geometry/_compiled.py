"""The one way this package compiles an inner loop with numba."""

import numba


def compiled(function):
    """``numba.njit(nogil=True)`` with the on-disk cache when numba can find
    somewhere to write it (the package's ``__pycache__``, ``$HOME/.cache``
    or ``$NUMBA_CACHE_DIR``), without when it cannot (a system install run
    by a service account): then each process compiles again, about a second,
    rather than failing at import with "no locator available".

    No fallback to a shared temporary folder: numba's cache files are
    pickles, and loading them from a folder another user can write would
    run that user's code."""
    try:
        return numba.njit(cache=True, nogil=True)(function)
    except RuntimeError as error:
        if "no locator available" not in str(error):
            raise
        return numba.njit(nogil=True)(function)
