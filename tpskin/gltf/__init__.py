"""glTF 2.0 files in and out: a skinned, animated mesh as a `tpskin.Character`.

glTF (the Khronos *GL Transmission Format*) is what Blender, Maya and the web viewers exchange
rigged characters in. A file is a JSON tree (nodes, meshes, skins, animations) pointing into
binary buffers through *accessors* (typed, strided views of the bytes). `pygltflib` reads and writes
the container; the numbers are read and the skinning is computed here, with the lecture's formulas:

* every node has a local transform ``N = T R S`` (or a 4x4 ``matrix``, column-major in the file),
  its world transform is ``G_node = G_parent N`` (nodes *above* the skeleton count);
* a skin lists its joints (nodes) and their *inverse bind matrices* ``IBM_j``: the bind frame of
  joint ``j`` is ``T_j(0) = IBM_j^-1`` and the skinning transform is ``G_j(t) IBM_j`` (the
  lecture's ``T_j(t) T_j(0)^-1``);
* ``JOINTS_0`` / ``WEIGHTS_0`` (and ``_1``...) are the lecture's (bone, weight) pairs;
* an animation's samplers give node translations, rotations (quaternions ``[x, y, z, w]`` in the
  file, ``[w, x, y, z]`` here) and scales over time, with ``STEP``, ``LINEAR`` (slerp for
  rotations) or ``CUBICSPLINE`` (Hermite) interpolation.

`read_gltf` returns a `tpskin.Character`; each animation becomes a plain `tpskin.Clip` when one
holds it exactly (slerp rotations of the joints, one root translation), a `GLTFClip` otherwise (a
`tpskin.Clip` that evaluates the whole node hierarchy: STEP and CUBICSPLINE samplers, moving or
scaled joints, animated nodes above the skeleton). `write_gltf` writes a character as a ``.glb``.
glTF is +Y up, tpskin +Z up (as Blender): both functions turn the axes as Blender's importer and
exporter do (`Z_UP_FROM_Y_UP`; ``z_up=False`` keeps the file's). A scale above the skeleton (Blender's
armature object, say) is in the inverse bind matrices; it is taken off the joints, and the bind
frames stay rigid.
Bad files raise `GLTFError` (a `ValueError`) naming what is wrong and where. Conventions:
``docs/conventions.md``.

The package's files: ``_container`` (the JSON tree, the ``.glb`` chunks, buffers and accessors),
``_nodes`` (the node hierarchy and `GLTFClip`), ``_reading`` (`read_gltf`), ``_writing``
(`write_gltf`).

References
----------
The Khronos Group, *glTF 2.0 Specification*, https://registry.khronos.org/glTF/specs/2.0/glTF-2.0.html
(sections 3.6 accessors, 3.7 skins, 3.11 animations, appendix C interpolation).
"""

# the format's numbers, named in the package as before (``X as X``: a re-export)
from ._container import BIND_RIGID_TOL as BIND_RIGID_TOL
from ._container import CHUNK_BIN as CHUNK_BIN
from ._container import CHUNK_JSON as CHUNK_JSON
from ._container import COMPONENT_TYPES as COMPONENT_TYPES
from ._container import FILE_WEIGHT_SUM_TOL as FILE_WEIGHT_SUM_TOL
from ._container import GLB_MAGIC as GLB_MAGIC
from ._container import MAX_ABS as MAX_ABS
from ._container import MAX_ZERO_VALUES as MAX_ZERO_VALUES
from ._container import TYPE_SIZES as TYPE_SIZES
from ._container import Z_UP_FROM_Y_UP as Z_UP_FROM_Y_UP
from ._container import GLTFError
from ._nodes import GLTFClip
from ._reading import read_gltf
from ._writing import write_gltf

__all__ = ["GLTFError", "GLTFClip", "read_gltf", "write_gltf"]
