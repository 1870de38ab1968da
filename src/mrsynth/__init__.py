"""mrsynth: correct-by-construction controllers for robot teams from GR(1) tasks.

Implements Raman & Kress-Gazit, "Synthesis for Multi-Robot Controllers with Interleaved Motion"
(ICRA 2014) with SAT (python-sat) and SMT (z3) back ends for the GR(1) fixpoint.
"""

__version__ = "0.1.0"
