"""The core: the shared vocabulary and the problem.

Contacts and grasps (:mod:`.contact`, :mod:`.grasp`), the force problem (:mod:`.problem`),
its answer and certificate (:mod:`.solution`; :mod:`._kkt` and :mod:`._multipliers` are its
private parts), the input checks (:mod:`.checks`) and the conic form (:mod:`.conic_form`), the
one place that turns a problem into constraint blocks. The core knows nothing of hands,
scenarios, files or plots, and imports no solver.
"""
