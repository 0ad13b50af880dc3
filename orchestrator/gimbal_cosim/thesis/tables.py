"""The thesis's own figures that ``report thesis`` sets ours beside.

Tables 3.5 and 3.10 (cascade PI steps), 3.11-3.13 (LQI steps), 3.14-3.15
(error integrals), the design criteria of the Chapter 3 introduction, and the
step sizes and pre-filters the error-integral runs assume (the thesis does not
state them; inferred from its figures).
"""

#: (reference rad, pre-filter Hz, thesis overshoot %, thesis settling s; None = "> 3 s")
TABLE_3_5 = (
    (0.5, 1, 4.0, 2.1), (1.0, 1, 1.7, 1.0),
    (0.5, 2, 3.3, 2.8), (1.0, 2, 25.1, 1.2),
    (0.5, 10, 3.4, 2.9), (1.0, 10, 28.3, 1.3),
)


TABLE_3_10 = (
    (0.5, 1, 1.3, 1.6), (1.0, 1, 1.8, 1.1), (1.5, 1, 11.6, 2.4), (2.0, 1, 16.8, 2.9),
    (2.5, 1, 22.6, None), (3.0, 1, 30.3, 2.6),
    (0.5, 2, 2.1, 1.0), (1.0, 2, 18.6, 2.9), (1.5, 2, 24.3, None), (2.0, 2, 28.7, None),
    (2.5, 2, 35.0, None), (3.0, 2, 41.7, None),
    (0.5, 10, 4.2, None), (1.0, 10, 21.4, None), (1.5, 10, 28.4, None), (2.0, 10, 32.6, None),
    (2.5, 10, 38.2, None), (3.0, 10, 46.1, None),
)


U = None  # "Unstable" in the thesis


#: Table 3.11, global LQI: (axis, reference rad, pre-filter Hz, overshoot %, settling s)
TABLE_3_11 = tuple(
    [("outer", r, 1, os_, ts) for r, os_, ts in ((0.5, 0.0, 1.3), (1.0, 0.0, 1.3), (1.5, 0.0, 1.3),
                                                  (2.0, 0.0, 1.3), (2.5, 0.0, 1.3), (3.0, 9.6, 1.9))]
    + [("outer", r, 2, os_, ts) for r, os_, ts in ((0.5, 0.0, 1.2), (1.0, 0.0, 1.2), (1.5, 0.0, 1.2),
                                                    (2.0, 25.9, 1.9), (2.5, U, U), (3.0, U, U))]
    + [("outer", r, 10, os_, ts) for r, os_, ts in ((0.5, 0.0, 1.1), (1.0, 0.0, 1.1), (1.5, 0.0, 1.1),
                                                     (2.0, 23.5, 1.3), (2.5, U, U), (3.0, U, U))]
    + [("inner", r, fc, 0.0, ts) for fc, ts in ((1, 1.7), (2, 1.6), (10, 1.5)) for r in (0.5, 1.0)])


#: Table 3.12, local LQI, inner gimbal
TABLE_3_12 = (("inner", 0.5, 1, 0.0, 2.0), ("inner", 1.0, 1, 0.0, 2.0), ("inner", 0.5, 2, 0.0, 1.8),
              ("inner", 1.0, 2, 0.0, 1.8), ("inner", 0.5, 10, 0.0, 1.8), ("inner", 1.0, 10, 2.9, 2.2))


#: Table 3.13, local LQI, outer gimbal
TABLE_3_13 = tuple(
    [("outer", r, 1, os_, ts) for r, os_, ts in ((0.5, 0.0, 2.0), (1.0, 0.0, 2.0), (1.5, 0.0, 2.0),
                                                  (2.0, 1.1, 2.8), (2.5, U, U), (3.0, U, U))]
    + [("outer", r, 2, os_, ts) for r, os_, ts in ((0.5, 0.0, 1.9), (1.0, 2.1, 1.9), (1.5, U, U),
                                                    (2.0, U, U), (2.5, U, U), (3.0, U, U))]
    + [("outer", r, 10, os_, ts) for r, os_, ts in ((0.5, 0.0, 1.8), (1.0, 11.8, 1.8), (1.5, U, U),
                                                     (2.0, U, U), (2.5, U, U), (3.0, U, U))])


#: design criteria (Chapter 3 introduction)
MAX_OVERSHOOT, MAX_SETTLING = 10.0, 2.0


#: Table 3.14 (global vs local LQI) and 3.15 (global LQI vs cascade PI):
#: (gimbal, controller, (position ISE, IAE, ITAE), (rate ISE, IAE, ITAE))
TABLE_3_14 = (
    ("outer", "global_lqi", (0.188, 0.413, 0.188), (1.03, 1.03, 0.62)),
    ("outer", "local_lqi", (0.290, 0.536, 0.299), (3.99, 2.34, 2.02)),
    ("inner", "global_lqi", (0.261, 0.454, 0.180), (1.27, 0.81, 0.27)),
    ("inner", "local_lqi", (0.272, 0.538, 0.346), (3.02, 2.21, 2.16)),
)


TABLE_3_15 = (
    ("outer", "global_lqi", (0.773, 0.824, 0.369), (4.29, 2.03, 1.19)),
    ("outer", "cascade_pi", (1.02, 1.05, 0.67), (18.8, 4.54, 2.83)),
    ("inner", "global_lqi", (0.259, 0.454, 0.182), (1.29, 0.957, 0.518)),
    ("inner", "cascade_pi", (0.08, 0.26, 0.16), (1.88, 1.08, 0.627)),
)


#: Step size of each table and gimbal (rad). Not stated in the thesis; inferred: an error
#: integral of a step scales with its square (ISE) or size (IAE, ITAE), and Table 3.15's
#: outer position figures are 4.1 / 2.0 / 2.0 times Table 3.14's while the inner ones
#: agree, so Table 3.15's outer step is twice Table 3.14's: 1.0 rad against 0.5 rad.
ERROR_STEPS = {("3.14", "outer"): 0.5, ("3.14", "inner"): 0.5, ("3.15", "outer"): 1.0, ("3.15", "inner"): 0.5}


#: Pre-filter cut-offs (Hz): the thesis's conclusion (3.3.3) picks 1 Hz outer / 10 Hz inner
#: for the global LQI and 1 Hz for the cascade PI; the local LQI is given the global's.
ERROR_PREFILTER = {("global_lqi", "outer"): 1.0, ("global_lqi", "inner"): 10.0,
                   ("local_lqi", "outer"): 1.0, ("local_lqi", "inner"): 10.0,
                   ("cascade_pi", "outer"): 1.0, ("cascade_pi", "inner"): 1.0}


#: Error integrals over the first 3 s (the length of the thesis's response figures).
ERROR_WINDOW = 3.0


def meets_criteria(overshoot, settling):
    """Whether a step meets the design criteria: overshoot (%) and 2 % settling time (s) within bounds."""
    return (overshoot is not None and overshoot <= MAX_OVERSHOOT and settling is not None
            and settling <= MAX_SETTLING)


__all__ = ["TABLE_3_5", "TABLE_3_10", "U", "TABLE_3_11", "TABLE_3_12", "TABLE_3_13", "MAX_OVERSHOOT",
           "MAX_SETTLING", "TABLE_3_14", "TABLE_3_15", "ERROR_STEPS", "ERROR_PREFILTER", "ERROR_WINDOW",
           "meets_criteria"]
