"""Loaded by each worker of a local cluster (``LocalCluster(preload=...)``).

A Ctrl-C at the terminal reaches every process of the foreground group:
the workers ignore it, so that the batch's own process alone decides what
to keep and stops them (one summary, no traceback per worker)."""

import signal
import threading


def dask_setup(worker):
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)
