"""Structures with their own mass and stiffness (issue: soft robots), stepped implicitly.

* :mod:`.section`: layered cross-sections (bimorph, laminate) -> EA, EI, rho A;
* :mod:`.rod`: the geometrically exact planar rod (corotational Euler-Bernoulli elements);
* :mod:`.constraints`: clamps as exact constraints, with their reactions;
* :mod:`.integrator`: the generalised-alpha scheme with Newton iterations;
* :mod:`.modes`: natural frequencies and mode shapes in vacuum;
* :mod:`.sader`: Sader's (1998) hydrodynamic function of a rectangular beam in viscous fluid;
* :mod:`.build`: a case's ``[structure]`` section becomes these objects.

Everything here is NumPy/SciPy (a rod has a few hundred unknowns; the sparse direct solve
costs far less than one fluid step), so no kernel module is imported.
"""
