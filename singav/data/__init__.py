"""Data files of singav: DH tables, damping presets, reconstructed poses."""
