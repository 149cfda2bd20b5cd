#!/usr/bin/env python
"""Load a trained PAPL policy, export it as TorchScript (and ONNX on request), and ride with it.

  python scripts/play.py --task papl                       # newest run, last checkpoint
  python scripts/play.py --task papl --load_run <dir> --checkpoint 500 --steps 500 --export_onnx
  python scripts/play.py --policy resources/policies/papl --video ride.mp4 --command 1.0,0.3
  python scripts/play.py --student --task papl_distill     # the distilled student (newest run)

Teacher (a PPO checkpoint): the exported policy lands in <run>/exported/policy.pt, a TorchScript
module taking the actor's observation groups concatenated in the order printed
(runner.obs_groups.actor) and returning the 12 joint-position offsets.  Student (--student, a
distillation checkpoint): <run>/exported/student.pt takes the observation history (B, 10, 45),
oldest first, and the last 5 belly-camera masks (B, 5, 128, 256) and returns (joint_targets
(B, 12: q0 + action_scale * actions, the PD targets), actions (B, 12), z_per_hat, x_ext_hat,
z_int_hat); its estimators run over these explicit windows (Table II's inputs), so it carries no
recurrent state between calls.  Either export is checked against the eager module on real
inputs (max difference 1e-5) before the ride.  --video writes an MP4 (or a GIF) from a chase camera
(PyBullet's CPU renderer), with the student's mask inset.  --export is accepted (play always
exports).
"""
import argparse
import json
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)


from papl.config import ConfigError, apply_overrides, set_by_path  # noqa: E402
from papl.tasks import get_task_config, split_run_config, task_names, train_cfg  # noqa: E402


def chase_image(env, k: int = 0, width: int = 480, height: int = 360, distance: float = 1.4):
    """An RGB picture of environment ``k`` from behind and to the side (PyBullet TinyRenderer)."""
    import numpy as np
    import pybullet as pb
    w = env.world
    follow = "deck" if env.with_board else "body"          # go1_walk: follow the trunk
    target = env.state[f"{follow}_pos"][k]
    R = env.state["board_R" if env.with_board else "body_R"][k]
    yaw = float(np.degrees(np.arctan2(R[1, 0], R[0, 0])))
    view = pb.computeViewMatrixFromYawPitchRoll(target.tolist(), distance, yaw - 45.0, -25.0, 0.0, 2,
                                                physicsClientId=w.client)
    proj = pb.computeProjectionMatrixFOV(50.0, width / height, 0.05, 20.0, physicsClientId=w.client)
    img = pb.getCameraImage(width, height, view, proj, renderer=pb.ER_TINY_RENDERER, physicsClientId=w.client)
    return np.reshape(np.asarray(img[2], dtype=np.uint8), (height, width, 4))[..., :3]


def snapshot(env, path: str) -> str:
    import cv2
    cv2.imwrite(path, cv2.cvtColor(chase_image(env), cv2.COLOR_RGB2BGR))
    return path


class VideoWriter:
    """A film of environment 0, every ``every``-th policy step; an optional mask inset.  ``path`` ending in
    .gif: an animated GIF (Pillow, matplotlib's dependency; for README pages), else an MP4 (OpenCV)."""

    def __init__(self, path: str, fps: float, width: int = 480, height: int = 360):
        import cv2
        os.makedirs(os.path.dirname(os.path.abspath(path)) or ".", exist_ok=True)
        self.gif = path.lower().endswith(".gif")
        self.fps, self._gif_frames = fps, []
        if not self.gif:
            self.w = cv2.VideoWriter(path, cv2.VideoWriter_fourcc(*"mp4v"), fps, (width, height))
            if not self.w.isOpened():
                raise OSError(f"OpenCV cannot write {path}")
        self.path, self.size, self.frames = path, (width, height), 0

    def add(self, rgb, mask=None, text: str = "") -> None:
        import cv2
        import numpy as np
        bgr = cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)
        if bgr.shape[1::-1] != self.size:
            bgr = cv2.resize(bgr, self.size, interpolation=cv2.INTER_AREA)
        if mask is not None and self.size[0] >= 176 and self.size[1] >= 96:    # room for the 160 x 80 inset
            inset = cv2.resize((mask * 255).astype(np.uint8), (160, 80), interpolation=cv2.INTER_NEAREST)
            bgr[8:88, -168:-8] = cv2.cvtColor(inset, cv2.COLOR_GRAY2BGR)
            cv2.rectangle(bgr, (self.size[0] - 169, 7), (self.size[0] - 7, 89), (255, 255, 255), 1)
        if text:
            scale = 0.45 * self.size[0] / 480
            cv2.putText(bgr, text, (8, self.size[1] - 10), cv2.FONT_HERSHEY_SIMPLEX, scale, (255, 255, 255), 1)
        if self.gif:
            self._gif_frames.append(cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB))
        else:
            self.w.write(bgr)
        self.frames += 1

    def close(self) -> None:
        if not self.gif:
            self.w.release()
            return
        from PIL import Image
        if not self._gif_frames:
            raise ValueError(f"no frames for {self.path} (--steps 0?)")
        images = [Image.fromarray(f).quantize(colors=128, method=Image.Quantize.MEDIANCUT) for f in self._gif_frames]
        images[0].save(self.path, save_all=True, append_images=images[1:], duration=int(round(1000.0 / self.fps)),
                       loop=0, optimize=True)


def parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", help=f"one of {task_names()} (default papl; papl_distill with --student)")
    p.add_argument("--load_run")
    p.add_argument("--checkpoint", type=int)
    p.add_argument("--policy", help="a run folder, a model_N.pt or a shipped policy folder (instead of "
                                    "--task/--load_run/--checkpoint)")
    p.add_argument("--student", action="store_true", help="the checkpoint is a distilled student (papl_distill)")
    p.add_argument("--export", action="store_true", help="accepted: play always exports")
    p.add_argument("--num_envs", type=int, default=4)
    p.add_argument("--steps", type=int, default=250, help="policy steps to ride (0: export only)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--device", default="cpu", help="torch device of the policy")
    p.add_argument("--log_root", default=os.path.join(ROOT, "logs"))
    p.add_argument("--export_onnx", action="store_true")
    p.add_argument("--headless", action="store_true", help="accepted for legged_gym compatibility")
    p.add_argument("--frames", help="save PNG snapshots of environment 0 here (PyBullet's CPU renderer)")
    p.add_argument("--frame_every", type=int, default=50, help="policy steps between snapshots")
    p.add_argument("--video", help="write a film of environment 0 here (chase camera): an MP4, or a GIF if the "
                                   "name ends in .gif")
    p.add_argument("--video_size", default="480x360", help="the film's WIDTHxHEIGHT in pixels")
    p.add_argument("--video_every", type=int, default=2, help="policy steps between video frames (2: 25 fps)")
    p.add_argument("--command", help="hold this command 'c_v,c_omega' in every environment")
    p.add_argument("--phase_period", type=float, help="T_phi for every environment, s")
    p.add_argument("--stochastic", action="store_true",
                   help="act as in training: the policy's mean plus its Gaussian exploration noise (seeded by "
                        "--seed; not for --student); default: the mean action of the exported policy")
    p.add_argument("--protocol", choices=("test", "train"),
                   help="ride under the evaluation protocol (evaluate.py, Sec. V-B): x_int from this Table I "
                        "column, phi0 = pi, T_phi = 10 s, a body perturbation every 4 s, the training aids off")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    a = p.parse_args(argv)
    a.task = a.task or ("papl_distill" if a.student else "papl")
    if a.task not in task_names():
        p.error(f"unknown task {a.task!r}; valid tasks: {task_names()}")
    if a.command is not None:
        try:
            a.command = [float(v) for v in a.command.split(",")]
            assert len(a.command) in (2, 3)
        except (ValueError, AssertionError):
            p.error(f"--command wants 'c_v,c_omega' (go1_walk: 'v_x,v_y,omega_z'), got {a.command!r}")
    if a.stochastic and a.student:
        p.error("--stochastic plays a PPO policy's exploration noise: a student has none")
    if a.video_every < 1 or a.num_envs < 1 or a.steps < 0:
        p.error("--video_every and --num_envs must be >= 1, --steps >= 0")
    try:
        a.video_size = tuple(int(v) for v in a.video_size.lower().split("x"))
        assert len(a.video_size) == 2 and min(a.video_size) >= 64
    except (ValueError, AssertionError):
        p.error(f"--video_size wants WIDTHxHEIGHT, each >= 64 pixels, got {a.video_size!r}")
    return a


def load_config_for(a, saved: dict):
    """The config the policy was trained with (``saved``: config.yaml beside the checkpoint), then the flags."""
    if a.protocol is not None:                      # the evaluation's config (evaluate.py), then the flags
        from papl.eval.tracking import Protocol, protocol_config
        stored_task, _ = split_run_config(saved)
        task, cfg = protocol_config(saved, a.task if (a.policy is None and stored_task is None) else None,
                                    Protocol(domain=a.protocol, seed=a.seed))
    else:
        stored_task, saved = split_run_config(saved)
        task = a.task if (a.policy is None or stored_task is None) else stored_task
        cfg = get_task_config(task, saved)
    set_by_path(cfg, "env.num_envs", a.num_envs)
    set_by_path(cfg, "env.seed", a.seed)
    set_by_path(cfg, "env.device", a.device)
    set_by_path(cfg, "env.num_workers", 0)
    if a.command is not None:
        set_by_path(cfg, "commands.curriculum.enabled", False)
        set_by_path(cfg, "commands.resampling_time_s", 1e9)
    if a.phase_period is not None:
        set_by_path(cfg, "phase.period_range", [a.phase_period, a.phase_period])
    if a.student:
        for k in ("p_noise", "p_blank"):               # riding, not training: clean masks
            set_by_path(cfg, f"camera.augment.{k}", 0.0)
    apply_overrides(cfg, a.set)
    return task, cfg


def main(argv=None):
    a = parse(argv)
    import numpy as np
    import torch
    from papl.envs.registry import env_class
    from papl.envs.skate_env import CARVING, PUSHING
    from papl.runners.papl_runner import CheckpointError, find_checkpoint, loaded_runner, resolve_policy
    from papl.utils.device import check_device
    try:
        check_device(a.device)
        path, saved = resolve_policy(a.policy or find_checkpoint(a.log_root, a.task, a.load_run, a.checkpoint))
        task, cfg = load_config_for(a, saved)
    except (CheckpointError, ConfigError, ValueError) as e:
        sys.exit(f"error: {e}")
    env = env_class(cfg)(cfg)
    if a.command is not None and len(a.command) != env.num_commands:
        sys.exit(f"error: --command wants {env.num_commands} values for task {task}, got {len(a.command)}")
    export_dir = os.path.join(os.path.dirname(path), "exported")
    if a.student:
        from papl.modules.estimators import ExportedStudent
        from papl.runners.dagger_runner import DaggerRunner, load_student_checkpoint
        try:
            stored = load_student_checkpoint(path)
            runner = DaggerRunner(env, cfg, None, log_dir=None, device=a.device,
                                  teacher_state=stored["teacher_actor_state_dict"])
            runner.load(path, with_optimizer=False)
        except (CheckpointError, ValueError) as e:
            sys.exit(f"error: {e}")
        student = runner.student.eval()
        exp = ExportedStudent(student, env.q0, cfg.robot.action_scale, cfg.robot.clip_actions).eval()
        oh, mh = torch.from_numpy(runner.obs_hist), torch.from_numpy(runner.mask_hist)
        os.makedirs(export_dir, exist_ok=True)
        with torch.no_grad():
            jit = torch.jit.trace(exp, (oh, mh), check_trace=False)
        export_path = os.path.join(export_dir, "student.pt")
        jit.save(export_path)
        if a.export_onnx:
            torch.onnx.export(exp, (oh, mh), os.path.join(export_dir, "student.onnx"),
                              input_names=["obs_history", "masks"],
                              output_names=["joint_targets", "actions", "z_per", "x_ext", "z_int"], dynamo=False)
        jit = torch.jit.load(export_path)
        with torch.inference_mode():
            diff = max((x - y).abs().max().item() if x.numel() else 0.0 for x, y in zip(jit(oh, mh), exp(oh, mh)))
        groups, input_dim = ["obs_history", "masks"], [list(oh.shape[1:]), list(mh.shape[1:])]

        def act(obs):
            return jit(torch.from_numpy(runner.obs_hist), torch.from_numpy(runner.mask_hist))[1]
    else:
        try:
            runner = loaded_runner(env, cfg, path, a.device)
        except CheckpointError as e:
            sys.exit(f"error: {e}")
        runner.export_policy_to_jit(export_dir, "policy.pt")
        if a.export_onnx:
            runner.export_policy_to_onnx(export_dir, "policy.onnx")
        export_path = os.path.join(export_dir, "policy.pt")
        policy = runner.get_inference_policy()
        jit = torch.jit.load(export_path)
        groups = train_cfg(cfg)["obs_groups"]["actor"]
        obs = env.get_observations()
        with torch.inference_mode():
            diff = (jit(torch.cat([obs[g] for g in groups], -1)) - policy(obs)).abs().max().item()
        input_dim = int(sum(obs[g].shape[1] for g in groups))

        actor = runner.alg.get_policy()
        torch.manual_seed(a.seed)                  # rsl-rl's distribution samples from torch's generator

        def act(obs):
            if a.stochastic:                       # the training-time policy: its mean plus its noise
                return actor(obs, stochastic_output=True)
            return jit(torch.cat([obs[g] for g in groups], -1))
    if diff > 1e-5:
        sys.exit(f"error: exported policy differs from the checkpoint's by {diff}")
    if a.command is not None:
        env.commands[:] = a.command
        env.refresh_observations()
        if a.student:
            runner.reset_histories(np.arange(env.num_envs))
    obs = env.get_observations()
    ep_len, lengths, rets, ret = np.zeros(env.num_envs), [], [], np.zeros(env.num_envs)
    keys = (("feet_on_deck", "feet_on_ground", "trunk_or_thigh_contact", "body_height_above_deck", "board_speed",
             "board_yaw_rate", "command_v", "command_w", "carving", "pushing") if env.with_board else
            ("feet_on_ground", "trunk_or_thigh_contact", "body_height", "body_speed_x", "body_speed_y",
             "body_yaw_rate", "command_vx", "command_vy", "command_wz"))
    stats = {k: [] for k in keys}
    frames = []
    if a.frames:
        os.makedirs(a.frames, exist_ok=True)
    video = VideoWriter(a.video, fps=1.0 / (env.dt * a.video_every), width=a.video_size[0],
                        height=a.video_size[1]) if a.video else None
    with torch.inference_mode():
        for t in range(a.steps):
            obs, rew, done, _ = env.step(act(obs))
            if a.command is not None:
                env.commands[:] = a.command
            if a.student:
                runner.observe(obs["o"].cpu().numpy(), done.cpu().numpy())
            ep_len += 1; ret += rew.cpu().numpy()
            d = done.cpu().numpy()
            lengths += list(ep_len[d]); rets += list(ret[d]); ep_len[d] = 0; ret[d] = 0
            f = env.frames
            stats["trunk_or_thigh_contact"].append((env.world.body_collision | env.world.thigh_collision.any(1)).mean())
            if not env.with_board:                                   # go1_walk
                stats["feet_on_ground"].append(f["foot_contact"].sum(1).mean())
                stats["body_height"].append(env.state["body_pos"][:, 2].mean())
                for i, ax in enumerate("xy"):
                    stats[f"body_speed_{ax}"].append(f["body_vel_B"][:, i].mean())
                stats["body_yaw_rate"].append(f["body_angvel_B"][:, 2].mean())
                for i, c in enumerate(("vx", "vy", "wz")):
                    stats[f"command_{c}"].append(env.commands[:, i].mean())
            else:
                stats["feet_on_deck"].append(f["foot_on_deck"].sum(1).mean())
                stats["feet_on_ground"].append(f["foot_on_ground"].sum(1).mean())
                stats["body_height_above_deck"].append((env.state["body_pos"][:, 2] - env.state["deck_pos"][:, 2]).mean())
                stats["board_speed"].append(f["board_vel_S"][:, 0].mean())
                stats["board_yaw_rate"].append(f["deck_angvel_S"][:, 2].mean())
                stats["command_v"].append(env.commands[:, 0].mean()); stats["command_w"].append(env.commands[:, 1].mean())
                stats["carving"].append((env.mode == CARVING).mean())
                stats["pushing"].append((env.mode == PUSHING).mean())
            if a.frames and t % a.frame_every == 0:
                frames.append(snapshot(env, os.path.join(a.frames, f"frame_{t:04d}.png")))
            if video is not None and t % a.video_every == 0:
                if env.with_board:
                    mode = {0: "CARVING", 1: "PUSHING", 2: "TRANSITION"}[int(env.mode[0])]
                    text = (f"t {t * env.dt:5.1f} s  {mode:10s} c=({env.commands[0, 0]:.2f}, {env.commands[0, 1]:+.2f})  "
                            f"v {f['deck_vel_S'][0, 0]:+.2f} m/s  w {f['deck_angvel_S'][0, 2]:+.2f} rad/s")
                else:
                    text = (f"t {t * env.dt:5.1f} s  c=({env.commands[0, 0]:.2f}, {env.commands[0, 1]:.2f}, "
                            f"{env.commands[0, 2]:+.2f})  v {f['body_vel_B'][0, 0]:+.2f} m/s")
                video.add(chase_image(env, width=a.video_size[0], height=a.video_size[1]),
                          runner.mask_hist[0, -1] if a.student else None, text)
    if video is not None:
        video.close()
    print(json.dumps({"checkpoint": path, "task": task, "student": bool(a.student), "stochastic": bool(a.stochastic),
                      "protocol": a.protocol,
                      "exported": export_path,
                      "input_groups": groups, "input_dim": input_dim,
                      "export_max_abs_diff": diff, "steps": a.steps, "episodes_ended": len(lengths),
                      "mean_episode_length_s": float(np.mean(lengths)) * env.dt if lengths else None,
                      "mean_return_ended": float(np.mean(rets)) if rets else None,
                      "blowups": env.blowups_total, "video": a.video, "video_frames": video.frames if video else 0,
                      "means": {k: round(float(np.mean(v)), 3) for k, v in stats.items()} if a.steps else {},
                      "frames": frames}))
    env.close()


if __name__ == "__main__":
    main()
