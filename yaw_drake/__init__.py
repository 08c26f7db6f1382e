"""yaw_drake: a Drake model of a business jet's rudder control system (``yaw-drake --help``)."""

__version__ = "0.1.0"        # as pyproject.toml; cli.version() prefers the installed metadata
