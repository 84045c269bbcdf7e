"""Utilities below every other layer (standard library only): files singav writes.

* :mod:`~singav.utils.outdir` — output folders that own only what they wrote;
* :mod:`~singav.utils.lockfile` — the lock of one output;
* :mod:`~singav.utils.private_files` — files written outside an output, in a per-user folder.
"""
