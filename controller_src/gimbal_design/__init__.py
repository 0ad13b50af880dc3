"""The control design pipeline (``gimbal-cosim design``), thesis Sections 2.8 and 3.2.

Stages, one module each:

models      nonlinear state-space models f(x, u, w), h(x, w): coupled (6 states) and
            decoupled inner / outer (3 states), built from the plant's own functions
trim        the thesis's trim grid (3^8 disturbances x 11 x 11 angles), u_e vectorised
cluster     K-means + Calinski-Harabasz (scikit-learn), representatives
linearize   Jacobians A, B, G, C, P by complex-step differentiation; controllability
lqi         integral augmentation, Bryson's rule, LQR, closed-loop poles, step metrics
gains       the versioned gains file: names, build, write, :func:`validate_gains`
report      docs/DESIGN-REPORT.md
check       the scheduled laws on the coupled nonlinear model (direct and velocity form)
pipeline    the stages in order, timed
cli         :func:`run_command`, what ``gimbal-cosim design`` runs
"""
from .errors import DesignError
from .gains import validate_gains

__all__ = ["DesignError", "validate_gains"]
