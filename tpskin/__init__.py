"""tpskin: the reference library of the *Interactive mesh deformation* lab (TP).

Plain numpy arrays in, plain numpy arrays out; conventions in ``docs/conventions.md``.
Modules follow the lecture: ``off`` (the OFF format), ``topology`` (one-ring, half-edges), ``normals``,
``rotations`` and ``quaternions`` (transformations), ``deformers`` (twists and local transforms),
``skeleton``, ``weights``, ``skinning``, ``animation``; ``viewer`` draws them (the only module that imports
pyvista), ``checks`` runs the notebooks' exercise checks.
"""

from . import assets  # noqa: F401
from .animation import *  # noqa: F403
from .deformers import *  # noqa: F403
from .mesh import *  # noqa: F403
from .normals import *  # noqa: F403
from .off import *  # noqa: F403
from .quaternions import *  # noqa: F403
from .rotations import *  # noqa: F403
from .skeleton import *  # noqa: F403
from .skinning import *  # noqa: F403
from .topology import *  # noqa: F403
from .weights import *  # noqa: F403

__version__ = "0.1.0"
