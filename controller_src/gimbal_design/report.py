"""docs/DESIGN-REPORT.md: the design pipeline's results in Markdown."""
import math

import numpy as np

from .pipeline import BRYSON_WHY, THESIS_K

_TITLES = {"global": "coupled (global LQI)", "local_inner": "decoupled inner (local LQI)",
           "local_outer": "decoupled outer (local LQI)"}


def _num(v, digits=4):
    if isinstance(v, (float, np.floating)):
        if not math.isfinite(v):
            return str(v)
        if abs(v) < 1e-9:
            return "0"  # rounding noise (e.g. -2.8e-14 N m)
        return f"{v:.{digits}g}"
    return str(v)


def _vec(a, digits=4):
    return "[" + ", ".join(_num(float(v), digits) for v in a) + "]"


def _denoised(z):
    """``z`` with a rounding-noise part set to 0: a real part below 1e-9 |z| (a pure
    oscillation), an imaginary part below 1e-9 (a real pole)."""
    z = complex(z)
    re = 0.0 if abs(z.real) < 1e-9 * max(1.0, abs(z)) else z.real
    return complex(re, 0.0 if abs(z.imag) <= 1e-9 else z.imag)


def _poles(lam, digits=3):
    """Poles with conjugate pairs merged: ``-5.21 ± 8.10j``; sorted by real part, then
    by |imag|, after the rounding noise is removed (so noise cannot reorder them)."""
    out, lam = [], sorted((_denoised(z) for z in lam), key=lambda z: (z.real, abs(z.imag)))
    seen = set()
    for i, z in enumerate(lam):
        if i in seen:
            continue
        if z.imag != 0.0:
            for j in range(i + 1, len(lam)):
                if j not in seen and abs(lam[j] - z.conjugate()) < 1e-6 * max(1.0, abs(z)):
                    seen.add(j)
                    break
            out.append(f"{_num(z.real, digits)} ± {abs(z.imag):.{digits}g}j")
        else:
            out.append(f"{z.real:.{digits}g}")
    return ", ".join(out)


def _table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return lines


def _nonlinear(result):
    if not result.nonlinear:
        return []
    L = ["## Nonlinear check: the scheduled laws on the coupled nonlinear model", "",
         "`gimbal_design.check`: the coupled design model (Dahl friction sliding and sticking, "
         "gravity, all couplings) with the scheduled gains of this file, torques clipped at the "
         "peak torques, friction states taken from the model (a perfect estimate), level still "
         "base, unit steps without pre-filter from rest at eta = eps = 0, the integrators "
         "started so that the first command is the trim torque (bumpless). Not the "
         "co-simulation (no motors, sampling, encoder differentiation, noise). Local mode: "
         "local_outer drives eta and local_inner eps, each seeing only its own states.", "",
         "* **direct**: eqs 3.8, 3.11, 3.12 as written, u = sum_i w_i (u_e,i - K_i (x - x_e,i) "
         "+ K_xi,i xi), no anti-windup (the thesis has none).",
         "* **velocity**: the same gains and weights in velocity form, du/dt = sum_i w_i "
         "(-K_i dx/dt + K_xi,i (r - y)), u started at the trim torque and held at the peak "
         "torque (its anti-windup).", ""]
    rows = []
    for m in result.nonlinear:
        ok = (not m["unstable"]) and m["settling_s"] <= 2.0 and m["overshoot_pct"] <= 10.0
        rows.append((m["law"], m["mode"], m["axis"], m["step"],
                     "unstable" if m["unstable"] else f"{m['overshoot_pct']:.2f}",
                     "-" if m["unstable"] else f"{m['settling_s']:.3f}",
                     f"{m['peak_torque']:.1f}", "yes" if m["saturated"] else "no",
                     f"{m['cross_peak']:.4f}", "yes" if ok else "NO"))
    L += _table(["law", "mode", "step on", "step (rad)", "overshoot %", "settling (s)",
                 "peak torque (N m)", "saturated", "other axis peak (rad)", "criteria met"], rows)
    L += ["", "Why the direct form fails between representatives: each subsystem's law pulls "
          "the angle towards its *own* trim angle (the integrator holds the offset). Blended "
          "with inverse-distance weights, the centre sum_i w_i x_e,i follows x: in one "
          "dimension between two trims x_1 < x < x_2, w_1 = (x_2 - x) / (x_2 - x_1), so "
          "sum_i w_i x_e,i = x and the blended proportional action -K (x - sum_i w_i x_e,i) "
          "vanishes, whatever K (tests/test_design.py checks it). With only damping and "
          "integral action the loop (a triple integrator once friction is compensated) is "
          "unstable. It is the gain-scheduling 'hidden coupling' term; the velocity form "
          "removes it (Kaminer, Pascoal, Khargonekar and Coleman, Automatica 31(1), 1995) "
          "and with it the same gains meet the criteria. The controller should implement the "
          "scheduled LQI in velocity form (or with a single subsystem per model), and start "
          "its integrators bumplessly.", ""]
    return L


def _trims(result):
    """The section 'Trims (thesis 2.8.3.1)'."""
    L = []
    g = result.grid
    L += ["## Trims (thesis 2.8.3.1)", "",
          f"Grid: {len(g.w)} disturbance combinations (each of the 8 at "
          f"{', '.join(_num(v) for v in g.levels)} times its Table 2.6 bound) x {len(g.eta)} eta in "
          f"[-pi, pi] x {len(g.eps)} eps in [-20, 80] deg (`np.linspace`; the thesis's colon "
          "expressions would give 23 values, its text says 11). Relative rates and friction "
          "states are 0 at every trim (z is undetermined at rest; 0 puts the whole static load "
          "on the motors). u_e = -f from `dynamics.equations_of_motion`, vectorised.", ""]
    rows = []
    for name, m in result.models.items():
        rows.append((_TITLES[name], m.n_trims, f"{m.residual:.1e}"))
    L += _table(["model", "trims", "max abs f(x_e, u_e, w_e)"], rows)
    diff = result.models["local_outer"].held.get("coupled_minus_decoupled_max_nm")
    L += ["", "Decoupled trims come from the coupled ones: inner = the coupled trims at eta = 0 "
          "(exact trims of the decoupled inner model, which is the eps row with dd_eta = 0); "
          "outer = the coupled trims' (eta, w), whose 11 eps values collapse to one because the "
          "massless-inner outer model does not depend on eps, with the torque re-solved from "
          "that model. The coupled outer trim torque differs from it by up to "
          f"{_num(diff)} N m (the inner gimbal's gravity and inertia moments about the outer "
          "axis, mostly its CG 0.35 m along the pitch axis under base roll).", ""]
    return L


def _clustering(result):
    """The section 'Clustering (thesis 2.8.3.2)'."""
    L = []
    L += ["## Clustering (thesis 2.8.3.2)", "",
          "scikit-learn KMeans (k-means++, Lloyd, squared Euclidean distance, eq 2.78) with "
          f"n_init = {result.settings['n_init']}, random_state = "
          f"{result.settings['random_state']}; Calinski-Harabasz index (eqs 2.75-2.77) for "
          f"k = 2..10 on at most {result.settings['sweep_sample']} trims per model (seeded "
          "random subsample, only the coupled set is larger); the final clustering uses all "
          "trims. Features Gamma = [x_e | u_e | w_e]. Scaling used: "
          f"**{result.scaling}** (z-score per column; the constant zero columns left at 0). "
          "Raw units let the trim torques (tens of N m) dominate the angles and base motion by "
          "two orders of magnitude; the torques do not enter the Jacobians (the models are "
          "affine in u), so raw clusters split on a quantity that does not change the linear "
          "dynamics, and they change with the choice of units.", ""]
    rows = []
    for name, m in result.models.items():
        for sc, tab in m.ch.items():
            best = max(tab, key=tab.get)
            rows.append([_TITLES[name], sc] + [f"**{tab[k]:.0f}**" if k == best else f"{tab[k]:.0f}"
                                               for k in sorted(tab)] + [best])
    ks = sorted(next(iter(result.models.values())).ch[result.scaling])
    L += _table(["model", "scaling"] + [f"k={k}" for k in ks] + ["best k"], rows)
    L += [""]
    if result.settings.get("k_override"):
        L += [f"k forced to {result.settings['k_override']} for every model (--k).", ""]
    L += _table(["model", f"k used ({result.scaling})", "thesis k", "cluster sizes"],
                [(_TITLES[n], m.k, THESIS_K[n], ", ".join(str(s.size) for s in m.subsystems))
                 for n, m in result.models.items()])
    L += [""]
    return L


def _representatives(result):
    """The section 'Representatives'."""
    L = []
    L += ["## Representatives", "", "The trim closest to each cluster's centroid (in the scaled "
          "feature space). Angles in rad; w in the thesis order (theta, phi, dpsi, dtheta, dphi, "
          "ddpsi, ddtheta, ddphi).", ""]
    rows = []
    for name, m in result.models.items():
        for i, s in enumerate(m.subsystems):
            rows.append((_TITLES[name], i, s.size, _vec(s.x_e), _vec(s.u_e), _vec(s.w_e, 3)))
    L += _table(["model", "#", "trims", "x_e", "u_e (N m)", "w_e"], rows)
    L += [""]
    return L


def _linearisation_and_controllability(result):
    """The section 'Linearisation and controllability (thesis 2.8.3.3)'."""
    L = []
    p = result.params
    L += ["## Linearisation and controllability (thesis 2.8.3.3)", "",
          "Complex-step Jacobians A, B, G, C, P of the model functions (tests compare them with "
          "central differences). At rest the friction states are springs (dz/dt = v, "
          "F = sigma0_eq z): the rows of each angle and its friction state are equal, so "
          "angle - z (the bristle anchor) is a constant of the linear motion, a mode at exactly "
          "0 that neither the torques, the references nor the base motion reach. So the "
          "linear models are *not* controllable (rank n - 1 per friction state) nor, strictly, "
          "stabilisable (PBH fails at 0); the thesis's 'all subsystems controllable' cannot "
          "hold for a Dahl state linearised at rest. Removing the anchors leaves a "
          "controllable, stabilisable part, on which the LQR is designed.", ""]
    rows = []
    for name, m in result.models.items():
        for i, s in enumerate(m.subsystems):
            unc = _poles(s.ctrb["uncontrollable"]) or "none"
            rows.append((_TITLES[name], i, f"{s.ctrb['ctrb_rank']} / {s.ctrb['n']}",
                         f"{s.ctrb_aug['ctrb_rank']} / {s.ctrb_aug['n']}", unc,
                         f"{s.ctrb_reduced['ctrb_rank']} / {s.ctrb_reduced['n']}",
                         "yes" if s.ctrb_reduced["stabilisable"] else "NO",
                         _poles(s.ctrb["eigenvalues"])))
    L += _table(["model", "#", "rank ctrb(A, B)", "rank ctrb(A_hat, B_hat)",
                 "uncontrollable (PBH)", "rank, anchors removed", "stabilisable then",
                 "open-loop eigenvalues"], rows)
    L += ["", "Open loop: the friction springs (sigma0_eq = "
          f"{_num(p.sigma0_eq[0])} / {_num(p.sigma0_eq[1])} N m/rad) against the inertias give "
          "undamped oscillations; gravity adds a small stiffness (the inner axis's CG above the "
          "pitch axis, docs/MODEL.md).", ""]
    return L


def _lqi_bryson_maxima(result):
    """The section 'LQI: Bryson maxima (eqs 3.9, 3.10)'."""
    L = []
    doc = result.doc
    L += ["## LQI: Bryson maxima (eqs 3.9, 3.10)", ""]
    b = doc["design"]["bryson"]
    mx = b["maxima"]
    L += _table(["quantity", "maximum", "why"], [
        ("angle deviation from trim", f"{mx['angle_rad']} rad", BRYSON_WHY["angle_rad"]),
        ("rates eta_dot / eps_dot", f"{mx['rate_rad_s']['eta_dot']} / {mx['rate_rad_s']['eps_dot']} rad/s",
         BRYSON_WHY["rate_rad_s"]),
        ("friction states", f"{mx['friction_state_rad']} rad", BRYSON_WHY["friction_state_rad"]),
        ("integral of the position error", f"{mx['integral_rad_s']} rad s", BRYSON_WHY["integral_rad_s"]),
        ("motor torques outer / inner", f"{b['torque_nm']['tau_outer']} / {b['torque_nm']['tau_inner']} N m",
         BRYSON_WHY["torque_nm"]),
        ("rho", f"{b['rho']}", BRYSON_WHY["rho"])])
    L += ["", "Integral augmentation (eq 3.6) on the positions only (xi_dot = r - y_pos); the "
          "thesis also integrates the gyro rates, whose integral is a second copy of the angle "
          "(another uncontrollable mode at 0). Control law u = u_e - K (x - x_e) + K_xi xi. "
          "The LQR (`control.lqr`) runs on the part without the bristle anchors; along the "
          "anchors (free in the linear model, which fixes only K_angle + K_z) the gain is "
          f"`{result.settings['anchor_gain']}`: K_z = -diag(sigma0_eq), i.e. the command "
          "contains +sigma0_eq z, the friction torque of the controller's Dahl estimate, so the "
          "designed loop is the same while sticking and while sliding.", ""]
    return L


def _gains_and_closed_loop_poles(result):
    """The section 'Gains and closed-loop poles'."""
    L = []
    L += ["## Gains and closed-loop poles", ""]
    rows = []
    for name, m in result.models.items():
        for i, s in enumerate(m.subsystems):
            rows.append((_TITLES[name], i,
                         "<br>".join(_vec(r, 5) for r in s.lqi.K),
                         "<br>".join(_vec(r, 5) for r in s.lqi.K_xi),
                         _poles(s.lqi.poles), s.lqi.n_anchor))
    L += _table(["model", "#", "K (rows: inputs)", "K_xi", "closed-loop poles",
                 "anchor modes at 0"], rows)
    allp = np.concatenate([s.lqi.poles for m in result.models.values() for s in m.subsystems])
    L += ["", f"All designed poles have negative real parts: real parts from "
          f"{allp.real.min():.3g} to {allp.real.max():.3g}, |imag| up to "
          f"{np.abs(allp.imag).max():.3g} rad/s. eig(A_hat - B_hat K_hat) has in addition one "
          "0 per friction state (the anchors, which no feedback moves).", ""]
    rows = []
    for name, m in result.models.items():
        rows.append((_TITLES[name], m.subsystems[0].full_lqr))
    L += ["Plain `control.lqr(A_hat, B_hat, Q, R)` on the whole augmented model of each model's "
          "first subsystem: no stabilising solution exists (the anchors are uncontrollable modes "
          "at 0). scipy's Schur solver then either raises or returns a gain that leaves the "
          "anchors at 0; which of the two depends on the last bits of its arithmetic (the "
          "machine's BLAS kernels), so only whether the gain is stabilising is reported:", ""]
    L += _table(["model", "outcome"], rows)
    L += [""]
    return L


def _linear_step_responses(result):
    """The section 'Linear step responses'."""
    L = []
    p = result.params
    doc = result.doc
    L += ["## Linear step responses", "",
          "Unit steps on each position reference of the closed linear loop from the trim "
          "(exact discretisation, 1 ms, 6 s); design criteria (Chapter 3): 2 % settling <= 2 s, "
          "overshoot <= 10 %. Linear, so the percentages hold for any step size; torques scale "
          "with it. 'beyond friction' excludes the friction compensation sigma0_eq z, which on "
          f"the real plant is bounded by Tc_eq ({p.Tc_eq[0]:.4g} / {p.Tc_eq[1]:.4g} N m) while the "
          "linear spring grows without bound; the largest step that stays below the peak torque is "
          "(T_peak - Tc_eq) / (peak torque per rad beyond friction), per input, on top of u_e.", ""]
    rows = []
    for name, m in result.models.items():
        for i, s in enumerate(m.subsystems):
            for st in s.steps:
                peak = st["peak_torque_beyond_friction_per_rad"]
                limit = []
                for j, u_name in enumerate(doc["models"][name]["inputs"]):
                    k = 0 if u_name == "tau_outer" else 1
                    # step a with a * peak + Tc_eq <= T_peak
                    limit.append(max(0.0, (p.T_peak[k] - p.Tc_eq[k]) / peak[j]) if peak[j] > 0 else math.inf)
                rows.append((_TITLES[name], i, st["reference"], f"{st['overshoot_pct']:.2f}",
                             f"{st['settling_s']:.3f}", f"{st['rise_s']:.3f}",
                             _vec(peak, 4), _vec(limit, 3),
                             f"{st['cross_coupling_peak_rad_per_rad']:.4f}",
                             "yes" if st["settling_s"] <= 2.0 and st["overshoot_pct"] <= 10.0 else "NO"))
    L += _table(["model", "#", "step on", "overshoot %", "settling (s)", "rise 10-90 % (s)",
                 "peak torque beyond friction (N m per rad)", "largest unsaturated step (rad)",
                 "cross-coupling peak (rad/rad)", "criteria met"], rows)
    L += ["", "Thesis (nonlinear plant, pre-filtered references): global LQI 0 % / 1.3 s outer "
          "and 0 % / 1.5-1.7 s inner for 0.5-1 rad (Table 3.11); local LQI 0 % / 1.8-2.0 s "
          "(Tables 3.12, 3.13). Ours are linear-model figures without a pre-filter; the next "
          "section checks the nonlinear model.", ""]
    L += _nonlinear(result)
    return L


def _departures_from_the_thesis(result):
    """The section 'Departures from the thesis'."""
    L = []
    L += ["## Departures from the thesis", "",
          "* Grid: `np.linspace` with 11 values per angle (the colon expressions give 23).",
          "* Decoupled trims: inner at eta = 0 only (the thesis's count needs one eta per "
          "(eps, w); its eq 2.56 static unbalance depends on the base pitch only, i.e. eta = 0); "
          "outer torque re-solved from the decoupled model (the thesis takes the coupled one).",
          "* Clustering scaling: standardised (the thesis does not say); both reported.",
          "* Friction: bearing + motor Dahl elements lumped into one per axis (exact for the "
          "default parameters); the thesis has only the bearing in its state space.",
          "* Controllability: not full (bristle anchors, above); the thesis reports full.",
          "* Integrators on the positions only (the thesis integrates all four outputs).",
          "* LQR on the anchor-free part with friction compensation along the anchors.",
          "* The design models have no end stops, motors (electrical dynamics, ripple, "
          "saturation) or gyro noise; the decoupled inner model holds eta at 0.",
          "* Gain scheduling: eq 3.12 blends trim-referenced laws, which cancels their "
          "proportional action between representatives (nonlinear check above); the same gains "
          "work in velocity form. Integrators should start bumplessly (first command = the "
          "trim torque), not at 0, when the gimbal does not start at a representative's trim.",
          "* Scheduling distance d_i uses the Bryson maxima as the scale of each state; eta is "
          "periodic (the plant has no stop on it) and the grid holds both -pi and +pi: the "
          "scheduler should wrap eta - eta_e into (-pi, pi].",
          ""]
    return L


def markdown(result):
    """The report text for a :class:`pipeline.DesignResult`: the title, then one section each."""
    L = ["# Control design report", "",
         "Generated by `gimbal-cosim design` (controller_src/gimbal_design)"
         f"{' with the coarse --quick grid' if result.settings['quick'] else ''}. "
         "Do not edit: rerun the command. The gains are in the gains file "
         "(format `gimbal-cosim-gains`, version 1). The same inputs and seed give the same "
         "bytes here and in the gains file whatever the number of cores (the K-means fits run "
         "on one thread, `gimbal_design.cluster`), so neither holds a date or wall times: the "
         "command prints each stage's time as it goes, and `make bench` times the pipeline. "
         "On a CPU for which NumPy and SciPy pick other kernels the gains may differ in their "
         "last bits; the figures below are rounded far coarser than that, but for the peaks "
         "of the unstable runs of the nonlinear check, which grow from any difference.", ""]
    L += _trims(result)
    L += _clustering(result)
    L += _representatives(result)
    L += _linearisation_and_controllability(result)
    L += _lqi_bryson_maxima(result)
    L += _gains_and_closed_loop_poles(result)
    L += _linear_step_responses(result)
    L += _departures_from_the_thesis(result)
    return "\n".join(L)


def write(result, path):
    with open(path, "w", encoding="utf-8") as f:
        f.write(markdown(result))
