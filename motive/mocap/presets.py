"""Joint-name mappings from captured skeletons onto motive bodies.

A *mapping* says which capture joint stands at the place of each motive joint:
``{"right_elbow": "LowerArm_R", ...}`` (motive joint -> capture joint name).
The capture joint's **position** marks the motive joint; the direction from a
mapped joint to a mapped child is the segment direction the retargeting
reproduces (see :mod:`motive.mocap.retarget`). Motive joints left out are
carried rigidly by their parent.

Presets
-------
``bandai``
    Bandai Namco Research Motion (21 joints, ``Hips``, ``UpperArm_R``,
    ``LowerLeg_L``...; centimetres; rest offsets along each joint's local X).
``cmu``
    The CMU Graphics Lab skeleton as converted to BVH (``Hips``,
    ``LeftUpLeg``, ``RightForeArm``, ``LowerBack``...; units of
    ``2.54 / 0.45`` cm).
``mixamo``
    Adobe Mixamo (``mixamorig:Hips``, ``mixamorig:LeftForeArm``...;
    centimetres; any ``namespace:`` prefix is ignored when matching).

A user mapping is a dict or a TOML/JSON file, either flat
(``right_elbow = "LowerArm_R"``) or under a ``[joints]`` table, optionally
with ``name``, ``scale`` (metres per file unit) and ``up`` (``"y"`` or
``"z"``, the capture's up axis).

Keypoint presets (:data:`KEYPOINT_PRESETS`, for 3D keypoint files: :mod:`motive.mocap.keypoints`)
------------------------------------------------------------------------------------------------
Joint positions only, no rotations. Every one is right-handed; left and
right are the subject's own; the reader takes the vertical from the
recording's median torso, so the camera's tilt and up axis do not matter.
Points in file order (the order of a file without a header):

``kinect-v1``
    Kinect for Windows SDK 1.x (``NUI_SKELETON_POSITION_INDEX`` order), 20
    points, metres, camera space (``y`` up, ``z`` away from the camera):
    HipCenter Spine ShoulderCenter Head ShoulderLeft ElbowLeft WristLeft
    HandLeft ShoulderRight ElbowRight WristRight HandRight HipLeft KneeLeft
    AnkleLeft FootLeft HipRight KneeRight AnkleRight FootRight.
    hip = HipCenter, spine = Spine, neck = ShoulderCenter, toe = Foot.
``kinect-v2``
    SDK 2.0 (``JointType`` order), 25 points, metres, camera space as v1:
    SpineBase SpineMid Neck Head ShoulderLeft ElbowLeft WristLeft HandLeft
    ShoulderRight ElbowRight WristRight HandRight HipLeft KneeLeft AnkleLeft
    FootLeft HipRight KneeRight AnkleRight FootRight SpineShoulder
    HandTipLeft ThumbLeft HandTipRight ThumbRight.
    hip = SpineBase, spine = SpineMid, neck = SpineShoulder (where the
    shoulders join; Kinect's Neck is above it and unused).
``mediapipe-pose``
    MediaPipe Pose world landmarks, 33 points, metres, origin between the
    hips, ``x`` the image's right, ``y`` down, ``z`` away from the camera:
    nose left_eye_inner left_eye left_eye_outer right_eye_inner right_eye
    right_eye_outer left_ear right_ear mouth_left mouth_right left_shoulder
    right_shoulder left_elbow right_elbow left_wrist right_wrist left_pinky
    right_pinky left_index right_index left_thumb right_thumb left_hip
    right_hip left_knee right_knee left_ankle right_ankle left_heel
    right_heel left_foot_index right_foot_index.
    Derived: hip = mean of the hips, neck = mean of the shoulders, spine =
    mean of both, head = mean of the ears, hand = mean of index and pinky;
    toe = foot_index.
``coco-17``
    COCO's keypoints lifted to 3D, 17 points, metres, any right-handed axes:
    nose left_eye right_eye left_ear right_ear left_shoulder right_shoulder
    left_elbow right_elbow left_wrist right_wrist left_hip right_hip
    left_knee right_knee left_ankle right_ankle.
    Derived hip, spine, neck, head as for MediaPipe; no hand or toe points
    (wrists and ankles carried rigidly, their orientation unknown).
``h36m-17``
    Human3.6M's 17 joints as 3D lifters give them (VideoPose3D order),
    metres, any right-handed axes (the dataset's world has ``z`` up, camera
    space ``y`` down):
    Hip RHip RKnee RFoot LHip LKnee LFoot Spine Thorax Nose Head LShoulder
    LElbow LWrist RShoulder RElbow RWrist.
    neck = Thorax, ankle = Foot; no hand or toe points.

A user mapping for keypoints is the same file format, mapping motive joints
to point names, with an optional ``points`` list giving the order of a file
without a header; its ``scale`` defaults to 1 (metres).
"""

from __future__ import annotations

import functools
import json
import os
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

from .bvh_types import BVH

__all__ = ["SkeletonMapping", "PRESETS", "preset", "detect_skeleton", "load_mapping", "mapping_from_dict",
           "resolve_mapping", "KeypointPreset", "KEYPOINT_PRESETS"]


@dataclass(frozen=True)
class SkeletonMapping:
    """Which capture joint marks each motive joint.

    Parameters
    ----------
    name : str
        A label (``"bandai"``, ``"cmu"``, ``"mixamo"``, or the user's).
    joints : mapping of str to tuple of str
        Motive joint -> candidate capture joint names, first present wins.
        Matching ignores a ``namespace:`` prefix on the capture's names.
    scale : float
        Metres per capture length unit (``0.01`` for centimetres).
    up : {"y", "z"}
        The capture's up axis.
    """

    name: str
    joints: Mapping[str, tuple[str, ...]]
    scale: float = 0.01
    up: str = "y"

    def __post_init__(self) -> None:
        joints = {str(k): (v,) if isinstance(v, str) else tuple(str(x) for x in v) for k, v in dict(self.joints).items()}
        if not joints:
            raise ValueError(f"skeleton mapping {self.name!r}: maps no joint")
        for k, v in joints.items():
            if not v:
                raise ValueError(f"skeleton mapping {self.name!r}: motive joint {k!r} has no capture joint name")
        if self.up not in ("y", "z"):
            raise ValueError(f"skeleton mapping {self.name!r}: up must be 'y' or 'z', got {self.up!r}")
        if not (float(self.scale) > 0):
            raise ValueError(f"skeleton mapping {self.name!r}: scale must be > 0, got {self.scale!r}")
        object.__setattr__(self, "joints", joints)
        object.__setattr__(self, "scale", float(self.scale))

    def resolve(self, bvh: BVH) -> dict[str, int]:
        """Motive joint -> capture joint index, for the joints ``bvh`` has.

        Exact names win over names matched without a ``namespace:`` prefix.
        For the presets the answer is remembered per list of joint names (a
        folder of clips from one skeleton resolves once).
        """
        if PRESETS.get(self.name) is self:
            return dict(_resolve_preset(self.name, bvh.names))
        return self._resolve(bvh.names)

    def _resolve(self, names: tuple[str, ...]) -> dict[str, int]:
        exact = {n: i for i, n in enumerate(names)}
        bare: dict[str, int] = {}
        for i, n in enumerate(names):
            bare.setdefault(_bare(n), i)
        out: dict[str, int] = {}
        for motive, candidates in self.joints.items():
            for c in candidates:
                i = exact.get(c, bare.get(_bare(c)))
                if i is not None:
                    out[motive] = i
                    break
        return out

    def to_dict(self) -> dict:
        """Plain data (the file format of :func:`load_mapping`)."""
        return {"name": self.name, "scale": self.scale, "up": self.up,
                "joints": {k: (v[0] if len(v) == 1 else list(v)) for k, v in self.joints.items()}}


@functools.lru_cache(maxsize=256)
def _resolve_preset(preset: str, names: tuple[str, ...]) -> tuple[tuple[str, int], ...]:
    return tuple(PRESETS[preset]._resolve(names).items())


def _bare(name: str) -> str:
    return name.rsplit(":", 1)[-1].strip().lower()


def _sided(pattern: dict[str, tuple[str, ...]]) -> dict[str, tuple[str, ...]]:
    """Expand ``{side}`` / ``{S}`` / ``{s}`` placeholders for both sides."""
    out: dict[str, tuple[str, ...]] = {}
    for k, v in pattern.items():
        if "{side}" in k:
            for side, S, s in (("right", "R", "Right"), ("left", "L", "Left")):
                out[k.format(side=side)] = tuple(x.format(side=side, S=S, s=s, c=s[0]) for x in v)
        else:
            out[k] = v
    return out


BANDAI = SkeletonMapping("bandai", _sided({
    "hip": ("Hips",), "spine": ("Spine",), "neck": ("Neck",), "head": ("Head",),
    "{side}_shoulder": ("UpperArm_{S}",), "{side}_elbow": ("LowerArm_{S}",), "{side}_wrist": ("Hand_{S}",),
    "{side}_hip": ("UpperLeg_{S}",), "{side}_knee": ("LowerLeg_{S}",), "{side}_ankle": ("Foot_{S}",),
    "{side}_toe": ("Toes_{S}",),
}), scale=0.01)

CMU = SkeletonMapping("cmu", _sided({
    "hip": ("Hips", "hip"), "spine": ("Spine",), "neck": ("Neck", "Neck1"), "head": ("Head",),
    "{side}_shoulder": ("{s}Arm",), "{side}_elbow": ("{s}ForeArm",), "{side}_wrist": ("{s}Hand",),
    "{side}_hand": ("{c}Fingers", "{s}HandIndex1"),
    "{side}_hip": ("{s}UpLeg",), "{side}_knee": ("{s}Leg",), "{side}_ankle": ("{s}Foot",),
    "{side}_toe": ("{s}ToeBase",),
}), scale=0.0254 / 0.45)

MIXAMO = SkeletonMapping("mixamo", _sided({
    "hip": ("mixamorig:Hips",), "spine": ("mixamorig:Spine1", "mixamorig:Spine"), "neck": ("mixamorig:Neck",),
    "head": ("mixamorig:HeadTop_End", "mixamorig:Head"),
    "{side}_shoulder": ("mixamorig:{s}Arm",), "{side}_elbow": ("mixamorig:{s}ForeArm",),
    "{side}_wrist": ("mixamorig:{s}Hand",), "{side}_hand": ("mixamorig:{s}HandMiddle1", "mixamorig:{s}HandIndex1"),
    "{side}_hip": ("mixamorig:{s}UpLeg",), "{side}_knee": ("mixamorig:{s}Leg",), "{side}_ankle": ("mixamorig:{s}Foot",),
    "{side}_toe": ("mixamorig:{s}ToeBase",),
}), scale=0.01)

#: motive's own skeleton, as ``motive export-bvh`` writes it (metres, motive's joint names).
MOTIVE = SkeletonMapping("motive", _sided({
    "hip": ("hip",), "spine": ("spine",), "neck": ("neck",), "head": ("head",),
    "{side}_shoulder": ("{side}_shoulder",), "{side}_elbow": ("{side}_elbow",), "{side}_wrist": ("{side}_wrist",),
    "{side}_hand": ("{side}_hand",), "{side}_hip": ("{side}_hip",), "{side}_knee": ("{side}_knee",),
    "{side}_ankle": ("{side}_ankle",), "{side}_toe": ("{side}_toe",),
}), scale=1.0)

#: The presets by name.
PRESETS: dict[str, SkeletonMapping] = {m.name: m for m in (BANDAI, CMU, MIXAMO, MOTIVE)}


def preset(name: str) -> SkeletonMapping:
    """The preset called ``name`` (``bandai``, ``cmu``, ``mixamo``, ``motive``); ``KeyError`` naming them otherwise."""
    try:
        return PRESETS[name.lower()]
    except KeyError:
        raise KeyError(f"no skeleton preset {name!r}; presets: {', '.join(PRESETS)}") from None


def detect_skeleton(bvh: BVH) -> SkeletonMapping:
    """The preset that maps the most joints of ``bvh`` (Mixamo when names carry ``mixamorig``).

    Raises
    ------
    ValueError
        When no preset maps the hip and at least five other joints.
    """
    if any("mixamorig" in n.lower() for n in bvh.names):
        return MIXAMO
    scores = {name: len(m.resolve(bvh)) for name, m in PRESETS.items()}
    best = max(scores, key=lambda k: scores[k])
    if scores[best] < 6 or "hip" not in PRESETS[best].resolve(bvh):
        raise ValueError(
            f"cannot tell the skeleton of {len(bvh.names)} joints ({', '.join(bvh.names[:6])}, ...): "
            f"give a preset ({', '.join(PRESETS)}) or a mapping of motive joint -> capture joint"
        )
    return PRESETS[best]


def load_mapping(path: str | os.PathLike[str]) -> SkeletonMapping:
    """Read a user mapping from a ``.toml`` or ``.json`` file (see the module docs)."""
    p = Path(path)
    text = p.read_text(encoding="utf-8")
    try:
        data = json.loads(text) if p.suffix.lower() == ".json" else tomllib.loads(text)
    except (ValueError, tomllib.TOMLDecodeError) as exc:
        raise ValueError(f"{p}: not a valid {'JSON' if p.suffix.lower() == '.json' else 'TOML'} mapping: {exc}") from None
    return mapping_from_dict(data, default_name=p.stem)


def mapping_from_dict(data: Mapping, default_name: str = "user") -> SkeletonMapping:
    """A :class:`SkeletonMapping` from plain data: flat ``{motive: capture}`` or ``{"joints": {...}, ...}``."""
    if not isinstance(data, Mapping):
        raise ValueError(f"a skeleton mapping must be a table of motive joint -> capture joint, got {type(data).__name__}")
    if "joints" in data and isinstance(data["joints"], Mapping):
        joints = data["joints"]
        meta = {k: data[k] for k in ("scale", "up") if k in data}
        name = str(data.get("name", default_name))
    else:
        joints = {k: v for k, v in data.items() if k not in ("name", "scale", "up")}
        meta = {k: data[k] for k in ("scale", "up") if k in data}
        name = str(data.get("name", default_name))
    for k, v in joints.items():
        if not isinstance(v, (str, list, tuple)):
            raise ValueError(f"mapping {name!r}: joint {k!r} must map to a capture joint name, got {v!r}")
    return SkeletonMapping(name, dict(joints), **meta)


def resolve_mapping(bvh: BVH, skeleton: "str | os.PathLike[str] | Mapping | SkeletonMapping | None" = None) -> SkeletonMapping:
    """The mapping to use for ``bvh``.

    Parameters
    ----------
    skeleton : None, str, path, mapping or SkeletonMapping
        ``None``: detect the preset; a preset name; a ``.toml``/``.json``
        file; a dict (see :func:`mapping_from_dict`); or a ready mapping.
    """
    if skeleton is None:
        return detect_skeleton(bvh)
    if isinstance(skeleton, SkeletonMapping):
        return skeleton
    if isinstance(skeleton, Mapping):
        return mapping_from_dict(skeleton)
    text = os.fspath(skeleton)
    if text.lower() in PRESETS:
        return PRESETS[text.lower()]
    if Path(text).suffix.lower() in (".toml", ".json"):
        if not Path(text).exists():
            raise ValueError(f"{text}: no such mapping file")
        return load_mapping(text)
    raise ValueError(f"unknown skeleton {text!r}: give a preset ({', '.join(PRESETS)}) or a .toml/.json mapping file")


# --------------------------------------------------------------------------------------------------------------
# 3D keypoint skeletons (joint positions only; read by :mod:`motive.mocap.keypoints`)


@dataclass(frozen=True)
class KeypointPreset:
    """A skeleton of 3D keypoints: its point names in file order, and how they map onto motive joints.

    Parameters
    ----------
    name : str
        ``kinect-v1``, ``kinect-v2``, ``mediapipe-pose``, ``coco-17``, ``h36m-17``.
    names : tuple of str
        The points in the order a headerless file (``.npy``, a whitespace
        table) gives them; a CSV header names them (``<name>X``, ``<name>_y``...).
    mapping : SkeletonMapping
        Motive joint -> point name (the points of ``names`` and ``derived``).
    derived : mapping of str to tuple of str
        Points made as the mean of others (a hip centre for skeletons that
        only have the two hips), added after ``names``.
    rate : float
        Frames per second assumed when a file gives no times and no rate.
    """

    name: str
    names: tuple[str, ...]
    mapping: SkeletonMapping
    derived: Mapping[str, tuple[str, ...]]
    rate: float = 30.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "derived", dict(self.derived))


def _kp(name: str, names: str, joints: dict[str, str], derived: dict[str, tuple[str, ...]] | None = None,
        rate: float = 30.0) -> KeypointPreset:
    mapping = SkeletonMapping(name, _sided({k: (v,) for k, v in joints.items()}), scale=1.0, up="y")
    return KeypointPreset(name, tuple(names.split()), mapping, derived or {}, rate)


#: Kinect for Windows SDK 1.x (``NUI_SKELETON_POSITION_INDEX`` order): 20 points, metres, camera space
#: (right-handed, ``y`` up, ``z`` away from the camera, the subject facing it); left/right the subject's own.
KINECT_V1 = _kp("kinect-v1", "HipCenter Spine ShoulderCenter Head ShoulderLeft ElbowLeft WristLeft HandLeft "
                "ShoulderRight ElbowRight WristRight HandRight HipLeft KneeLeft AnkleLeft FootLeft HipRight KneeRight "
                "AnkleRight FootRight", {
                    "hip": "HipCenter", "spine": "Spine", "neck": "ShoulderCenter", "head": "Head",
                    "{side}_shoulder": "Shoulder{s}", "{side}_elbow": "Elbow{s}", "{side}_wrist": "Wrist{s}",
                    "{side}_hand": "Hand{s}", "{side}_hip": "Hip{s}", "{side}_knee": "Knee{s}",
                    "{side}_ankle": "Ankle{s}", "{side}_toe": "Foot{s}"})

#: Kinect for Windows SDK 2.0 (``JointType`` order): 25 points, metres, camera space as for v1.
KINECT_V2 = _kp("kinect-v2", "SpineBase SpineMid Neck Head ShoulderLeft ElbowLeft WristLeft HandLeft ShoulderRight "
                "ElbowRight WristRight HandRight HipLeft KneeLeft AnkleLeft FootLeft HipRight KneeRight AnkleRight "
                "FootRight SpineShoulder HandTipLeft ThumbLeft HandTipRight ThumbRight", {
                    "hip": "SpineBase", "spine": "SpineMid", "neck": "SpineShoulder", "head": "Head",
                    "{side}_shoulder": "Shoulder{s}", "{side}_elbow": "Elbow{s}", "{side}_wrist": "Wrist{s}",
                    "{side}_hand": "Hand{s}", "{side}_hip": "Hip{s}", "{side}_knee": "Knee{s}",
                    "{side}_ankle": "Ankle{s}", "{side}_toe": "Foot{s}"})

#: MediaPipe Pose world landmarks: 33 points, metres, origin between the hips, ``x`` the image's right, ``y``
#: down, ``z`` away from the camera (right-handed); left/right the subject's own. Hip centre, spine, neck,
#: head and hands are derived (means of the hips, shoulders, ears, index and pinky points).
MEDIAPIPE_POSE = _kp("mediapipe-pose", "nose left_eye_inner left_eye left_eye_outer right_eye_inner right_eye "
                     "right_eye_outer left_ear right_ear mouth_left mouth_right left_shoulder right_shoulder "
                     "left_elbow right_elbow left_wrist right_wrist left_pinky right_pinky left_index right_index "
                     "left_thumb right_thumb left_hip right_hip left_knee right_knee left_ankle right_ankle "
                     "left_heel right_heel left_foot_index right_foot_index", {
                         "hip": "mid_hip", "spine": "mid_spine", "neck": "mid_shoulder", "head": "mid_ear",
                         "{side}_shoulder": "{side}_shoulder", "{side}_elbow": "{side}_elbow",
                         "{side}_wrist": "{side}_wrist", "{side}_hand": "{side}_mid_hand", "{side}_hip": "{side}_hip",
                         "{side}_knee": "{side}_knee", "{side}_ankle": "{side}_ankle",
                         "{side}_toe": "{side}_foot_index"},
                     {"mid_hip": ("left_hip", "right_hip"), "mid_shoulder": ("left_shoulder", "right_shoulder"),
                      "mid_spine": ("left_hip", "right_hip", "left_shoulder", "right_shoulder"),
                      "mid_ear": ("left_ear", "right_ear"), "left_mid_hand": ("left_index", "left_pinky"),
                      "right_mid_hand": ("right_index", "right_pinky")})

#: COCO's 17 keypoints lifted to 3D (e.g. by a 2D-to-3D lifter): metres, any right-handed axes; left/right the
#: subject's own. Hip centre, spine, neck and head are derived; no hand or toe points (wrists and ankles are
#: carried rigidly, their orientation unknown).
COCO_17 = _kp("coco-17", "nose left_eye right_eye left_ear right_ear left_shoulder right_shoulder left_elbow "
              "right_elbow left_wrist right_wrist left_hip right_hip left_knee right_knee left_ankle right_ankle", {
                  "hip": "mid_hip", "spine": "mid_spine", "neck": "mid_shoulder", "head": "mid_ear",
                  "{side}_shoulder": "{side}_shoulder", "{side}_elbow": "{side}_elbow", "{side}_wrist": "{side}_wrist",
                  "{side}_hip": "{side}_hip", "{side}_knee": "{side}_knee", "{side}_ankle": "{side}_ankle"},
              {"mid_hip": ("left_hip", "right_hip"), "mid_shoulder": ("left_shoulder", "right_shoulder"),
               "mid_spine": ("left_hip", "right_hip", "left_shoulder", "right_shoulder"),
               "mid_ear": ("left_ear", "right_ear")})

#: Human3.6M's 17 joints as 3D pose lifters give them (VideoPose3D order): metres, any right-handed axes
#: (the dataset's world frame has ``z`` up; camera space has ``y`` down); left/right the subject's own.
#: No hand or toe points.
H36M_17 = _kp("h36m-17", "Hip RHip RKnee RFoot LHip LKnee LFoot Spine Thorax Nose Head LShoulder LElbow LWrist "
              "RShoulder RElbow RWrist", {
                  "hip": "Hip", "spine": "Spine", "neck": "Thorax", "head": "Head",
                  "{side}_shoulder": "{S}Shoulder", "{side}_elbow": "{S}Elbow", "{side}_wrist": "{S}Wrist",
                  "{side}_hip": "{S}Hip", "{side}_knee": "{S}Knee", "{side}_ankle": "{S}Foot"})

#: The keypoint presets by name.
KEYPOINT_PRESETS: dict[str, KeypointPreset] = {p.name: p for p in (KINECT_V1, KINECT_V2, MEDIAPIPE_POSE, COCO_17,
                                                                    H36M_17)}
