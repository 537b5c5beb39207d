"""Session-wide settings, loaded before any test (and before nbval starts a kernel, which inherits them)."""

import os

# Figures render off-screen (EGL: no X server needed), as static pictures: no browser in a test run.
if os.name == "posix" and not os.environ.get("DISPLAY"):
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
os.environ["TPSKIN_VIEWER"] = "static"
# Keep kernels from picking up a user's IPython start-up files or matplotlib backends.
os.environ.setdefault("MPLBACKEND", "Agg")
