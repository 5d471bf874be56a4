"""FATROP's published exact-Hessian results for the 30 problems.

From benchmarks/ocp_bfgs_report.md of meco-group/fatrop at commit
32a009ed691fc90811f592192bee42f2e1e7bfcc ("Results", rows with Method = Exact): FATROP's own C++
benchmark (generated C++ derivative kernels, GCC 11.4 -O3, Intel Core i7-10850H), tolerance 1e-8,
constr_viol_tol 1e-8, compl_inf_tol 1e-8, tol_acceptable 1e-8, max_iter 1000 (3000 for the bicycle);
median of 7 solves after one warm-up. The objective is printed with 9 decimals (%.9f).
"""

# name: (iterations, total_ms, eval_ms, objective, max_violation)
PUBLISHED = {
    "pendulum": (11, 0.908, 0.191, 14.067379884, 1.176e-08),
    "coupled-chain": (8, 2.016, 0.160, 193.235108790, 5.274e-16),
    "saturating-actuator": (6, 0.647, 0.158, 4.491738098, 1.217e-11),
    "minimum-time-transfer": (57, 4.706, 0.316, 1.937388422, 3.543e-13),
    "minimum-time-unicycle": (49, 5.431, 0.373, 2.067734414, 3.593e-09),
    "van-der-pol": (13, 1.889, 0.141, 20.527667945, 2.220e-16),
    "nonlinear-path-limit": (7, 0.497, 0.066, 6.871959878, 7.572e-09),
    "predator-prey-harvest": (11, 1.643, 0.141, 0.778658206, 1.110e-16),
    "minimum-time-powered-ascent": (89, 11.437, 0.765, 3.457894721, 7.696e-09),
    "duffing-well-transfer": (38, 4.394, 0.558, 8.603645950, 8.601e-09),
    "lorenz-stabilization": (8, 0.960, 0.096, 16.710067192, 2.776e-17),
    "exothermic-reactor": (6, 1.054, 0.118, 9.086529004, 1.854e-14),
    "moon-lander": (7, 1.514, 0.120, -0.058215619, 1.110e-16),
    "minimum-time-moon-lander": (98, 16.021, 0.845, 2.007676910, 9.072e-13),
    "moon-lander-obstacle": (17, 3.973, 0.275, -0.045674933, 6.173e-09),
    "cart-pole-swing-up": (27, 4.146, 0.512, 113.624036098, 1.642e-08),
    "minimum-time-moon-lander-obstacle": (134, 26.927, 1.307, 2.058927126, 8.466e-09),
    "quadrotor-transfer": (45, 14.828, 0.966, 81.025230435, 9.549e-09),
    "quadrotor-obstacle": (37, 12.852, 0.812, 83.843049108, 9.881e-09),
    "minimum-time-quadrotor": (97, 36.285, 2.449, 5.078520055, 6.074e-09),
    "minimum-time-quadrotor-obstacle": (59, 22.811, 1.452, 5.152004885, 6.313e-09),
    "quadrotor-hourglass": (52, 17.427, 1.126, 82.819969270, 9.969e-09),
    "tethered-payload": (12, 2.800, 0.207, 20.093477131, 1.467e-08),
    "minimum-time-tethered-payload": (111, 32.682, 2.016, 4.275589059, 6.807e-09),
    "goddard-rocket": (30, 6.622, 0.505, -7.135605085, 9.937e-09),
    "goddard-max-q": (25, 5.471, 0.469, -6.359206911, 9.766e-09),
    "minimum-time-bicycle-obstacle": (294, 72.903, 5.336, 3.804213012, 9.911e-09),
    "minimum-time-quadrotor-hourglass": (54, 20.380, 1.367, 5.248729087, 9.525e-09),
    "race-car-speed-limit": (40, 7.465, 1.227, 0.078563504, 1.110e-16),
    "minimum-time-race-car": (47, 9.560, 0.772, 2.146834312, 6.698e-09),
}

COMMIT = "32a009ed691fc90811f592192bee42f2e1e7bfcc"


def published(name):
    """Dict with the published exact-Hessian row of problem `name`."""
    it, total, ev, obj, viol = PUBLISHED[name]
    return {"iterations": it, "time_ms": total, "eval_ms": ev, "objective": obj,
            "max_violation": viol, "source": f"meco-group/fatrop@{COMMIT[:12]} "
                                              "benchmarks/ocp_bfgs_report.md (Exact)"}
