"""The platform's parameters: frozen, validated SI parameter groups and named platforms.

* :mod:`.groups` — :class:`~.groups.HullParams`, :class:`~.groups.TendonParams`,
  :class:`~.groups.HydroParams`, :class:`~.groups.SiteParams`, :class:`~.groups.NumericsParams`;
* :mod:`.config` — :class:`~.config.TLPConfig`, the groups together, with dotted ``replace``;
* :mod:`.presets` — named platforms (the paper's quarter-ISSC TLP, ...).

Imports only :mod:`tlp_env.base` (and numpy).
"""
