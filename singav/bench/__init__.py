"""``singav bench``: timing, flop counts, stress and QP-plugin studies of every solver."""
