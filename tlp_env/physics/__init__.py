"""The physics of the coupled tendon-hull model: numpy, scipy and numba only.

* :mod:`.layout` — names of the slots in the flat arrays the kernels take.
* :mod:`.kernels` — compiled per-step code: kinematics, forces, time step.
* :mod:`.model` — packs a configuration and a sea state into kernel arrays; the state.
* :mod:`.statics` — static equilibrium by Newton's method on the same forces.
* :mod:`.linear` — natural modes of the model linearised about its static state.
"""
