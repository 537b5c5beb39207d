"""tpskin: the reference library of the *Interactive mesh deformation* lab (TP).

Plain numpy arrays in, plain numpy arrays out; conventions in ``docs/conventions.md``.
Modules follow the lecture: ``off`` (the OFF format), ``topology`` (one-ring, half-edges), ``normals``,
``rotations`` and ``quaternions`` (transformations), ``deformers`` (twists, local transforms, blend
shapes, free-form deformation), ``skeleton``, ``weights``, ``skinning``, ``animation`` (keyframes,
clips) and ``character`` (a rigged, animated mesh), ``gltf`` (characters in and out of glTF 2.0);
``laplacian`` (deformation under constraints), ``multires`` (multiresolution editing) and
``painting`` (painted weights) go beyond skinning; ``assets`` makes and loads the lab's meshes. The
``viewer`` package draws them (the only code that imports pyvista), ``checks`` and ``exercises`` run
the notebooks' exercise checks, ``demo`` renders the collapsing elbow and the walk without a browser
(``tpskin demo``). Behind them, ``_validate`` and ``_geometry`` hold the shared input checks and mesh
geometry, ``_fast`` the compiled kernels.

Every public function of the lecture modules is also a name of the package (``tpskin.read_off``). They
are loaded on first use, so that the ``tpskin`` command (``tpskin lab``) starts without importing numpy
and scipy.
"""

import importlib

__version__ = "0.1.0"

#: The lecture modules whose public names (their ``__all__``) are names of the package.
LECTURE_MODULES = (
    "mesh",
    "off",
    "topology",
    "normals",
    "rotations",
    "quaternions",
    "deformers",
    "skeleton",
    "weights",
    "skinning",
    "animation",
    "collada",
    "character",
    "gltf",
    "laplacian",
    "multires",
    "painting",
)

#: Names that moved from one lecture module to another (a file format out of the concept it carries):
#: the package binds them in their former module too, so that ``tpskin.animation.collada_clip`` still
#: works, without the former module importing the new one (that would be an import circle).
FORMER_HOMES = {"collada": "animation"}


def _load():
    """Import every lecture module and bind its public names here (once)."""
    names = globals()
    if "__all__" in names:
        return
    exported = ["assets"]
    for module_name in LECTURE_MODULES:
        module = importlib.import_module(f"{__name__}.{module_name}")
        for name in module.__all__:
            names[name] = getattr(module, name)
        exported += module.__all__
    for module_name, former in FORMER_HOMES.items():
        moved = importlib.import_module(f"{__name__}.{module_name}")
        old = importlib.import_module(f"{__name__}.{former}")
        for name in moved.__all__:
            setattr(old, name, getattr(moved, name))
    names["assets"] = importlib.import_module(f"{__name__}.assets")
    names["__all__"] = exported


def __getattr__(name):
    if name.startswith("__") and name != "__all__":
        raise AttributeError(name)
    _load()
    try:
        return globals()[name]
    except KeyError:
        raise AttributeError(f"module 'tpskin' has no attribute {name!r}") from None


def __dir__():
    _load()
    return sorted(globals())
