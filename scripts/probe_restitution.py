"""What Table I's restitution does to contacts in this simulator (issue 11, session 22).

Two probes:

- ``--stand`` (no policy): a zero-action Go1 crouched on a stiff-bushing deck (the CARVING clock held, the
  board at rest, testing-column draws) for each ``--cases`` entry ``e:threshold:deck`` (the robot's restitution,
  ``sim.restitution_velocity_threshold`` and ``sim.deck_restitution``).  Prints per case the changes of the
  feet's deck contact per foot-second, the trunk's mean |v_z|, the episode ends, the largest distance of the
  trunk from the first case's path, and the real closing speeds (each environment up to its first end: a reset
  teleports the bodies) of the robot-board contact points (deck, trucks, wheels; from the two
  links' velocities before every physics step: quantiles and the share above 0.2, 0.5, 1 m/s).  Bullet bounces
  a contact whose *solver* closing speed exceeds the threshold; if the path moves with e while no real contact
  closes that fast, the bounce is the solver's, not an impact's.  ``--push``: the same for the scripted push-off
  (the PUSHING clock held, the left feet stroking the ground; its robot-ground contacts), ``--ground`` its restitution.
- ``--checkpoint CK`` (a policy, the protocol's trials, evaluate.py's flags via report.add_trial_args): per phase
  window, the changes of deck contact and of any contact per foot-second, the right feet's slip on the deck and
  the left feet's on the ground (m/s, mean over feet in contact), the feet on the deck, the deck's roll RMS, the
  trunk's v_z RMS, and the first lives ended (all windows); ``--closing`` adds the real closing speeds of the
  robot-deck and robot-ground contact points (do the ground's contacts hit it faster than Bullet's threshold?).  Run it twice with ``--set`` (e.g. the restitution
  fixed at 0 and at 0.15) to compare.

  python scripts/probe_restitution.py --stand --cases 0:0.2:1,0.15:0.2:1,0.15:0.5:1,0.15:2:1,0.15:0.2:0
  python scripts/probe_restitution.py --stand --push --ground 1 --cases 0:0.2:0,0.15:0.2:0,0.15:2:0 --num_envs 4 --steps 150
  python scripts/probe_restitution.py --checkpoint resources/policies/papl_merged_wip --trials 5 --duration_s 20 \\
      --commands "0.5,0.0;1.0,0.3" --set "domain_rand.params.restitution.test=[0.15, 0.15]"

The last line of stdout is a JSON summary.
"""
from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from papl.config import ConfigError  # noqa: E402
from papl.runners.papl_runner import CheckpointError  # noqa: E402
from papl.envs.phase_windows import VIOLATION_WINDOWS, violation_window  # noqa: E402
from papl.envs.robot import LEFT_FEET, RIGHT_FEET  # noqa: E402
from papl.eval.report import add_trial_args, trial_evaluation  # noqa: E402

WINDOWS = tuple(name for name, _, _ in VIOLATION_WINDOWS)     # carving, dismount, pushing, mount


def parse_cases(text: str) -> list:
    out = []
    for item in text.split(","):
        parts = item.split(":")
        if len(parts) != 3:
            raise ValueError(f"--cases: each case is e:threshold:deck, got {item!r}")
        e, thr, deck = (float(x) for x in parts)
        if not (0.0 <= e <= 1.0 and thr >= 0.0 and 0.0 <= deck <= 1.0):
            raise ValueError(f"--cases: e and deck in [0, 1], threshold >= 0, got {item!r}")
        out.append((e, thr, deck))
    return out


def point_velocity(c: int, body: int, link: int, p) -> np.ndarray:
    """The world velocity of the point ``p`` moving with link ``link`` of ``body`` (-1: its base)."""
    import pybullet as pb
    if link < 0:
        v, om = pb.getBaseVelocity(body, physicsClientId=c)
        pos = pb.getBasePositionAndOrientation(body, physicsClientId=c)[0]
    else:
        st = pb.getLinkState(body, link, computeLinkVelocity=1, physicsClientId=c)
        pos, v, om = st[0], st[6], st[7]
    return np.array(v) + np.cross(om, np.asarray(p) - np.array(pos))


def stand(e: float, threshold: float, deck: float, num_envs: int, steps: int, seed: int, ground: float = 0.0,
          push: bool = False) -> dict:
    """The zero-action stand on a stiff deck of one case (module docstring); ``ground``: the ground's restitution;
    ``push``: instead the scripted push-off (scripted.py: ScriptedPusher; PUSHING held, the left feet stroking the
    ground), the closing speeds those of the robot-ground contacts."""
    import pybullet as pb
    import torch
    from papl.envs.scripted import ScriptedPusher, held_clock_env
    phase = 4.712 if push else 1.571
    env = held_clock_env(phase, num_envs, seed, "test",
                         env={"pushing_start": {"enabled": True, "probability": 1.0}} if push else {"board_start_speed": [0.0, 0.0]},
                         domain_rand={"params": {"restitution": {"train": [0.0, 0.1], "test": [e, e]}},
                                      **({} if push else {"bushing_kp_scale": 20.0})})
    pusher = ScriptedPusher(env) if push else None
    w, c = env.world, env.world.client
    pb.setPhysicsEngineParameter(restitutionVelocityThreshold=threshold, physicsClientId=c)
    pb.changeDynamics(w.ground, -1, restitution=ground, physicsClientId=c)
    for b in w.boards:
        pb.changeDynamics(b, w.deck_link, restitution=deck, physicsClientId=c)
    closing, substep = [], w.substep
    alive = np.ones(num_envs, bool)            # an environment is probed up to its first end (a reset teleports)

    def recording(q):
        for k in np.nonzero(alive)[0]:
            for cp in pb.getContactPoints(w.robots[k], w.ground if push else w.boards[k], physicsClientId=c):
                if cp[3] >= 0 and (push or cp[4] >= 0):
                    v = point_velocity(c, w.robots[k], cp[3], cp[5]) - (0.0 if push else point_velocity(c, w.boards[k], cp[4], cp[6]))
                    closing.append(-v @ np.array(cp[7]))
        substep(q)
    w.substep = recording
    env.reset()
    path, changes, vz, ends, prev, alive_steps = [], 0, [], 0, None, 0
    for t in range(steps):
        _, _, done, _ = env.step(pusher.act() if push else torch.zeros(env.num_envs, 12))
        env.hold_phase(np.arange(env.num_envs), phase)
        done = done.cpu().numpy().astype(bool) if hasattr(done, "cpu") else np.asarray(done, bool)
        alive &= ~done
        on = env.frames["foot_on_deck"].copy()
        if prev is not None:
            changes += int((on != prev)[alive].sum())
            alive_steps += int(alive.sum())
        prev = on
        path.append(np.where(alive[:, None], env.state["body_pos"], np.nan))
        if alive.any():
            vz.append(float(np.abs(env.state["body_vel"][alive, 2]).mean()))
        ends += int(done.sum())
    dt = env.cfg.sim.dt * env.cfg.sim.substeps
    s = np.array(closing) if closing else np.zeros(1)
    return {"e": e, "threshold": threshold, "deck": deck, "path": np.array(path),
            "deck_contact_changes_per_foot_s": changes / max(4 * alive_steps * dt, 1e-9),
            "trunk_abs_vz": float(np.mean(vz)), "ends": ends, "contact_points": int(len(closing)),
            "closing_quantiles_50_90_99_999_max": [float(x) for x in np.quantile(s, [0.5, 0.9, 0.99, 0.999, 1.0])],
            "closing_share_above": {str(v): float(np.mean(s > v)) for v in (0.2, 0.5, 1.0)}}


def ride(a) -> dict:
    """The policy's ride of the protocol's trials, contact figures per phase window (module docstring)."""
    from papl.eval.tracking import run_trials
    ckpt, ev = trial_evaluation(a)
    rows = []

    def hook(env, t):
        f = env.frames
        on, touch = f["foot_on_deck"], f["foot_contact"]
        rows.append({"w": violation_window(env.phase), "on": on.copy(), "touch": touch.copy(),
                     "slip_deck": np.linalg.norm(f["foot_vel_rel_D"][..., :2], axis=-1) * on,
                     "slip_ground": np.linalg.norm(f["foot_vel_W"][..., :2], axis=-1) * (touch & ~on),
                     "roll": env.world.board_q[:, 0].copy(), "vz": env.state["body_vel"][:, 2].copy(),
                     "end": env.terminated.copy()})
    closing = {"deck": [], "ground": []}

    def wrap(policy, env):                 # the real closing speeds of the robot's contacts, before every physics step
        import pybullet as pb
        w, c = env.world, env.world.client
        substep = w.substep

        def recording(q):
            for k in range(w.n):
                for other, key in ((w.boards[k], "deck"), (w.ground, "ground")):
                    for cp in pb.getContactPoints(w.robots[k], other, physicsClientId=c):
                        if key == "deck" and cp[4] != w.deck_link:
                            continue
                        rel = point_velocity(c, w.robots[k], cp[3], cp[5]) - (point_velocity(c, other, cp[4], cp[6]) if key == "deck" else 0.0)
                        closing[key].append(-rel @ np.array(cp[7]))
            substep(q)
        w.substep = recording
        return policy
    n = len(ev.commands) * a.trials
    run_trials(ev.cfg.to_dict(), ckpt, ev.commands, 0, a.trials, None, n, a.duration_s, hook=hook,
               wrap_policy=wrap if a.closing else None)
    dt = ev.cfg.sim.dt * ev.cfg.sim.substeps
    keys = ("steps", "deck_changes", "contact_changes", "slip_R", "n_R", "slip_L", "n_L", "on", "roll2", "vz2")
    acc = {w: dict.fromkeys(keys, 0.0) for w in WINDOWS}
    alive, prev = np.ones(n, bool), None
    for r in rows:                         # a trial's first life only: after its first end it is left out
        for name in WINDOWS:
            m = alive & (r["w"] == name)
            if prev is not None:
                m &= prev["w"] == name     # a step and the one before it in the same window
            if not m.any():
                continue
            s = acc[name]
            s["steps"] += m.sum()
            s["on"] += r["on"][m].sum()
            if prev is not None:
                s["deck_changes"] += (r["on"][m] != prev["on"][m]).sum()
                s["contact_changes"] += (r["touch"][m] != prev["touch"][m]).sum()
            right_on = r["on"][m][:, RIGHT_FEET]
            s["slip_R"] += r["slip_deck"][m][:, RIGHT_FEET].sum()
            s["n_R"] += right_on.sum()
            left_ground = r["touch"][m][:, LEFT_FEET] & ~r["on"][m][:, LEFT_FEET]
            s["slip_L"] += r["slip_ground"][m][:, LEFT_FEET].sum()
            s["n_L"] += left_ground.sum()
            s["roll2"] += (r["roll"][m] ** 2).sum()
            s["vz2"] += (r["vz"][m] ** 2).sum()
        alive &= ~r["end"]
        prev = r
    out = {}
    for name, s in acc.items():
        T = max(s["steps"] * dt, 1e-9)
        steps = max(s["steps"], 1)
        out[name] = {"seconds": round(float(T), 1),
                     "deck_contact_changes_per_foot_s": round(float(s["deck_changes"] / (4 * T)), 3),
                     "contact_changes_per_foot_s": round(float(s["contact_changes"] / (4 * T)), 3),
                     "right_slip_on_deck": round(float(s["slip_R"] / max(s["n_R"], 1)), 4),
                     "left_slip_on_ground": round(float(s["slip_L"] / max(s["n_L"], 1)), 4),
                     "feet_on_deck": round(float(s["on"] / steps), 2),
                     "deck_roll_rms": round(float(np.sqrt(s["roll2"] / steps)), 4),
                     "trunk_vz_rms": round(float(np.sqrt(s["vz2"] / steps)), 4)}
    summary = {"checkpoint": os.path.abspath(ckpt), "trials": int(n), "overrides": list(a.overrides),
               "first_lives_ended": int((~alive).sum()), "windows": out}
    if a.closing:                          # every contact point of every trial (resets included: a sample)
        summary["closing_speed"] = {
            key: {"points": len(v), "quantiles_50_90_99_999": [round(float(x), 4) for x in np.quantile(v, [0.5, 0.9, 0.99, 0.999])],
                  "share_above": {str(t): round(float(np.mean(np.asarray(v) > t)), 5) for t in (0.1, 0.2, 0.5)}}
            for key, v in closing.items() if v}
    return summary


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_trial_args(p, trials=5, domain="test", checkpoint_required=False)     # --stand needs no policy
    p.add_argument("--stand", action="store_true", help="the zero-action stand on a stiff deck, no policy")
    p.add_argument("--cases", default="0:0.2:1,0.15:0.2:1,0.15:0.5:1,0.15:1:1,0.15:2:1,0.15:0.2:0",
                   help="--stand: e:threshold:deck,... (the first is the reference path)")
    p.add_argument("--num_envs", type=int, default=8, help="--stand: environments")
    p.add_argument("--steps", type=int, default=250, help="--stand: policy steps")
    p.add_argument("--push", action="store_true", help="--stand: the scripted push-off on the ground instead, its "
                   "robot-ground contacts' closing speeds")
    p.add_argument("--ground", type=float, default=1.0, help="--stand: the ground's restitution (1: the robot's own "
                   "coefficient where a falling robot meets it, as before session 22)")
    p.add_argument("--closing", action="store_true",
                   help="--checkpoint: also the real closing speeds of the robot-deck and robot-ground contact points (slow)")
    a = p.parse_args(argv)
    try:
        if a.stand:
            cases = parse_cases(a.cases)
            if a.num_envs < 1 or a.steps < 2:
                raise ValueError("--num_envs must be >= 1 and --steps >= 2")
            results = [stand(e, thr, deck, a.num_envs, a.steps, a.seed, a.ground, a.push) for e, thr, deck in cases]
            ref = results[0]["path"]
            print(f"{'e':>5s} {'thr':>5s} {'deck':>4s} {'changes/foot-s':>14s} {'|vz|':>7s} {'ends':>4s} {'drift m':>8s}  "
                  "real closing speed (m/s) 50/90/99/99.9/max, share > 0.2 / 0.5 / 1")
            for r in results:
                d = np.abs(r.pop("path") - ref)           # where both are still in their first episode
                r["drift_from_first_m"] = float(np.nanmax(d)) if np.isfinite(d).any() else 0.0
                q, sh = r["closing_quantiles_50_90_99_999_max"], r["closing_share_above"]
                print(f"{r['e']:5.2f} {r['threshold']:5.1f} {r['deck']:4.1f} {r['deck_contact_changes_per_foot_s']:14.3f} "
                      f"{r['trunk_abs_vz']:7.4f} {r['ends']:4d} {r['drift_from_first_m']:8.4f}  "
                      + "/".join(f"{x:.3f}" for x in q) + "  " + " / ".join(f"{v:.4f}" for v in sh.values()))
            print(json.dumps({"stand": results, "seed": a.seed, "ground": a.ground, "push": a.push}))
            return 0
        if a.checkpoint is None:
            raise ValueError("give --checkpoint (a policy's ride) or --stand")
        summary = ride(a)
    except (ValueError, ConfigError, CheckpointError, FileNotFoundError) as e:
        print(f"probe_restitution.py: error: {e}", file=sys.stderr)
        return 2
    for name, row in summary["windows"].items():
        print(f"{name:>8s} " + " ".join(f"{k} {v}" for k, v in row.items()))
    for key, row in summary.get("closing_speed", {}).items():
        print(f"closing speed, robot-{key}: {row}")
    print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
