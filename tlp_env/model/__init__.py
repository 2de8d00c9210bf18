"""The model set-up: a configuration and a sea state made into kernel arrays, and runs.

This layer joins :mod:`tlp_env.params` and :mod:`tlp_env.sea` to the compiled kernels of
:mod:`tlp_env.physics` (which import nothing of ours):

* :mod:`.build` — :func:`~.build.build_model`, the one set-up path (simulate, env, campaigns);
* :mod:`.model` — :class:`~.model.Model` (the packed arrays) and :class:`~.model.SimState`;
* :mod:`.timestep` — the stable and wave-resolving time steps;
* :mod:`.linear` — natural modes of the model linearised about its static state;
* :mod:`.simulate` — the public :func:`~tlp_env.simulate` and :func:`~tlp_env.static_equilibrium`.
"""
