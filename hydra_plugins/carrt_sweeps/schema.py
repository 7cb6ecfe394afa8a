"""carrt's config schema in Hydra's ConfigStore, registered whenever Hydra scans its plugins
(as Hydra's own plugins register theirs), so that every process that composes has it."""

try:
    from carrt.schema import register
except ImportError:  # another checkout of carrt on the path, from before the schema
    pass
else:
    register()
