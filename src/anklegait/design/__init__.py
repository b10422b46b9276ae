"""The SEA as one design: the flow that joins the simulated loop (:mod:`anklegait.control`,
:mod:`anklegait.sim`) and the spring FEA (:mod:`anklegait.spring`).

Load spectrum from the field test (:mod:`.loads`, counted by :mod:`.rainflow`), the stack
stiffness from the energy curve (:mod:`.stiffness`), the spring search and its fatigue life
(:mod:`.fatigue`, :mod:`.spring_choice`; one torsion bar in place of the stack:
:mod:`.torsion_choice`), and the whole flow with the loop closed on the
chosen stack (:mod:`.sea`). This package sits above control, sim and spring; none of them
imports it.
"""
