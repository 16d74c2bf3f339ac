"""Checks run INSIDE the peers environment (Crocoddyl needs pin 4.0); prints one JSON line.

``python tests/peer_checks.py derivatives`` — the rule integrator's derivatives vs central
finite differences and its step vs the file's rule; ``... bounds`` — the constraint bounds the
integrator holds vs the differential model's after a calc; ``python tests/peer_checks.py solve
OUT [PEER]`` — Box-FDDP (or PEER) on a one-step tripod walk on flat ground, trajectory written
to ``OUT``.
"""

from __future__ import annotations

import json
import sys

import numpy as np


def walk(n_steps: int):
    from hexopt.robot import load_robot
    from hexopt.terrain import make_terrain
    from hexopt.trajopt.standard_plans import tripod_walk_plan

    robot = load_robot("snake_monster")
    terrain = make_terrain("flat", length=1.5, width=1.0)
    return robot, terrain, tripod_walk_plan(robot, terrain, n_steps=n_steps)


def two_step_walk():
    """Robot, terrain, knot schedule, initial guess and limits of a two-step tripod walk."""
    from hexopt.comparison.peers.walk_model import WalkLimits
    from hexopt.trajopt.guess import initial_guess
    from hexopt.trajopt.schedule import knot_schedule

    robot, terrain, plan = walk(2)
    schedule = knot_schedule(plan, 6).in_leg_order(plan.leg_names, tuple(robot.leg_names))
    guess = initial_guess(robot, schedule)
    limits = WalkLimits(0.9, 1.0, 0.02, 0.25, np.asarray(robot.tau_max),
                        np.asarray(robot.v_max), np.asarray(robot.q_lower),
                        np.asarray(robot.q_upper))  # fmt: skip
    return robot, terrain, schedule, guess, limits


def derivatives() -> dict:
    import pinocchio as pin

    from hexopt.comparison.peers.rule_integrator import ConstantAccelerationIntegrator
    from hexopt.comparison.peers.walk_model import WalkModelBuilder

    robot, terrain, schedule, guess, limits = two_step_walk()
    out = {}
    rng = np.random.default_rng(0)
    for flavour in ("soft", "hard"):
        builder = WalkModelBuilder(robot, terrain, schedule, guess, limits, flavour)
        k = 3
        dt = float(schedule.t[k + 1] - schedule.t[k])
        model = ConstantAccelerationIntegrator(builder.node(k), dt)
        data = model.createData()
        st = model.state
        x = np.r_[guess.q[k], guess.v[k] + 0.1 * rng.standard_normal(robot.nv)]
        u = 0.3 * rng.standard_normal(model.nu)
        model.calc(data, x, u)
        model.calcDiff(data, x, u)
        a = data.differential.xout.copy()
        q_rule = pin.integrate(robot.model, x[: robot.nq], x[robot.nq :] * dt + 0.5 * a * dt**2)
        rule_error = max(
            np.abs(pin.difference(robot.model, q_rule, data.xnext[: robot.nq])).max(),
            np.abs(x[robot.nq :] + a * dt - data.xnext[robot.nq :]).max(),
        )
        eps = 1e-6

        def at(xx, uu):
            d = model.createData()
            model.calc(d, xx, uu)
            return d

        fx = np.zeros_like(data.Fx)
        lx = np.zeros(st.ndx)
        for j in range(st.ndx):
            e = np.zeros(st.ndx)
            e[j] = eps
            hi, lo = at(st.integrate(x, e), u), at(st.integrate(x, -e), u)
            fx[:, j] = st.diff(lo.xnext, hi.xnext) / (2 * eps)
            lx[j] = (hi.cost - lo.cost) / (2 * eps)
        fu = np.zeros_like(data.Fu)
        lu = np.zeros(model.nu)
        for j in range(model.nu):
            e = np.zeros(model.nu)
            e[j] = eps
            hi, lo = at(x, u + e), at(x, u - e)
            fu[:, j] = st.diff(lo.xnext, hi.xnext) / (2 * eps)
            lu[j] = (hi.cost - lo.cost) / (2 * eps)

        def rel(analytic, numeric):
            return float(np.abs(analytic - numeric).max() / max(1.0, np.abs(numeric).max()))

        out[flavour] = {
            "rule": float(rule_error), "Fx": rel(data.Fx, fx), "Fu": rel(data.Fu, fu),
            "Lx": rel(data.Lx, lx), "Lu": rel(data.Lu, lu),
        }  # fmt: skip
    return out


def bounds() -> dict:
    """The hard model's constraint bounds as the integrator holds them, built fresh (no calc
    yet), and as the differential model reports them after a calc, for every knot."""
    from hexopt.comparison.peers.walk_model import WalkModelBuilder

    robot, terrain, schedule, guess, limits = two_step_walk()
    problem = WalkModelBuilder(robot, terrain, schedule, guess, limits, "hard").shooting_problem()
    held = [(np.array(m.g_lb), np.array(m.g_ub)) for m in problem.runningModels]
    xs = [problem.x0.copy()] * (len(held) + 1)
    problem.calc(xs, list(problem.quasiStatic(xs[:-1])))
    after = [(np.array(m.differential.g_lb), np.array(m.differential.g_ub))
             for m in problem.runningModels]  # fmt: skip
    return {
        "knots": len(held),
        "max_difference": max(
            float(np.abs(np.nan_to_num(a - b, posinf=0.0, neginf=0.0)).max())
            for (la, ua), (lb, ub) in zip(held, after)
            for a, b in ((la, lb), (ua, ub))
        ),
        "same_infinities": all(
            np.array_equal(np.isinf(la), np.isinf(lb))
            and np.array_equal(np.isinf(ua), np.isinf(ub))
            for (la, ua), (lb, ub) in zip(held, after)
        ),
        "nan": any(np.isnan(a).any() for pair in held for a in pair),
        "min_normal_force_rows": int(sum((la == 1.0).sum() for la, _ in held)),
    }


def solve(path: str, peer: str = "crocoddyl-boxfddp") -> dict:
    from hexopt.comparison.peers.solve import solve_with_peer
    from hexopt.io.trajectory_file import write_trajectory
    from hexopt.trajopt.options import TrajoptOptions

    robot, terrain, plan = walk(1)
    result = solve_with_peer(peer, plan, terrain, robot, TrajoptOptions(), 300)
    write_trajectory(path, result.trajectory)
    return {"converged": result.converged, "iterations": result.iterations,
            "status": result.status, "stats": result.stats}  # fmt: skip


if __name__ == "__main__":
    if sys.argv[1] == "derivatives":
        facts = derivatives()
    elif sys.argv[1] == "bounds":
        facts = bounds()
    else:
        facts = solve(*sys.argv[2:])
    print(json.dumps(facts))
