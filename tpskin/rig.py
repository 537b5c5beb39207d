"""The kit's rig files: a skeleton and its clips as a small, diff-friendly JSON text.

The characters of the lab (`tpskin.assets.character`, `tpskin.assets.hand`) ship as an OFF mesh in
the bind pose and a ``.json`` rig beside it: format `RIG_FORMAT`, the bones (name, parent, joint
and tail in world coordinates), the clips (`tpskin.Clip.to_dict`), and how the loader computes the
weights. `rig_to_json` writes one bone or one channel per line, floats as ``repr`` so that they
read back exactly; `rig_from_json` reads it back. Both are also names of `tpskin.assets`.
"""

from __future__ import annotations

import json

from .animation import Clip
from .skeleton import Skeleton

__all__ = ["RIG_FORMAT", "rig_to_json", "rig_from_json"]

#: The format tag of the rig files.
RIG_FORMAT = "tpskin-rig/1"


def _json_line(value):
    return json.dumps(value, separators=(", ", ": "))


def rig_to_json(skeleton, clips, *, name, description="", weights=None):
    """A skeleton and its clips as the text of a small, diff-friendly JSON file.

    Parameters
    ----------
    skeleton : Skeleton
    clips : sequence of Clip
    name : str, keyword-only
    description : str, keyword-only
    weights : dict, keyword-only, optional
        How the loader computes the weights, e.g. ``{"method": "bone_heat_weights",
        "max_influences": 4}`` (the default).

    Returns
    -------
    str
        One bone per line (``name``, ``parent``, ``joint``, ``tail`` in world coordinates), one
        channel per line; floats as ``repr`` (they read back exactly). `rig_from_json` reads it.

    Examples
    --------
    >>> import numpy as np
    >>> from tpskin import Skeleton
    >>> s = Skeleton.from_joints(["a", "b"], [-1, 0], [[0, 0, 0], [1, 0, 0]], tips={"b": [2, 0, 0]})
    >>> again, clips, info = rig_from_json(rig_to_json(s, [], name="arm"))
    >>> again.names, bool(np.array_equal(again.bind_frames, s.bind_frames)), info["name"]
    (('a', 'b'), True, 'arm')
    """
    weights = dict(weights or {"method": "bone_heat_weights", "max_influences": 4})
    head = {"format": RIG_FORMAT, "name": str(name), "description": str(description)}
    lines = ["{"]
    lines += [f" {json.dumps(k)}: {_json_line(v)}," for k, v in head.items()]
    lines.append(f' "weights": {_json_line(weights)},')
    lines.append(' "bones": [')
    bones = [
        {
            "name": n,
            "parent": int(p),
            "joint": skeleton.bind_frames[i, :3, 3].tolist(),
            "tail": skeleton.tails[i].tolist(),
        }
        for i, (n, p) in enumerate(zip(skeleton.names, skeleton.parents, strict=True))
    ]
    lines.append(",\n".join(f"  {_json_line(b)}" for b in bones))
    lines.append(" ],")
    lines.append(' "clips": [')
    blocks = []
    for clip in clips:
        data = clip.to_dict()
        rotations = data.pop("rotations")
        translation = data.pop("translation", None)
        block = ["  {"] + [f"   {json.dumps(k)}: {_json_line(v)}," for k, v in data.items()]
        if translation is not None:
            block.append(f'   "translation": {_json_line(translation)},')
        block.append('   "rotations": {')
        block.append(
            ",\n".join(f"    {json.dumps(b)}: {_json_line(c)}" for b, c in rotations.items())
        )
        block += ["   }", "  }"]
        blocks.append("\n".join(block))
    lines.append(",\n".join(blocks))
    lines += [" ]", "}", ""]
    return "\n".join(lines)


def rig_from_json(text):
    """Read what `rig_to_json` writes.

    Returns
    -------
    skeleton : Skeleton
        `tpskin.Skeleton.from_joints` of the joints and tails.
    clips : dict of str to Clip
        In file order.
    info : dict
        ``name``, ``description`` and ``weights`` (how to compute them).

    Raises
    ------
    ValueError
        For text that is not JSON or not a rig (wrong ``format``, missing entries).
    """
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f"a rig file must be JSON: {exc}") from None
    if not isinstance(data, dict) or data.get("format") != RIG_FORMAT:
        got = data.get("format") if isinstance(data, dict) else type(data).__name__
        raise ValueError(f"not a rig file: expected format {RIG_FORMAT!r}, got {got!r}")
    try:
        bones = data["bones"]
        names = [b["name"] for b in bones]
        skeleton = Skeleton.from_joints(
            names,
            [b["parent"] for b in bones],
            [b["joint"] for b in bones],
            tips={b["name"]: b["tail"] for b in bones},
        )
        clips = [Clip.from_dict(c) for c in data["clips"]]
        info = {k: data[k] for k in ("name", "description", "weights")}
    except (KeyError, TypeError) as exc:
        raise ValueError(f"not a rig file: missing or malformed entry {exc}") from None
    return skeleton, {c.name: c for c in clips}, info
