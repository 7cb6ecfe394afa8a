"""carrt's Hydra plugins: its launchers and its sweeper (Hydra finds plugins in the
`hydra_plugins` namespace). They import carrt only when they run, since Hydra imports every
plugin module whenever it scans for plugins."""
