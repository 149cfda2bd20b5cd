"""The belly camera and its deck mask (paper Sec. IV-B, Fig. 1 and Fig. 2 right).

A pinhole camera fixed under the Go1's trunk looks down at the deck.  The paper filters its RGB
image by the deck's colour in HSV space to a binary mask (robust to lighting and reflections),
then perturbs it with salt-and-pepper noise or blanks it; e_per sees the last five masks.

Two ways to the same mask:

* ``reference_masks``: PyBullet renders the RGB image (``getCameraImage``, ER_TINY_RENDERER),
  OpenCV thresholds it in HSV (``deck_mask_from_rgb``).  ~20 ms an image here: the ground truth.
* ``fast_masks``: the deck box (its eight corners, clipped at the near plane) projected through
  the same pinhole model and filled with OpenCV; the robot's leg parts (hip cylinders, thigh and
  calf boxes, foot spheres: the URDF's visual shapes) that lie on the camera's side of the deck's
  top plane are projected the same way and cut out of the mask, since they hide the deck.
  Vectorised over environments, one ``getLinkStates`` call per robot.

Camera frame: the image's columns run along the trunk's +x (forward), its rows from the trunk's
+y (left, top row) to -y; the optical axis is the trunk's -z.  Pixel (u, v) of a point with
camera coordinates (X right, Y up, Z along the axis) is u = c_u + f X / Z, v = c_v - f Y / Z.
"""
from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from papl.assets.build_urdf import BOARD
from papl.utils.rotations import euler_to_quat, quat_to_matrix

DECK_HSV_LOW = (140, 80, 30)       # OpenCV hue is degrees / 2: magenta (300 deg) is 150
DECK_HSV_HIGH = (160, 255, 255)


@dataclass(frozen=True)
class CameraSpec:
    """Pose in the trunk frame B and intrinsics (``camera`` keys of the distillation config)."""
    height: int = 128                   # image rows
    width: int = 256                    # image columns
    fov_x_deg: float = 120.0            # horizontal field of view (columns); square pixels
    offset_B: tuple = (0.0, 0.0, -0.06)  # camera centre in B, m: just under the trunk box (0.114 m tall)
    near: float = 0.02                  # m, near clipping plane
    far: float = 5.0

    @property
    def focal(self) -> float:
        return (self.width / 2) / math.tan(math.radians(self.fov_x_deg) / 2)

    @property
    def fov_y_deg(self) -> float:
        return math.degrees(2 * math.atan((self.height / 2) / self.focal))


def camera_frames(spec: CameraSpec, body_pos: np.ndarray, body_R: np.ndarray):
    """(eye (N, 3), R_cam (N, 3, 3)): columns of R_cam are the camera's right, up and optical axes in W."""
    eye = body_pos + np.einsum("nij,j->ni", body_R, np.asarray(spec.offset_B, float))
    right, up, axis = body_R[:, :, 0], body_R[:, :, 1], -body_R[:, :, 2]
    return eye, np.stack([right, up, axis], -1)


def deck_mask_from_rgb(rgb: np.ndarray) -> np.ndarray:
    """The deck's colour in HSV space -> binary mask (H, W) of uint8 0/1 (paper Sec. IV-B)."""
    import cv2
    hsv = cv2.cvtColor(np.ascontiguousarray(rgb[..., :3]), cv2.COLOR_RGB2HSV)
    return (cv2.inRange(hsv, DECK_HSV_LOW, DECK_HSV_HIGH) > 0).astype(np.uint8)


def reference_masks(client: int, spec: CameraSpec, body_pos: np.ndarray, body_R: np.ndarray) -> np.ndarray:
    """(N, H, W) masks from PyBullet's own renderer (TinyRenderer) and the HSV filter."""
    import pybullet as pb
    eye, Rc = camera_frames(spec, body_pos, body_R)
    proj = pb.computeProjectionMatrixFOV(spec.fov_y_deg, spec.width / spec.height, spec.near, spec.far,
                                         physicsClientId=client)
    out = np.zeros((len(eye), spec.height, spec.width), np.uint8)
    for k in range(len(eye)):
        view = pb.computeViewMatrix(eye[k].tolist(), (eye[k] + Rc[k, :, 2]).tolist(), Rc[k, :, 1].tolist(),
                                   physicsClientId=client)
        img = pb.getCameraImage(spec.width, spec.height, view, proj, renderer=pb.ER_TINY_RENDERER, shadow=0,
                                physicsClientId=client)
        rgb = np.reshape(np.asarray(img[2], dtype=np.uint8), (spec.height, spec.width, 4))
        out[k] = deck_mask_from_rgb(rgb)
    return out


# ---------------------------------------------------------------------- fast path
_BOX_CORNERS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float) / 2
_BOX_EDGES = [(i, j) for i in range(8) for j in range(i + 1, 8) if bin(i ^ j).count("1") == 1]


def leg_parts(urdf_path: str, link_names: list[str]) -> list[tuple[int, str, np.ndarray, np.ndarray, np.ndarray]]:
    """The visual shapes of the legs from the URDF: (link index, kind, points in the link frame,
    origin, radius) with kind ``hull`` (a box's corners, a cylinder's two rim circles) or ``sphere``."""
    root = ET.parse(urdf_path).getroot()
    index = {name: i for i, name in enumerate(link_names)}
    parts = []
    for link in root.findall("link"):
        name = link.get("name")
        if name not in index or not any(s in name for s in ("hip", "thigh", "calf", "foot")):
            continue
        for vis in link.findall("visual"):
            org = vis.find("origin")
            xyz = np.array([float(v) for v in (org.get("xyz", "0 0 0") if org is not None else "0 0 0").split()])
            rpy = [float(v) for v in (org.get("rpy", "0 0 0") if org is not None else "0 0 0").split()]
            R = quat_to_matrix(euler_to_quat(np.array(rpy)))     # URDF rpy: PyBullet's convention
            g = vis.find("geometry")[0]
            if g.tag == "box":
                size = np.array([float(v) for v in g.get("size").split()])
                pts = _BOX_CORNERS * size
            elif g.tag == "cylinder":
                r, h = float(g.get("radius")), float(g.get("length"))
                a = np.linspace(0, 2 * math.pi, 12, endpoint=False)
                ring = np.stack([r * np.cos(a), r * np.sin(a)], 1)
                pts = np.concatenate([np.c_[ring, np.full(12, -h / 2)], np.c_[ring, np.full(12, h / 2)]])
            elif g.tag == "sphere":
                parts.append((index[name], "sphere", np.zeros((1, 3)), xyz, np.array(float(g.get("radius")))))
                continue
            else:
                continue
            parts.append((index[name], "hull", pts @ R.T + xyz, xyz, np.array(0.0)))
    return parts


class FastDeckMasker:
    """Deck masks by projection (see the module docstring); same camera model as the reference."""

    def __init__(self, spec: CameraSpec, urdf_path: str | None = None, link_names: list[str] | None = None):
        self.spec = spec
        d = np.asarray(BOARD["deck_size"], float)
        self.deck_corners = _BOX_CORNERS * d                      # deck box in D, about its centre
        self.parts = leg_parts(urdf_path, link_names) if urdf_path and link_names else []
        self._flatten_parts()

    # -- geometry ------------------------------------------------------------------------------
    def _to_camera(self, pts_W: np.ndarray, eye: np.ndarray, Rc: np.ndarray) -> np.ndarray:
        return np.einsum("...ji,...j->...i", Rc, pts_W - eye)    # (.., 3): X right, Y up, Z along the axis

    def _pixels(self, cam: np.ndarray) -> np.ndarray:
        s = self.spec
        f = s.focal
        return np.stack([s.width / 2 + f * cam[..., 0] / cam[..., 2], s.height / 2 - f * cam[..., 1] / cam[..., 2]], -1)

    def _clipped_box(self, cam: np.ndarray) -> np.ndarray | None:
        """Vertices of a box (8 corners in camera coordinates) clipped at the near plane; None if all behind."""
        near = self.spec.near
        front = cam[:, 2] > near
        if not front.any():
            return None
        pts = [cam[front]]
        for i, j in _BOX_EDGES:
            if front[i] != front[j]:
                t = (near - cam[i, 2]) / (cam[j, 2] - cam[i, 2])
                pts.append((cam[i] + t * (cam[j] - cam[i]))[None])
        return np.concatenate(pts)

    def masks(self, body_pos, body_R, deck_pos, deck_R, link_pos=None, link_R=None) -> np.ndarray:
        """(N, H, W) uint8 masks.  ``link_pos`` (N, L, 3) / ``link_R`` (N, L, 3, 3): URDF link frames of
        the robot (``link_frames``); without them no occlusion is drawn."""
        import cv2
        s, n = self.spec, len(body_pos)
        eye, Rc = camera_frames(s, body_pos, body_R)
        out = np.zeros((n, s.height, s.width), np.uint8)
        corners_W = deck_pos[:, None] + np.einsum("nij,kj->nki", deck_R, self.deck_corners)
        cam = self._to_camera(corners_W, eye[:, None], Rc[:, None])
        top_n = deck_R[:, :, 2]                                          # deck normal in W
        top_p = deck_pos + top_n * (BOARD["deck_size"][2] / 2)
        cam_side = np.sign(np.einsum("ni,ni->n", eye - top_p, top_n))   # +1: the camera looks from above
        have_parts = link_pos is not None and len(self.parts) > 0
        if have_parts:
            # every part's points at once: W, camera coordinates, pixels, side of the deck's top plane
            P_W = link_pos[:, self._pt_link] + np.einsum("npij,pj->npi", link_R[:, self._pt_link], self._pt_local)
            P_c = self._to_camera(P_W, eye[:, None], Rc[:, None])
            P_px = (self._pixels(np.where(P_c[..., 2:3] > s.near, P_c, s.near)) - 0.5) * _SCALE
            side = np.einsum("npi,ni->np", P_W - top_p[:, None], top_n) * cam_side[:, None]
            side = np.add.reduceat(side, self._pt_start, axis=1) / self._pt_count        # (N, parts)
            front = P_c[..., 2] > s.near
            occl = (side > 0) & (np.add.reduceat(front, self._pt_start, axis=1) >= np.minimum(self._pt_count, 3))
        for k in range(n):
            poly = self._clipped_box(cam[k])
            if poly is None:
                continue
            px = (self._pixels(poly) - 0.5) * _SCALE
            hull = cv2.convexHull(np.round(px).clip(-2**28, 2**28).astype(np.int32))
            cv2.fillConvexPoly(out[k], hull, 1, lineType=cv2.LINE_8, shift=_SHIFT)
            if not have_parts:
                continue
            for j in np.nonzero(occl[k])[0]:
                a, b = self._pt_start[j], self._pt_start[j] + self._pt_count[j]
                if self._pt_kind[j] == "sphere":
                    r = s.focal * self._pt_radius[j] / P_c[k, a, 2] * _SCALE
                    c = P_px[k, a]
                    cv2.circle(out[k], (int(round(c[0])), int(round(c[1]))), int(round(r)), 0, -1,
                               lineType=cv2.LINE_8, shift=_SHIFT)
                else:
                    q = P_px[k, a:b][front[k, a:b]]
                    h = cv2.convexHull(np.round(q).clip(-2**28, 2**28).astype(np.int32))
                    cv2.fillConvexPoly(out[k], h, 0, lineType=cv2.LINE_8, shift=_SHIFT)
        return out

    def _flatten_parts(self) -> None:
        links, local, start, count, kind, radius = [], [], [], [], [], []
        i = 0
        for link, k, pts, origin, rad in self.parts:
            P = pts if k == "hull" else origin[None]
            links += [link] * len(P); local.append(P); start.append(i); count.append(len(P))
            kind.append(k); radius.append(float(rad)); i += len(P)
        self._pt_link = np.array(links, int)
        self._pt_local = np.concatenate(local) if local else np.zeros((0, 3))
        self._pt_start, self._pt_count = np.array(start, int), np.array(count, int)
        self._pt_kind, self._pt_radius = kind, np.array(radius)


_SHIFT = 4                      # fillConvexPoly's fractional bits: sub-pixel vertices
_SCALE = float(1 << _SHIFT)


def link_frames(client: int, robots: list, num_links: int) -> tuple[np.ndarray, np.ndarray]:
    """URDF link frames of every robot's links: (N, L, 3) positions, (N, L, 3, 3) rotations."""
    import pybullet as pb
    ids = list(range(num_links))
    pos, quat = np.zeros((len(robots), num_links, 3)), np.zeros((len(robots), num_links, 4))
    for k, r in enumerate(robots):
        st = pb.getLinkStates(r, ids, computeForwardKinematics=1, physicsClientId=client)
        pos[k] = [s[4] for s in st]
        quat[k] = [s[5] for s in st]
    return pos, quat_to_matrix(quat.reshape(-1, 4)).reshape(len(robots), num_links, 3, 3)


def robot_link_names(client: int, robot: int) -> list[str]:
    import pybullet as pb
    return [pb.getJointInfo(robot, j, physicsClientId=client)[12].decode() for j in
            range(pb.getNumJoints(robot, physicsClientId=client))]


def default_urdf() -> str:
    return os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                        "resources", "urdf", "go1.urdf")


def augment(masks: np.ndarray, rng: np.random.Generator, p_noise: float, noise_density: float,
            p_blank: float) -> np.ndarray:
    """Training augmentation (Fig. 2): salt-and-pepper noise with probability ``p_noise`` (each pixel
    flipped with probability ``noise_density``), or the whole frame blanked with ``p_blank``."""
    m = masks.copy()
    n = len(m)
    u = rng.random(n)
    blank = u < p_blank
    noisy = (u >= p_blank) & (u < p_blank + p_noise)
    m[blank] = 0
    if noisy.any():
        flip = rng.random((int(noisy.sum()),) + m.shape[1:]) < noise_density
        m[noisy] ^= flip.astype(np.uint8)
    return m


def random_poses(world, k: int, rng: np.random.Generator, q0: np.ndarray) -> None:
    """Place robot and board of environment ``k`` in a random relative pose: the body over the deck
    (shifted, tilted, turned, joints bent), in one pose of five shifted so far that the deck is partly
    or wholly out of view, the board yawed and its deck rolled."""
    from papl.utils.rotations import euler_to_quat
    o = world.origins[k]
    dx, dy = rng.uniform(-0.15, 0.15), rng.uniform(-0.1, 0.1)
    if rng.random() < 0.2:
        dx += rng.choice([-1.0, 1.0]) * rng.uniform(0.3, 0.8)
        dy += rng.choice([-1.0, 1.0]) * rng.uniform(0.0, 0.4)
    rpy = [rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4), rng.uniform(-0.8, 0.8)]
    world.reset_board(k, o + [0.0, 0.0, BOARD["wheel_radius"]], euler_to_quat([0.0, 0.0, rng.uniform(-0.3, 0.3)]),
                      [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], deck_roll=rng.uniform(-0.25, 0.25))
    world.reset_robot(k, o + [dx, dy, rng.uniform(0.28, 0.45)], euler_to_quat(rpy), [0.0, 0.0, 0.0],
                      q0 + rng.uniform(-0.4, 0.4, 12))


def iou(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per-image intersection over union of (N, H, W) binary masks; two empty masks agree (1)."""
    inter = (a & b).reshape(len(a), -1).sum(1)
    union = (a | b).reshape(len(a), -1).sum(1)
    return np.where(union == 0, 1.0, inter / np.maximum(union, 1))


def mask_agreement(num_poses: int = 100, seed: int = 0, spec: CameraSpec | None = None) -> dict:
    """Fast path against PyBullet's renderer over random robot-board poses (one environment, reset
    per pose).  Returns the IoUs and the time each path took per mask (s)."""
    import time
    from papl.config import load_config
    from papl.envs.robot import crouch_posture
    from papl.envs.world import SkateWorld
    spec = spec or CameraSpec()
    cfg = load_config("papl")
    w = SkateWorld(cfg, 1, with_robot=True)
    try:
        names = robot_link_names(w.client, w.robots[0])
        fast = FastDeckMasker(spec, default_urdf(), names)
        q0 = crouch_posture(cfg.robot.crouch.hip_to_foot, cfg.robot.crouch.foot_inset)
        rng = np.random.default_rng(seed)
        ious, t_ref, t_fast, empty = [], 0.0, 0.0, 0
        for _ in range(num_poses):
            random_poses(w, 0, rng, q0)
            s = w.read_full_state()
            t = time.perf_counter()
            ref = reference_masks(w.client, spec, s["body_pos"], s["body_R"])
            t_ref += time.perf_counter() - t
            t = time.perf_counter()
            lp, lR = link_frames(w.client, w.robots, len(names))
            m = fast.masks(s["body_pos"], s["body_R"], s["deck_pos"], s["deck_R"], lp, lR)
            t_fast += time.perf_counter() - t
            ious.append(float(iou(ref, m)[0]))
            empty += int(ref.sum() == 0)
        return {"ious": ious, "ref_s_per_mask": t_ref / num_poses, "fast_s_per_mask_single": t_fast / num_poses,
                "poses_deck_out_of_view": empty}
    finally:
        w.close()


def fast_rate(num_envs: int = 32, repeats: int = 20, seed: int = 0, spec: CameraSpec | None = None) -> float:
    """Masks per second of the fast path for ``num_envs`` environments at once (link reads included)."""
    import time
    from papl.config import load_config
    from papl.envs.robot import crouch_posture
    from papl.envs.world import SkateWorld
    spec = spec or CameraSpec()
    cfg = load_config("papl")
    w = SkateWorld(cfg, num_envs, with_robot=True)
    try:
        names = robot_link_names(w.client, w.robots[0])
        fast = FastDeckMasker(spec, default_urdf(), names)
        q0 = crouch_posture(cfg.robot.crouch.hip_to_foot, cfg.robot.crouch.foot_inset)
        rng = np.random.default_rng(seed)
        for k in range(num_envs):
            random_poses(w, k, rng, q0)
        s = w.read_full_state()
        times = []
        for _ in range(repeats):
            t = time.perf_counter()
            lp, lR = link_frames(w.client, w.robots, len(names))
            fast.masks(s["body_pos"], s["body_R"], s["deck_pos"], s["deck_R"], lp, lR)
            times.append(time.perf_counter() - t)
        return num_envs / float(np.median(times))
    finally:
        w.close()
