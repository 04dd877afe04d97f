"""File formats: TOML configs, NetCDF datasets, VTK snapshots, checkpoints."""
