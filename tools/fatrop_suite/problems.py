"""The 30 optimal control problems of FATROP's OCP benchmark suite, transcribed as CasADi expressions.

Source: meco-group/fatrop at commit 32a009ed691fc90811f592192bee42f2e1e7bfcc,
benchmarks/problems/*.hpp (one header per problem) and problem_base.hpp (the conventions below).
The equations and constants are transcribed from those headers; the code is written anew.

Conventions (shared by every problem, from problem_base.hpp):
  * nodes k = 0 .. STAGES-1; N = STAGES-1 is the last node. Controls u_k exist for k < N only.
  * dynamics are discrete maps: x_{k+1} = F(x_k, u_k, k), k = 0 .. N-1.
  * x_0 = initial (an equality at node 0).
  * the first `terminal_equalities` components of x_N equal target (equalities at node N).
  * every control is bounded, u_lo[j] <= u_k[j] <= u_hi[j], at every k < N (default [-2.5, 2.5]).
  * extra inequalities `inequalities(x, u, k)` -> [(lo, expr, hi), ...] at every node, node 0 and
    node N included (u is None at node N).
  * stage cost l(x_k, u_k, k) at every node, the last one included (with u = None there);
    the objective is sum_{k=0..N} l(x_k, u_k, k). There is no separate terminal cost: where a
    problem has one, it is the branch `k == N` of its stage cost.
  * first guess: x_k = initial_state(k) (default: the initial state at every node),
    u_k = initial_control(k) (default 0).

Two stage costs recur (from problem_base.hpp):
  quadratic_cost:    sum_j 0.5 * control_weight * u_j^2  (k < N only)
                   + sum_i 0.5 * state_weight(k) * (x_i - target_i)^2,
                     state_weight(k) = 8 at k = N, else 1; control_weight = 0.12 (unless overridden).
  minimum_time_cost: 0 at k = N; else u_{NU-1} + sum_{j < NU-1} 0.5 * w * u_j^2 (w = 0.01 unless
                     given). The last control is the step length (time per interval), so the sum
                     of the last controls is the total time.

Usage: `PROBLEMS` is the list of problem instances in the catalog order of
benchmarks/problems/problem_catalog.hpp; `by_name(name)` finds one.
"""
import math

import casadi as ca

INF = math.inf
PI = 3.141592653589793


class Problem:
    """Base class: the defaults of problem_base.hpp."""
    name = ""
    NX = NU = STAGES = 0
    terminal_equalities = 0
    max_iter = 1000                 # FATROP's benchmark iteration cap (3000 for one problem)

    # Per-problem data; None means "all zeros".
    x_init = None                   # initial state x_0
    x_target = None                 # target (terminal equalities and quadratic cost)
    u_lo = None                     # default -2.5 for every control
    u_hi = None                     # default +2.5 for every control
    u_guess = None                  # first guess for every u_k; default 0

    control_weight = 0.12

    # ---- data accessors (filled with the defaults of problem_base.hpp) -----------------------
    @property
    def N(self):
        """Index of the last node (the horizon: number of intervals)."""
        return self.STAGES - 1

    def initial(self):
        return list(self.x_init) if self.x_init is not None else [0.0] * self.NX

    def target(self):
        return list(self.x_target) if self.x_target is not None else [0.0] * self.NX

    def lower_control(self):
        return list(self.u_lo) if self.u_lo is not None else [-2.5] * self.NU

    def upper_control(self):
        return list(self.u_hi) if self.u_hi is not None else [2.5] * self.NU

    def initial_state(self, k):
        """First guess of x_k."""
        return self.initial()

    def initial_control(self, k):
        """First guess of u_k (k < N)."""
        return list(self.u_guess) if self.u_guess is not None else [0.0] * self.NU

    def state_weight(self, k):
        return 8.0 if k == self.N else 1.0

    # ---- model ------------------------------------------------------------------------------
    def dynamics(self, x, u, k):
        """x_{k+1} as a list of NX expressions of x_k, u_k (k < N)."""
        raise NotImplementedError

    def cost(self, x, u, k):
        """Stage cost at node k; u is None at the last node."""
        raise NotImplementedError

    def inequalities(self, x, u, k):
        """Extra inequality rows at node k: list of (lo, expr, hi); u is None at the last node."""
        return []

    # ---- the two shared costs of problem_base.hpp -------------------------------------------
    def quadratic_cost(self, x, u, k):
        r = 0
        if u is not None:
            for j in range(self.NU):
                r += 0.5 * self.control_weight * u[j] * u[j]
        t = self.target()
        for i in range(self.NX):
            e = x[i] - t[i]
            r += 0.5 * self.state_weight(k) * e * e
        return r

    def minimum_time_cost(self, u, k, weight=0.01):
        if u is None:
            return 0
        r = u[self.NU - 1]
        for j in range(self.NU - 1):
            r += 0.5 * weight * u[j] * u[j]
        return r

    def __repr__(self):
        return f"<{self.name}: NX={self.NX} NU={self.NU} STAGES={self.STAGES}>"


# =============================================================================================
# The 30 problems, in catalog order.
# =============================================================================================

class Pendulum(Problem):
    """Damped pendulum from angle 2 rad to rest at the bottom; cosine cost, |u| <= 2."""
    name, NX, NU, STAGES = "pendulum", 2, 1, 60
    x_init = [2.0, 0.0]
    u_lo, u_hi = [-2.0], [2.0]

    def dynamics(self, x, u, k):
        return [x[0] + 0.12 * x[1],
                x[1] + 0.12 * (-ca.sin(x[0]) - 0.15 * x[1] + u[0])]

    def cost(self, x, u, k):
        w = self.state_weight(k)
        r = 0.04 * u[0] * u[0] if u is not None else 0
        return r + w * (1.0 - ca.cos(x[0])) + 0.1 * w * x[1] * x[1]


class CoupledChain(Problem):
    """Twelve ring-coupled quadratic scalar systems driven by three shared controls."""
    name, NX, NU, STAGES = "coupled-chain", 12, 3, 50
    x_target = [-0.5 if i % 2 else 1.0 for i in range(12)]

    def dynamics(self, x, u, k):
        out = []
        for i in range(self.NX):
            p = (i + self.NX - 1) % self.NX          # previous state on the ring
            v = u[i % self.NU]
            out.append(0.82 * x[i] + 0.04 * x[p] + 0.02 * x[i] * x[i]
                       + 0.02 * x[i] * x[p] + 0.18 * v + 0.015 * v * v)
        return out

    def cost(self, x, u, k):
        r = self.quadratic_cost(x, u, k)
        for i in range(1, self.NX):
            d = x[i] - x[i - 1]
            r += 0.04 * d * d
        return r


class SaturatingActuator(Problem):
    """Six scalar systems driven through tanh-saturated actuators (two shared controls) to 0.8."""
    name, NX, NU, STAGES = "saturating-actuator", 6, 2, 50
    x_target = [0.8] * 6

    def dynamics(self, x, u, k):
        return [0.9 * x[i] + 0.03 * ca.sin(x[i]) + 0.25 * ca.tanh(u[i % self.NU])
                for i in range(self.NX)]

    def cost(self, x, u, k):
        return self.quadratic_cost(x, u, k)


class MinimumTimeTransfer(Problem):
    """Minimum-time transfer of a cubic-drag double integrator to (1, 0); u1 is the step."""
    name, NX, NU, STAGES = "minimum-time-transfer", 2, 2, 31
    terminal_equalities = 2
    x_target = [1.0, 0.0]
    u_lo, u_hi = [-1.0, 0.02], [1.0, 0.2]
    u_guess = [0.0, 0.1]

    def dynamics(self, x, u, k):
        return [x[0] + u[1] * x[1],
                x[1] + u[1] * (u[0] - 0.1 * x[1] * x[1] * x[1])]

    def cost(self, x, u, k):
        return self.minimum_time_cost(u, k, 0.001)


class MinimumTimeUnicycle(Problem):
    """Minimum-time unicycle from the origin to (1, 1, pi/2); u = (speed, turn rate, step)."""
    name, NX, NU, STAGES = "minimum-time-unicycle", 3, 3, 31
    terminal_equalities = 3
    x_target = [1.0, 1.0, 1.5707963267948966]
    u_lo, u_hi = [0.0, -1.0, 0.02], [1.0, 1.0, 0.2]
    u_guess = [0.5, 0.5, 0.1]

    def dynamics(self, x, u, k):
        return [x[0] + u[2] * u[0] * ca.cos(x[2]),
                x[1] + u[2] * u[0] * ca.sin(x[2]),
                x[2] + u[2] * u[1]]

    def cost(self, x, u, k):
        return self.minimum_time_cost(u, k, 0.02)


class VanDerPol(Problem):
    """Van der Pol oscillator (mu = 1.2) from (1.5, 0) regulated to the origin."""
    name, NX, NU, STAGES = "van-der-pol", 2, 1, 60
    x_init = [1.5, 0.0]

    def dynamics(self, x, u, k):
        return [x[0] + 0.08 * x[1],
                x[1] + 0.08 * (1.2 * (1.0 - x[0] * x[0]) * x[1] - x[0] + u[0])]

    def cost(self, x, u, k):
        return self.quadratic_cost(x, u, k)


class NonlinearPathLimit(Problem):
    """Two-state system tracking (1, 0.4) under the path limit x0^2 + u^2 <= 0.5 (x0^2 at N)."""
    name, NX, NU, STAGES = "nonlinear-path-limit", 2, 1, 50
    x_target = [1.0, 0.4]

    def inequalities(self, x, u, k):
        e = x[0] * x[0] + (u[0] * u[0] if u is not None else 0)
        return [(-INF, e, 0.5)]

    def dynamics(self, x, u, k):
        return [0.85 * x[0] + 0.25 * u[0],
                0.8 * x[1] + 0.15 * x[0] * x[0]]

    def cost(self, x, u, k):
        return self.quadratic_cost(x, u, k)


class PredatorPreyHarvest(Problem):
    """Lotka-Volterra prey/predator with harvesting effort u in [0, 1], driven to (0.8, 0.8)."""
    name, NX, NU, STAGES = "predator-prey-harvest", 2, 1, 70
    x_init = [1.2, 0.6]
    x_target = [0.8, 0.8]
    u_lo, u_hi = [0.0], [1.0]

    def dynamics(self, x, u, k):
        return [x[0] + 0.1 * (0.5 * x[0] - 0.6 * x[0] * x[1] - u[0] * x[0]),
                x[1] + 0.1 * (-0.4 * x[1] + 0.5 * x[0] * x[1])]

    def cost(self, x, u, k):
        return self.quadratic_cost(x, u, k)


class MinimumTimePoweredAscent(Problem):
    """Minimum-time ascent to altitude 1 at rest, thrust scaled by exp(-x2), fuel-burning x2."""
    name, NX, NU, STAGES = "minimum-time-powered-ascent", 3, 2, 41
    terminal_equalities = 2
    x_init = [0.0, 0.0, 1.0]
    x_target = [1.0, 0.0, 0.0]
    u_lo, u_hi = [0.0, 0.02], [2.0, 0.2]
    u_guess = [0.0, 0.1]

    def dynamics(self, x, u, k):
        return [x[0] + u[1] * x[1],
                x[1] + u[1] * (u[0] * ca.exp(-x[2]) - 0.4 - 0.05 * x[1] * x[1] * x[1]),
                x[2] - 0.015 * u[1] * u[0] * u[0]]

    def cost(self, x, u, k):
        return self.minimum_time_cost(u, k)


class DuffingWellTransfer(Problem):
    """Damped Duffing oscillator moved from the left well (-1, 0) to the right well (1, 0)."""
    name, NX, NU, STAGES = "duffing-well-transfer", 2, 1, 81
    terminal_equalities = 2
    x_init = [-1.0, 0.0]
    x_target = [1.0, 0.0]
    u_lo, u_hi = [-0.6], [0.6]
    control_weight = 0.05

    def state_weight(self, k):
        return 2.0 if k == self.N else 0.2

    def dynamics(self, x, u, k):
        return [x[0] + 0.1 * x[1],
                x[1] + 0.1 * (x[0] - x[0] * x[0] * x[0] - 0.2 * x[1] + u[0])]

    def cost(self, x, u, k):
        return self.quadratic_cost(x, u, k)


class LorenzStabilization(Problem):
    """Lorenz system (sigma 10, rho 28, beta 8/3; Euler step 0.02) stabilised at the origin."""
    name, NX, NU, STAGES = "lorenz-stabilization", 3, 1, 61
    x_init = [0.2, 0.2, 0.2]
    u_lo, u_hi = [-10.0], [10.0]

    def dynamics(self, x, u, k):
        return [x[0] + 0.2 * (x[1] - x[0]),
                x[1] + 0.02 * (x[0] * (28.0 - x[2]) - x[1] + u[0]),
                x[2] + 0.02 * (x[0] * x[1] - (8.0 / 3.0) * x[2])]

    def cost(self, x, u, k):
        return self.quadratic_cost(x, u, k)


class ExothermicReactor(Problem):
    """Exothermic reactor (concentration, temperature) with cooling u, steered to (0.3, 0.6)."""
    name, NX, NU, STAGES = "exothermic-reactor", 2, 1, 81
    x_init = [1.2, 0.4]
    x_target = [0.3, 0.6]
    u_lo, u_hi = [-1.0], [1.0]

    def dynamics(self, x, u, k):
        rate = x[0] * x[0] * ca.exp(0.3 * x[1])
        return [x[0] + 0.08 * (1.0 - x[0] - 0.5 * rate),
                x[1] + 0.08 * (-0.7 * x[1] + rate + u[0])]

    def cost(self, x, u, k):
        return self.quadratic_cost(x, u, k)


class MoonLanderModel(Problem):
    """Planar lander (px, py, vx, vy, mass): lands at rest at the origin, mass-consuming thrust."""
    NX = 5
    terminal_equalities = 4
    x_init = [0.0, 1.0, 0.2, -0.1, 1.0]

    @property
    def u_lo(self):
        return [-1.0, -1.0, 0.01][:self.NU]

    @property
    def u_hi(self):
        return [1.0, 1.0, 0.1][:self.NU]

    @property
    def u_guess(self):
        return [0.0, 0.0, 0.1][:self.NU]

    def dynamics(self, x, u, k):
        h = u[2] if self.NU == 3 else 0.05            # the step: a control or fixed 0.05
        return [x[0] + h * x[2],
                x[1] + h * x[3],
                x[2] + h * u[0] / x[4],
                x[3] + h * (u[1] / x[4] - 0.15),
                x[4] - 0.03 * h * (u[0] * u[0] + u[1] * u[1])]

    def cost(self, x, u, k):
        if self.NU == 3:
            return self.minimum_time_cost(u, k)
        r = 0.025 * (u[0] * u[0] + u[1] * u[1]) if u is not None else 0
        return r - 0.2 * x[4] if k == self.N else r  # terminal reward on the remaining mass


class MoonObstacleModel(MoonLanderModel):
    """Lander with a disc obstacle (radius 0.2 about (0, 0.5)) and a curved first guess."""

    def inequalities(self, x, u, k):
        dy = x[1] - 0.5
        return [(0.04, x[0] * x[0] + dy * dy, INF)]

    def initial_state(self, k):
        s = k / (self.STAGES - 1)
        return [0.35 * math.sin(PI * s), 1.0 - s, 0.35 * PI / 4.0 * math.cos(PI * s), -0.25, 1.0]


class MoonLander(MoonLanderModel):
    """Moon lander, fixed step 0.05, control effort minus 0.2 x final mass."""
    name, NU, STAGES = "moon-lander", 2, 81


class MinimumTimeMoonLander(MoonLanderModel):
    """Moon lander in minimum time (u2 = step in [0.01, 0.1])."""
    name, NU, STAGES = "minimum-time-moon-lander", 3, 41


class MoonLanderObstacle(MoonObstacleModel):
    """Moon lander around a disc obstacle, fixed step 0.05."""
    name, NU, STAGES = "moon-lander-obstacle", 2, 81


class CartPoleSwingUp(Problem):
    """Cart-pole swing-up from hanging (theta = pi) to upright at rest (all four states 0)."""
    name, NX, NU, STAGES = "cart-pole-swing-up", 4, 1, 61
    terminal_equalities = 4
    x_init = [0.0, 0.0, PI, 0.0]
    u_lo, u_hi = [-2.0], [2.0]

    def dynamics(self, x, u, k):
        return [x[0] + 0.1 * x[1],
                x[1] + 0.1 * (u[0] - 0.1 * x[1] + 0.2 * ca.sin(x[2]) * x[3] * x[3]),
                x[2] + 0.1 * x[3],
                x[3] + 0.1 * (ca.sin(x[2]) - u[0] * ca.cos(x[2]) - 0.1 * x[3])]

    def cost(self, x, u, k):
        w = self.state_weight(k)
        r = 0.06 * u[0] * u[0] if u is not None else 0
        for i in (0, 1, 3):
            r += 0.5 * w * x[i] * x[i]
        return r + w * (1.0 - ca.cos(x[2]))


class MinimumTimeMoonLanderObstacle(MoonObstacleModel):
    """Moon lander around a disc obstacle in minimum time."""
    name, NU, STAGES = "minimum-time-moon-lander-obstacle", 3, 41


class QuadrotorModel(Problem):
    """Planar two-rotor quadrotor (px, pz, vx, vz, pitch, pitch rate) from (-1, 0) to (1, 0) at rest."""
    NX, STAGES = 6, 81
    terminal_equalities = 6
    x_init = [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    x_target = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    high_arc = False                 # first guess: straight line (False) or an arc of height 0.8

    @property
    def u_lo(self):
        return [0.0, 0.0, 0.02][:self.NU]

    @property
    def u_hi(self):
        return [1.2, 1.2, 0.1][:self.NU]

    @property
    def u_guess(self):
        return [0.25, 0.25, 0.1][:self.NU]

    def initial_state(self, k):
        s, duration = k / 80.0, 6.4
        arc = self.high_arc
        return [-1.0 + 2.0 * (3.0 * s * s - 2.0 * s * s * s),
                0.8 * math.sin(PI * s) if arc else 0.0,
                12.0 * s * (1.0 - s) / duration,
                0.8 * PI * math.cos(PI * s) / duration if arc else 0.0,
                -0.5 * math.sin(2.0 * PI * s),
                -PI * math.cos(2.0 * PI * s) / duration]

    def dynamics(self, x, u, k):
        h = u[2] if self.NU == 3 else 0.08             # the step: a control or fixed 0.08
        thrust = u[0] + u[1]
        return [x[0] + h * x[2],
                x[1] + h * x[3],
                x[2] - h * thrust * ca.sin(x[4]),
                x[3] + h * (thrust * ca.cos(x[4]) - 0.5),
                x[4] + h * x[5],
                x[5] + 2.0 * h * (u[1] - u[0])]

    def cost(self, x, u, k):
        if self.NU == 3:
            return self.minimum_time_cost(u, k)
        return self.quadratic_cost(x, u, k)


def quadrotor_obstacle(x):
    """Disc of radius 0.3 about (0.15, 0.32): this value must be >= 0.09."""
    dx, dz = x[0] - 0.15, x[1] - 0.32
    return [(0.09, dx * dx + dz * dz, INF)]


def quadrotor_hourglass(x):
    """|pz| <= 0.12 + 0.5 px^2, written as pz^2 - width^2 <= 0."""
    width = 0.12 + 0.5 * x[0] * x[0]
    return [(-INF, x[1] * x[1] - width * width, 0.0)]


class QuadrotorTransfer(QuadrotorModel):
    """Quadrotor transfer, fixed step 0.08, quadratic cost."""
    name, NU = "quadrotor-transfer", 2


class QuadrotorObstacle(QuadrotorModel):
    """Quadrotor transfer around a disc obstacle, arc first guess."""
    name, NU = "quadrotor-obstacle", 2
    high_arc = True

    def inequalities(self, x, u, k):
        return quadrotor_obstacle(x)


class MinimumTimeQuadrotor(QuadrotorModel):
    """Quadrotor transfer in minimum time (u2 = step in [0.02, 0.1])."""
    name, NU = "minimum-time-quadrotor", 3


class MinimumTimeQuadrotorObstacle(QuadrotorModel):
    """Quadrotor around a disc obstacle in minimum time, arc first guess."""
    name, NU = "minimum-time-quadrotor-obstacle", 3
    high_arc = True

    def inequalities(self, x, u, k):
        return quadrotor_obstacle(x)


class QuadrotorHourglass(QuadrotorModel):
    """Quadrotor transfer through an hourglass-shaped corridor, quadratic cost."""
    name, NU = "quadrotor-hourglass", 2

    def inequalities(self, x, u, k):
        return quadrotor_hourglass(x)


def tethered_spring(x):
    """Spring force of the tether between cart (x0) and payload (x2), rest length 1."""
    d = x[2] - x[0] - 1.0
    return 0.8 * d + 0.5 * d * d * d


class TetheredPayload(Problem):
    """Cart pulling a payload on a cubic spring; both moved by 1 and brought to rest."""
    name, NX, NU, STAGES = "tethered-payload", 4, 1, 81
    terminal_equalities = 4
    x_init = [0.0, 0.0, 1.5, 0.0]
    x_target = [1.0, 0.0, 2.0, 0.0]
    u_lo, u_hi = [-2.0], [2.0]

    def dynamics(self, x, u, k):
        f = tethered_spring(x)
        return [x[0] + 0.08 * x[1],
                x[1] + 0.08 * (u[0] + f - 0.1 * x[1]),
                x[2] + 0.08 * x[3],
                x[3] + 0.08 * (-f - 0.1 * x[3])]

    def cost(self, x, u, k):
        return self.quadratic_cost(x, u, k)


class MinimumTimeTetheredPayload(Problem):
    """Tethered payload in minimum time (u1 = step in [0.02, 0.1])."""
    name, NX, NU, STAGES = "minimum-time-tethered-payload", 4, 2, 81
    terminal_equalities = 4
    x_init = [0.0, 0.0, 1.5, 0.0]
    x_target = [1.0, 0.0, 2.0, 0.0]
    u_lo, u_hi = [-2.0, 0.02], [2.0, 0.1]
    u_guess = [0.0, 0.1]

    def dynamics(self, x, u, k):
        f, h = tethered_spring(x), u[1]
        return [x[0] + h * x[1],
                x[1] + h * (u[0] + f - 0.1 * x[1]),
                x[2] + h * x[3],
                x[3] + h * (-f - 0.1 * x[3])]

    def cost(self, x, u, k):
        return self.minimum_time_cost(u, k)


class GoddardModel(Problem):
    """Goddard rocket (height, speed, mass) with drag exp(-h) v^2: maximise the final height."""
    NX, NU, STAGES = 3, 1, 81
    x_init = [0.0, 0.0, 1.0]
    u_lo, u_hi = [0.0], [1.0]
    u_guess = [0.6]
    max_q = False                    # add the dynamic-pressure limit exp(-h) v^2 <= 0.5

    def inequalities(self, x, u, k):
        rows = []
        if self.max_q:
            rows.append((-INF, ca.exp(-x[0]) * x[1] * x[1], 0.5))
        if k == self.N:
            rows.append((0.5, x[2], INF))       # final mass >= 0.5 (last node only)
        return rows

    def dynamics(self, x, u, k):
        return [x[0] + 0.05 * x[1],
                x[1] + 0.05 * (u[0] / x[2] - 0.2 - 0.04 * ca.exp(-x[0]) * x[1] * x[1]),
                x[2] - 0.01 * u[0]]

    def cost(self, x, u, k):
        r = 0.001 * u[0] * u[0] if u is not None else 0
        return r - x[0] if k == self.N else r


class GoddardRocket(GoddardModel):
    """Goddard rocket, maximal final height, final mass >= 0.5."""
    name = "goddard-rocket"


class GoddardMaxQ(GoddardModel):
    """Goddard rocket with a dynamic-pressure limit exp(-h) v^2 <= 0.5 at every node."""
    name = "goddard-max-q"
    max_q = True


class MinimumTimeBicycleObstacle(Problem):
    """Kinematic bicycle (px, py, heading, speed) from (-1, 0) to (1, 0) at rest around a disc at the origin."""
    name, NX, NU, STAGES = "minimum-time-bicycle-obstacle", 4, 3, 61
    terminal_equalities = 4
    max_iter = 3000
    x_init = [-1.0, 0.0, 0.0, 0.0]
    x_target = [1.0, 0.0, 0.0, 0.0]
    u_lo, u_hi = [-1.0, -0.5, 0.02], [1.0, 0.5, 0.15]   # acceleration, steering angle, step
    u_guess = [0.0, 0.0, 0.1]

    def initial_state(self, k):
        s, duration = k / 60.0, 6.0
        dx = 12.0 * s * (1.0 - s)
        dy = 0.45 * PI * math.sin(2.0 * PI * s)
        return [-1.0 + 2.0 * (3.0 * s * s - 2.0 * s * s * s),
                0.45 * math.sin(PI * s) * math.sin(PI * s),
                0.0 if s == 0.0 or s == 1.0 else math.atan2(dy, dx),
                math.sqrt(dx * dx + dy * dy) / duration]

    def inequalities(self, x, u, k):
        return [(0.04, x[0] * x[0] + x[1] * x[1], INF)]

    def dynamics(self, x, u, k):
        h = u[2]
        return [x[0] + h * x[3] * ca.cos(x[2]),
                x[1] + h * x[3] * ca.sin(x[2]),
                x[2] + h * x[3] * ca.tan(u[1]),
                x[3] + h * u[0]]

    def cost(self, x, u, k):
        return self.minimum_time_cost(u, k)


class MinimumTimeQuadrotorHourglass(QuadrotorModel):
    """Quadrotor through the hourglass corridor in minimum time."""
    name, NU = "minimum-time-quadrotor-hourglass", 3

    def inequalities(self, x, u, k):
        return quadrotor_hourglass(x)


def race_car_speed_limit(x):
    """Position-dependent speed limit v <= 1 - 0.5 sin(2 pi s)."""
    return [(-INF, x[1] - 1.0 + 0.5 * ca.sin(6.283185307179586 * x[0]), 0.0)]


class RaceCarSpeedLimit(Problem):
    """Point-mass car on a unit track with a sinusoidal speed limit; minimal effort to reach s = 1."""
    name, NX, NU, STAGES = "race-car-speed-limit", 2, 1, 81
    terminal_equalities = 1
    x_target = [1.0, 0.0]
    u_lo, u_hi = [0.0], [1.0]
    u_guess = [0.5]

    def inequalities(self, x, u, k):
        return race_car_speed_limit(x)

    def dynamics(self, x, u, k):
        return [x[0] + 0.05 * x[1],
                x[1] + 0.05 * (u[0] - x[1])]

    def cost(self, x, u, k):
        return 0.01 * u[0] * u[0] if u is not None else 0


class MinimumTimeRaceCar(Problem):
    """The speed-limited car reaching s = 1 in minimum time (u1 = step in [0.02, 0.1])."""
    name, NX, NU, STAGES = "minimum-time-race-car", 2, 2, 61
    terminal_equalities = 1
    x_target = [1.0, 0.0]
    u_lo, u_hi = [0.0, 0.02], [1.0, 0.1]
    u_guess = [0.5, 0.1]

    def inequalities(self, x, u, k):
        return race_car_speed_limit(x)

    def dynamics(self, x, u, k):
        return [x[0] + u[1] * x[1],
                x[1] + u[1] * (u[0] - x[1])]

    def cost(self, x, u, k):
        return self.minimum_time_cost(u, k)


PROBLEMS = [
    Pendulum(), CoupledChain(), SaturatingActuator(), MinimumTimeTransfer(),
    MinimumTimeUnicycle(), VanDerPol(), NonlinearPathLimit(), PredatorPreyHarvest(),
    MinimumTimePoweredAscent(), DuffingWellTransfer(), LorenzStabilization(),
    ExothermicReactor(), MoonLander(), MinimumTimeMoonLander(), MoonLanderObstacle(),
    CartPoleSwingUp(), MinimumTimeMoonLanderObstacle(), QuadrotorTransfer(),
    QuadrotorObstacle(), MinimumTimeQuadrotor(), MinimumTimeQuadrotorObstacle(),
    QuadrotorHourglass(), TetheredPayload(), MinimumTimeTetheredPayload(), GoddardRocket(),
    GoddardMaxQ(), MinimumTimeBicycleObstacle(), MinimumTimeQuadrotorHourglass(),
    RaceCarSpeedLimit(), MinimumTimeRaceCar(),
]


def by_name(name):
    """The problem called `name` (FATROP's name, e.g. 'cart-pole-swing-up'; '_' works for '-')."""
    key = name.replace("_", "-")
    for p in PROBLEMS:
        if p.name == key:
            return p
    raise KeyError(f"unknown problem {name!r}; known: {', '.join(p.name for p in PROBLEMS)}")


if __name__ == "__main__":
    for p in PROBLEMS:
        print(f"{p.name:36s} NX={p.NX:2d} NU={p.NU} STAGES={p.STAGES:3d} "
              f"term_eq={p.terminal_equalities}  {type(p).__doc__}")
